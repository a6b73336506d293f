#!/usr/bin/env python3
"""The driver's port errors, as the user sees them on stderr.

usage: driver_ports_test.py CASE PORT     (CASE: wait, auto)
  wait: with --wait (as the launcher starts it) a wrong port is said on stderr once, not at every
        retry, and again when the error changes (the path appears but is no terminal; then a pty on
        which nothing answers); DRIVER_STATUS carries the same text; SIGTERM exits 0.
  auto: --port auto with no Yost sensor on USB: exit 2 and 'no Yost sensor (USB vendor id 0x2476)
        found'; with --serial the same; with --wait it keeps waiting and says it once.
"""
import glob, os, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import BIN, Bus, Proc, check, fail
from ht import driver_status_t

case, port = sys.argv[1], int(sys.argv[2])
url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix=f'ht-ports-{case}-')
DRIVER = os.path.join(BIN, 'ht-yost-driver')


def warnings(out, text):
    return [l for l in out.splitlines() if text in l]


bus = Bus(url, {'DRIVER_STATUS_.*': driver_status_t})
try:
    if case == 'wait':
        path = os.path.join(tmp, 'ttyACM9')
        drv = Proc([DRIVER, '--port', path, '--sensor', 'HAND', '--wait'], env=env)
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: 'No such file' in m.last_error, 5)
        check(m is not None, 'DRIVER_STATUS says the port is missing: ' + (m.last_error if m else ''))
        time.sleep(4.5)  # retries at 0.1, 0.2, 0.4, 0.8, 1.6, 2 s ...
        out = drv.output()
        said = warnings(out, 'No such file')
        check(len(said) == 1, f'said on stderr once over 4.5 s of retries ({len(said)} times): {said[:1]}')
        check('--wait' in said[0], 'the message says it keeps waiting')
        with open(path, 'w') as f:  # the path appears, but is no serial port
            f.write('x')
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: 'not a serial port' in m.last_error, 5)
        check(m is not None, 'DRIVER_STATUS follows the new error')
        time.sleep(3.0)
        said2 = warnings(drv.output(), 'not a serial port')
        check(len(said2) == 1, f'the changed error is said once more ({len(said2)} times): {said2[:1]}')
        os.unlink(path)
        master, slave = os.openpty()  # now a terminal on which nothing answers
        os.symlink(os.ttyname(slave), path)
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: 'not a Yost 3-Space sensor' in m.last_error, 15)
        check(m is not None, 'then: not a Yost sensor')
        time.sleep(1.0)
        out = drv.output()
        said3 = warnings(out, 'not a Yost 3-Space sensor')
        check(len(said3) == 1, f'said once ({len(said3)} times)')
        check(len(warnings(out, 'No such file')) == 1 and len(warnings(out, 'not a serial port')) == 1,
              'the earlier errors were not repeated')
        check(drv.stop() == 0, 'SIGTERM while waiting: exit 0')
    elif case == 'auto':
        if any(open(v).read().strip() == '2476' for v in glob.glob('/sys/bus/usb/devices/*/idVendor')):
            print('SKIP: a Yost sensor (USB vendor 0x2476) is attached: the no-sensor cases cannot run')
            sys.exit(0)
        drv = Proc([DRIVER, '--port', 'auto', '--sensor', 'HAND'], env=env)
        rc = drv.p.wait(20)
        out = drv.output()
        check(rc == 2, f'--port auto, no sensor: exit 2 (got {rc})')
        check('--port auto: no Yost sensor (USB vendor id 0x2476) found' in out, 'message: ' + out.strip().splitlines()[-1])
        drv = Proc([DRIVER, '--port', 'auto', '--serial', '1234ABCD', '--sensor', 'HAND'], env=env)
        rc = drv.p.wait(20)
        check(rc == 2 and 'no Yost sensor (USB vendor id 0x2476) found' in drv.output(),
              f'--serial with no sensor: exit 2 and the same message (got {rc})')
        drv = Proc([DRIVER, '--port', 'auto', '--sensor', 'HAND', '--wait'], env=env)
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: 'no Yost sensor' in m.last_error and m.state == 3, 5)
        check(m is not None, 'with --wait: DISCONNECTED, waiting, the reason in DRIVER_STATUS')
        time.sleep(3.0)
        said = warnings(drv.output(), 'no Yost sensor')
        check(len(said) == 1, f'said on stderr once ({len(said)} times)')
        check(drv.stop() == 0, 'exit 0 on SIGTERM')
    else:
        fail(f'unknown case {case}')
finally:
    bus.close()
print(f'{case}: passed')
