#include "yost_serial.h"
#include "yost3_proto.h"
#include "yost_baud.h"

#include <errno.h>
#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <termios.h>
#include <unistd.h>

static speed_t baud_const(int baud)
{
    static const speed_t speeds[] = {B9600, B19200, B38400, B57600, B115200, B230400, B460800, B921600};
    _Static_assert(sizeof speeds / sizeof speeds[0] == HT_YOST_N_BAUD_RATES, "one speed per HT_YOST_BAUD_RATES");
    int i = ht_yost_baud_index(baud);
    return i < 0 ? 0 : speeds[i];
}

static ht_yost_err open_termios(struct ht_serial *s, const char *path, int baud, char *msg, size_t msglen)
{
    speed_t sp = baud_const(baud);
    if (!sp) {
        snprintf(msg, msglen, "unsupported baud rate %d", baud);
        return HT_YOST_ERR_ARG;
    }
    int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        snprintf(msg, msglen, "%s: %s", path, strerror(errno));
        return HT_YOST_ERR_IO;
    }
    struct termios t;
    if (!isatty(fd) || tcgetattr(fd, &t) != 0) {
        snprintf(msg, msglen, "%s: not a serial port or terminal", path);
        close(fd);
        return HT_YOST_ERR_NOTYOST;
    }
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, sp);
    cfsetospeed(&t, sp);
    if (tcsetattr(fd, TCSANOW, &t) != 0) {
        snprintf(msg, msglen, "%s: tcsetattr: %s", path, strerror(errno));
        close(fd);
        return HT_YOST_ERR_IO;
    }
    s->fd = fd;
    s->via_libserialport = 0;
    return HT_YOST_OK;
}

static ht_yost_err open_sp(struct ht_serial *s, const char *path, int baud, char *msg, size_t msglen)
{
    struct sp_port *p = NULL;
    if (sp_get_port_by_name(path, &p) != SP_OK) {
        snprintf(msg, msglen, "%s: libserialport: %s", path, sp_last_error_message());
        return HT_YOST_ERR_IO;
    }
    if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
        snprintf(msg, msglen, "%s: libserialport open: %s", path, sp_last_error_message());
        sp_free_port(p);
        return HT_YOST_ERR_IO;
    }
    if (sp_set_baudrate(p, baud) != SP_OK || sp_set_bits(p, 8) != SP_OK || sp_set_parity(p, SP_PARITY_NONE) != SP_OK ||
        sp_set_stopbits(p, 1) != SP_OK || sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) != SP_OK) {
        snprintf(msg, msglen, "%s: libserialport config: %s", path, sp_last_error_message());
        sp_close(p);
        sp_free_port(p);
        return HT_YOST_ERR_IO;
    }
    int fd = -1;
    if (sp_get_port_handle(p, &fd) != SP_OK || fd < 0) {
        snprintf(msg, msglen, "%s: no file descriptor", path);
        sp_close(p);
        sp_free_port(p);
        return HT_YOST_ERR_IO;
    }
    int fl = fcntl(fd, F_GETFL);
    fcntl(fd, F_SETFL, fl | O_NONBLOCK);
    s->fd = fd;
    s->sp = p;
    s->via_libserialport = 1;
    return HT_YOST_OK;
}

ht_yost_err ht_serial_open(struct ht_serial *s, const char *path, int baud, enum ht_serial_path how, char *msg,
                           size_t msglen)
{
    if (!s || !path || !*path)
        return HT_YOST_ERR_ARG;
    memset(s, 0, sizeof *s);
    s->fd = -1;
    snprintf(s->path, sizeof s->path, "%s", path);
    if (how == HT_SERIAL_TERMIOS)
        return open_termios(s, path, baud, msg, msglen);
    char spmsg[300] = "";
    ht_yost_err e = open_sp(s, path, baud, spmsg, sizeof spmsg);
    if (e == HT_YOST_OK || how == HT_SERIAL_LIBSERIALPORT) {
        if (e != HT_YOST_OK)
            snprintf(msg, msglen, "%s", spmsg);
        return e;
    }
    return open_termios(s, path, baud, msg, msglen); /* ptys and other ttys */
}

ssize_t ht_serial_read(struct ht_serial *s, void *buf, size_t n, int timeout_ms)
{
    struct pollfd p = {s->fd, POLLIN, 0};
    int r = poll(&p, 1, timeout_ms);
    if (r < 0)
        return errno == EINTR ? 0 : -1;
    if (r == 0)
        return 0;
    if (p.revents & POLLIN) {
        ssize_t k = read(s->fd, buf, n);
        if (k > 0)
            return k;
        if (k < 0 && (errno == EAGAIN || errno == EINTR))
            return 0;
        return -1; /* EOF or EIO: the device went away */
    }
    return (p.revents & (POLLHUP | POLLERR | POLLNVAL)) ? -1 : 0;
}

int ht_serial_write_all(struct ht_serial *s, const void *buf, size_t n, int timeout_ms)
{
    const unsigned char *p = buf;
    while (n) {
        ssize_t k = write(s->fd, p, n);
        if (k > 0) {
            p += k;
            n -= (size_t)k;
            continue;
        }
        if (k < 0 && errno != EAGAIN && errno != EINTR)
            return -1;
        struct pollfd pf = {s->fd, POLLOUT, 0};
        if (poll(&pf, 1, timeout_ms) <= 0 || (pf.revents & (POLLHUP | POLLERR)))
            return -1;
    }
    return 0;
}

void ht_serial_close(struct ht_serial *s)
{
    if (!s)
        return;
    if (s->sp) {
        sp_close(s->sp);
        sp_free_port(s->sp);
        s->sp = NULL;
    } else if (s->fd >= 0) {
        close(s->fd);
    }
    s->fd = -1;
}

int ht_serial_list_yost(char (*paths)[512], char (*serials)[64], int *generations, int max)
{
    struct sp_port **ports = NULL;
    if (sp_list_ports(&ports) != SP_OK)
        return -1;
    int n = 0;
    for (int i = 0; ports[i] && n < max; i++) {
        int vid = 0, pid = 0;
        if (sp_get_port_transport(ports[i]) != SP_TRANSPORT_USB || sp_get_port_usb_vid_pid(ports[i], &vid, &pid) != SP_OK ||
            vid != HT_YOST_USB_VID)
            continue;
        snprintf(paths[n], 512, "%s", sp_get_port_name(ports[i]));
        const char *ser = sp_get_port_usb_serial(ports[i]);
        snprintf(serials[n], 64, "%s", ser ? ser : "");
        if (generations)
            generations[n] = ht_yost3_usb_port_generation((uint16_t)vid, (uint16_t)pid, serials[n]);
        n++;
    }
    sp_free_port_list(ports);
    return n;
}

static const char *serial_digits(const char *s)
{
    if (s[0] == '0' && (s[1] == 'x' || s[1] == 'X'))
        s += 2;
    while (s[0] == '0' && s[1])
        s++;
    return s;
}

int ht_serial_pick_yost(char (*serials)[64], int n, const char *filter)
{
    if (n <= 0)
        return -1;
    if (!filter || !*filter)
        return n == 1 ? 0 : -2;
    const char *want = serial_digits(filter);
    for (int i = 0; i < n; i++)
        if (serials[i][0] && strcasecmp(serial_digits(serials[i]), want) == 0)
            return i;
    return -1;
}
