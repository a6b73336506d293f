/* The baud rates the Yost driver can set: one table for the serial layer (termios speed
 * constants, yost_serial.c), the driver's --baud option and ht-launch's config check.
 * Header only, pure. */
#ifndef HT_YOST_BAUD_H
#define HT_YOST_BAUD_H

#include <stddef.h>

#define HT_YOST_BAUD_RATES 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600
#define HT_YOST_BAUD_TEXT "9600, 19200, 38400, 57600, 115200, 230400, 460800 or 921600"

#define HT_YOST_N_BAUD_RATES (sizeof(int[]){HT_YOST_BAUD_RATES} / sizeof(int))

/* Index of baud in HT_YOST_BAUD_RATES, or -1 if the driver cannot set it. */
static inline int ht_yost_baud_index(int baud)
{
    static const int rates[] = {HT_YOST_BAUD_RATES};
    for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++)
        if (rates[i] == baud)
            return (int)i;
    return -1;
}

#endif
