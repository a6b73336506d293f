/* Both open paths of the serial layer on a real pseudo-terminal:
 *  - libserialport (linked statically with -Wl,--wrap=ioctl so the modem
 *    ioctls a pty lacks are emulated, and the /dev/../../../ name trick that
 *    makes its sysfs lookup succeed: docs/toolchain-notes section 7);
 *  - the termios fallback, and AUTO choosing it for a plain pty name. */
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include "cmocka_wrap.h"
#include "yost_serial.h"

/* --- test-only ioctl shim (toolchain-notes section 7) --- */
static int bits[4096];
int __real_ioctl(int fd, unsigned long req, ...);
int __wrap_ioctl(int fd, unsigned long req, ...);
int __wrap_ioctl(int fd, unsigned long req, ...)
{
    va_list ap;
    va_start(ap, req);
    void *a = va_arg(ap, void *);
    va_end(ap);
    int rc = __real_ioctl(fd, req, a);
    if (rc == 0 || (errno != ENOTTY && errno != EINVAL) || fd < 0 || fd >= 4096)
        return rc;
    int *ia = a;
    if (!bits[fd])
        bits[fd] = TIOCM_DTR | TIOCM_RTS | TIOCM_CTS | TIOCM_DSR | TIOCM_CD;
    switch (req) {
    case TIOCMGET: *ia = bits[fd]; return 0;
    case TIOCMSET: bits[fd] = *ia; return 0;
    case TIOCMBIS: bits[fd] |= *ia; return 0;
    case TIOCMBIC: bits[fd] &= ~*ia; return 0;
    }
    return rc;
}

static int g_master;
static char g_link[256];

static int setup(void **st)
{
    (void)st;
    int slave;
    char name[128];
    if (openpty(&g_master, &slave, name, NULL, NULL) != 0)
        return -1;
    struct termios t;
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    close(slave);
    snprintf(g_link, sizeof g_link, "/tmp/ht-serial-test-%d", (int)getpid());
    unlink(g_link);
    return symlink(name, g_link);
}

static int teardown(void **st)
{
    (void)st;
    unlink(g_link);
    close(g_master);
    return 0;
}

static void roundtrip(struct ht_serial *s)
{
    const char out[] = "\xF7\x56\x56";
    assert_int_equal(ht_serial_write_all(s, out, 3, 500), 0);
    char got[8];
    ssize_t k = 0;
    for (int i = 0; i < 50 && k < 3; i++) {
        ssize_t r = read(g_master, got + k, (size_t)(3 - k));
        if (r > 0)
            k += r;
        else
            usleep(10000);
    }
    assert_int_equal(k, 3);
    assert_memory_equal(got, out, 3);
    assert_int_equal(write(g_master, "abc", 3), 3);
    char in[8];
    ssize_t n = ht_serial_read(s, in, sizeof in, 500);
    assert_int_equal(n, 3);
    assert_memory_equal(in, "abc", 3);
    assert_int_equal(ht_serial_read(s, in, sizeof in, 50), 0); /* timeout: 0 */
}

static void test_libserialport_path(void **st)
{
    (void)st;
    char name[512], msg[300];
    snprintf(name, sizeof name, "/dev/../../..%s", g_link);
    struct ht_serial s;
    ht_yost_err e = ht_serial_open(&s, name, 921600, HT_SERIAL_LIBSERIALPORT, msg, sizeof msg);
    if (e != HT_YOST_OK)
        print_error("libserialport open: %s\n", msg);
    assert_int_equal(e, HT_YOST_OK);
    assert_true(s.via_libserialport);
    roundtrip(&s);
    ht_serial_close(&s);
}

static void test_termios_and_auto_fallback(void **st)
{
    (void)st;
    char msg[300];
    struct ht_serial s;
    assert_int_equal(ht_serial_open(&s, g_link, 115200, HT_SERIAL_TERMIOS, msg, sizeof msg), HT_YOST_OK);
    assert_false(s.via_libserialport);
    roundtrip(&s);
    ht_serial_close(&s);
    /* AUTO: libserialport refuses the plain name (no sysfs entry) -> termios */
    assert_int_equal(ht_serial_open(&s, g_link, 115200, HT_SERIAL_AUTO, msg, sizeof msg), HT_YOST_OK);
    assert_false(s.via_libserialport);
    roundtrip(&s);
    ht_serial_close(&s);
    /* a regular file is no serial port; a missing one is an I/O error */
    assert_int_equal(ht_serial_open(&s, "/etc/hostname", 115200, HT_SERIAL_AUTO, msg, sizeof msg), HT_YOST_ERR_NOTYOST);
    assert_int_equal(ht_serial_open(&s, "/nonexistent/tty", 115200, HT_SERIAL_AUTO, msg, sizeof msg), HT_YOST_ERR_IO);
    assert_non_null(strstr(msg, "No such file"));
}

static void test_disconnect_is_reported(void **st)
{
    (void)st;
    char msg[300], name[128];
    int m, sl;
    openpty(&m, &sl, name, NULL, NULL);
    close(sl);
    struct ht_serial s;
    assert_int_equal(ht_serial_open(&s, name, 115200, HT_SERIAL_TERMIOS, msg, sizeof msg), HT_YOST_OK);
    close(m); /* unplug */
    char b[4];
    assert_int_equal(ht_serial_read(&s, b, sizeof b, 1000), -1);
    ht_serial_close(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_libserialport_path),
        cmocka_unit_test(test_termios_and_auto_fallback),
        cmocka_unit_test(test_disconnect_is_reported),
    };
    return cmocka_run_group_tests_name("serial_paths", tests, setup, teardown);
}
