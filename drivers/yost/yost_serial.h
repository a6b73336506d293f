/* yost_serial: the serial port under the driver. Real devices open through
 * libserialport (discovery by USB vendor id, configuration); pseudo-terminals
 * and other ttys that libserialport refuses (it cannot open ptys as shipped,
 * see docs/toolchain-notes) fall back to open() + termios. Either way the
 * driver then reads and writes the file descriptor with poll(). */
#ifndef YOST_SERIAL_H
#define YOST_SERIAL_H

#include <stddef.h>
#include <sys/types.h>

#include "yost_proto.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HT_YOST_USB_VID 0x2476

struct ht_serial {
    int fd;
    struct sp_port *sp;        /* non-NULL when opened through libserialport */
    char path[512];
    int via_libserialport;
};

enum ht_serial_path { HT_SERIAL_AUTO = 0, HT_SERIAL_LIBSERIALPORT = 1, HT_SERIAL_TERMIOS = 2 };

/* Opens path raw 8N1 at baud. AUTO: libserialport first, termios fallback. */
ht_yost_err ht_serial_open(struct ht_serial *s, const char *path, int baud, enum ht_serial_path how, char *msg,
                           size_t msglen);
/* > 0 bytes read, 0 on timeout, -1 when the port is gone (EOF, hang-up, EIO). */
ssize_t ht_serial_read(struct ht_serial *s, void *buf, size_t n, int timeout_ms);
/* 0 when all n bytes were written within timeout_ms, -1 otherwise. */
int ht_serial_write_all(struct ht_serial *s, const void *buf, size_t n, int timeout_ms);
void ht_serial_close(struct ht_serial *s);

/* Yost sensors by USB vendor id. Writes up to max port paths (each 512
 * bytes) and their USB serial strings; returns how many, -1 on error.
 * generations (NULL: not wanted): 2 or 3 when the USB product id / serial tell
 * the protocol generation, 0 when they do not (ht_yost3_usb_port_generation). */
int ht_serial_list_yost(char (*paths)[512], char (*serials)[64], int *generations, int max);

/* Which of n discovered sensors to open (pure): with filter, the one whose USB
 * serial string equals it, ignoring case, a 0x prefix and leading zeros on
 * either side; without, the only one. Returns its index, -1 when none is
 * found or none matches, -2 when several are found and no filter is given. */
int ht_serial_pick_yost(char (*serials)[64], int n, const char *filter);

#ifdef __cplusplus
}
#endif
#endif
