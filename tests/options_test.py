#!/usr/bin/env python3
"""Bad options of ht-yost-emulator, ht-yost-driver and ht-hand (its --io/--batch-* are ht-filter's): exit 2 and a message naming the option and the
value, before anything starts; --help exits 0. Non-finite (nan, inf, 1e999) and out-of-range numbers
included. usage: options_test.py BIN_DIR"""
import os, subprocess, sys, tempfile

bindir = sys.argv[1]
tmp = tempfile.mkdtemp(prefix='ht-options-')
link = os.path.join(tmp, 'tty')
failures = 0


def run(prog, args, want_rc, want_text, stream='stderr'):
    global failures
    cmd = [os.path.join(bindir, prog)] + args
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=10,
                           env=dict(os.environ, LCM_DEFAULT_URL='udpm://239.255.76.67:7999?ttl=0'))
        rc, out = p.returncode, getattr(p, stream)
    except subprocess.TimeoutExpired:
        rc, out = 'timeout (it started)', ''
    ok = rc == want_rc and want_text in out
    print(f'{"ok" if ok else "FAIL"}: {prog} {" ".join(args)} -> {rc}: {out.strip().splitlines()[-1] if out.strip() else ""!r}'
          + ('' if ok else f'  (wanted {want_rc} and {want_text!r})'))
    failures += not ok


E = 'ht-yost-emulator'
for opt, val, what in [('--flip-bits', 'nan', 'a probability in [0, 1]'), ('--flip-bits', '1e999', 'a probability'),
                       ('--drop-bytes', '1.5', 'a probability'), ('--drop-bytes', '-0.1', 'a probability'),
                       ('--duration', 'inf', 'seconds'), ('--duration', '-1', 'seconds'), ('--duration', '1e999', 'seconds'),
                       ('--stall-at', '5x', 'seconds'), ('--stall-for', 'nan', 'seconds'),
                       ('--disconnect-at', 'NaN', 'seconds'), ('--disconnect-for', '1e6', 'seconds'),
                       ('--garbage-at', '', 'seconds'), ('--phase', '-inf', 'seconds'),
                       ('--seed', '1.5', 'an integer seed'), ('--seed', 'nan', 'an integer seed'),
                       ('--garbage-n', '300', 'a byte count'), ('--garbage-n', '2.5', 'a byte count'),
                       ('--serial', 'abc', 'a 32-bit serial number'), ('--serial', '0x1FFFFFFFF', 'a 32-bit serial number'),
                       ('--serial', '-1', 'a 32-bit serial number'), ('--protocol', '4', '2 or 3'),
                       ('--protocol', '', '2 or 3'),
                       ('--filter-hz', '0', 'a rate in [10, 10000] Hz'), ('--filter-hz', 'nan', 'a rate'),
                       ('--filter-hz', '1e999', 'a rate'),
                       ('--axis-dir', '0x40', 'one of the 48 axis direction bytes'), ('--axis-dir', '6', 'one of the 48'),
                       ('--axis-dir', '0x3F', 'one of the 48'), ('--axis-dir', '-1', 'one of the 48'),
                       ('--axis-dir', 'x', 'one of the 48'), ('--axis-dir', '', 'one of the 48')]:
    run(E, ['--link', link, opt, val], 2, f"--{opt[2:]}: '{val}' is not {what}")
run(E, ['--link', link, '--protocol', '3', '--serial', '0x1FFFFFFFFFFFFFFFF'], 2,
    "--serial: '0x1FFFFFFFFFFFFFFFF' is not a 64-bit serial number")
run(E, [opt for opt in ['--flip-bits', '0.5']], 2, 'need --link')
run(E, ['--link', link, 'extra'], 2, "unexpected argument 'extra'")
run(E, ['--link', link, '--bogus'], 2, 'usage:')
run(E, ['--link', link, '--clock', 'wall'], 2, '--clock')
# the dongle (issue #14): its sensor count, the out-of-range fault, and what it cannot be combined with
for val in ('0', '16', '2.5', 'nan'):
    run(E, ['--link', link, '--dongle', val], 2, f"--dongle: '{val}' is not a number of wireless sensors in 1..15")
for val in ('1', '1:x', '15:1', '1:-1', '1:2:nan', '1:2:3:4'):
    run(E, ['--link', link, '--dongle', '4', '--out-of-range', val], 2, f"--out-of-range: '{val}' is not LID:AT[:FOR]")
run(E, ['--link', link, '--dongle', '2', '--out-of-range', '3:1'], 2, 'no sensor at logical id 3')
run(E, ['--link', link, '--out-of-range', '0:1'], 2, '--out-of-range: only with --dongle')
run(E, ['--link', link, '--flip-lid', '0.1'], 2, '--flip-lid: only with --dongle')
run(E, ['--link', link, '--dongle', '2', '--flip-lid', '2'], 2, "--flip-lid: '2' is not a probability")
run(E, ['--link', link, '--dongle', '2', '--protocol', '3'], 2, '--dongle: a 2.x dongle')
run(E, ['--link', link, '--dongle', '2', '--sensor', 'A,B,C'], 2, 'more names than --dongle 2')
run(E, ['--link', link, '--dongle', '2', '--serial', '0xFFFFFFFF'], 2, "the sensors' serials")
run(E, ['--help'], 0, 'usage: ht-yost-emulator', 'stdout')

D = 'ht-yost-driver'
for opt, val in [('--rate', 'nan'), ('--rate', '1e999'), ('--rate', 'inf'), ('--rate', '0'), ('--rate', '2000'),
                 ('--rate', 'fast'), ('--baud', '12345'), ('--baud', '115200.5'), ('--baud', 'nan'), ('--baud', '1e999'),
                 ('--stall-timeout', 'inf'), ('--stall-timeout', '-1'), ('--stall-timeout', 'nan'),
                 ('--protocol', '4'), ('--protocol', 'Auto'), ('--protocol', '')]:
    run(D, ['--port', link, opt, val], 2, f"{opt}: '{val}' is not")
for val, why in (('HAND', 'is not NAME=ID'), ('HAND=15', 'no logical id 0..14'), ('A=0,A=1', 'given twice'),
                 ('A=1,B=1', 'name the same sensor'), ('A=0x', 'not a serial number'), ('A=0x123456789', 'not a serial'),
                 ('A=0,', "a trailing ','"), ('A-B=1', 'letters, digits and _'), ('', 'no sensors given')):
    run(D, ['--port', link, '--dongle', val], 2, f'--dongle: ')
    run(D, ['--port', link, '--dongle', val], 2, why)
run(D, ['--port', link, '--dongle', 'A=0', '--protocol', '3'], 2, '--dongle: a 2.x wireless dongle')
run(D, ['--port', link, 'extra'], 2, "unexpected argument 'extra'")
run(D, ['--bogus'], 2, 'usage:')
run(D, ['--help'], 0, 'usage: ht-yost-driver', 'stdout')
# the simulated glove's source and time line
run(E, ['--link', link, '--source', 'hand16:NOPE'], 2, "'NOPE' is not a sensor of the glove16 model")
run(E, ['--link', link, '--source', 'hand3:HAND'], 2, "--source: 'hand3:HAND' is neither")
run(E, ['--link', link, '--epoch-us', 'nan'], 2, "--epoch-us: 'nan' is not a wall-clock time")

H = 'ht-hand'
run(H, [], 2, 'give --config FILE (run) or --calibrate')
run(H, ['--config', '/nonexistent/x.conf'], 2, '/nonexistent/x.conf: No such file or directory')
run(H, ['--calibrate', '--flex-s', '1'], 2, "--flex-s: '1' is not 0 or 2..60 s")
run(H, ['--calibrate', '--pose-s', 'nan'], 2, "--pose-s: 'nan' is not 0.2..10 s")
run(H, ['--calibrate', '--config', 'x.conf'], 2, 'give --config FILE (run) or --calibrate')
run(H, ['--help'], 0, 'usage: ht-hand', 'stdout')
run(H, ['--config', 'x.conf', '--log', 'in.lcm'], 2, '--log IN and --out OUT go together')
# the batched receiver's options, ht-filter's (common/ht_udpm_loop)
run(H, ['--config', 'x.conf', '--io', 'fast'], 2, "--io: 'fast' is not batched or lcm")
run(H, ['--config', 'x.conf', '--batch-us', '0'], 2, "--batch-us: '0' is not a period in 1..100000 us")
run(H, ['--config', 'x.conf', '--batch-above-hz', 'nan'], 2, "--batch-above-hz: 'nan' is not a rate")
run(H, ['--config', 'x.conf', '--io', 'batched', '--lcm-url', 'memq://'], 2, '--io batched needs udpm:// URLs')
run(H, ['--config', os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'configs', 'paper-hand.conf'),
        '--log', '/nonexistent/in.lcm', '--out', os.path.join(tmp, 'o.lcm')], 2, '/nonexistent/in.lcm: No such file')
noseg = os.path.join(tmp, 'noseg.conf')
with open(noseg, 'w') as f:
    f.write('[sensor HAND]\nport = emulator\n')
run(H, ['--config', noseg], 2, 'no [segment NAME] section')
print('options: ' + (f'{failures} FAILED' if failures else 'passed'))
sys.exit(1 if failures else 0)
