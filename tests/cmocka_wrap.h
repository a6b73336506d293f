/* cmocka needs these headers first. */
#ifndef HT_CMOCKA_WRAP_H
#define HT_CMOCKA_WRAP_H
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#define assert_near(a, b, tol)                                                                                 \
    do {                                                                                                       \
        double a_ = (a), b_ = (b), t_ = (tol);                                                                 \
        if (!(fabs(a_ - b_) <= t_)) {                                                                          \
            print_error("%s = %.12g, %s = %.12g, |diff| %.3g > %.3g\n", #a, a_, #b, b_, fabs(a_ - b_), t_);     \
            fail();                                                                                            \
        }                                                                                                      \
    } while (0)
#endif
