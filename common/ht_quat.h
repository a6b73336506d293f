/* Plain-C quaternion helpers for the C processes, tools and tests (the filter
 * core has its own, on Eigen). Hamilton product, scalar first (w, x, y, z). */
#ifndef HT_QUAT_H
#define HT_QUAT_H

#include <math.h>
#include <string.h>

/* o = a (x) b; o may alias a or b. */
static inline void ht_qmul(const double a[4], const double b[4], double o[4])
{
    double r[4] = {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                   a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                   a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                   a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
    memcpy(o, r, sizeof r);
}

static inline void ht_qconj(const double q[4], double o[4])
{
    o[0] = q[0];
    o[1] = -q[1];
    o[2] = -q[2];
    o[3] = -q[3];
}

/* Rotation angle of a* (x) b, rad, sign-invariant (atan2 form: accurate for tiny angles). */
static inline double ht_qangle(const double a[4], const double b[4])
{
    double ac[4], d[4];
    ht_qconj(a, ac);
    ht_qmul(ac, b, d);
    return 2.0 * atan2(sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3]), fabs(d[0]));
}

/* o = q* (x) v (x) q: a reference-frame vector seen in the frame q maps from. */
static inline void ht_qrotate_inv(const double q[4], const double v[3], double o[3])
{
    double qc[4], p[4] = {0, v[0], v[1], v[2]}, t[4];
    ht_qconj(q, qc);
    ht_qmul(qc, p, t);
    ht_qmul(t, q, t);
    o[0] = t[1];
    o[1] = t[2];
    o[2] = t[3];
}

#endif
