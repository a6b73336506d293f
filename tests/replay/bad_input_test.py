#!/usr/bin/env python3
"""Bad input to the replay tools: a clear message and the documented exit code, never a silent 0.

usage: bad_input_test.py BIN_DIR [SOURCE_DIR]   (with SOURCE_DIR, ./ht replay too)

ht-filter-offline: an empty file, random bytes, a log of no IMU_* event exit 2 with a message that
says which; a log cut inside an event after good ones is a warning naming the number of events and
the byte offset, every sample before it used, exit 0; no empty output log is left behind.
ht-sim-log: non-finite or out-of-range numbers exit 2 with a message and write nothing.
"""
import os, re, struct, subprocess, sys, tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pty'))
from harness import check, fail  # noqa: E402

bindir = sys.argv[1]
src = sys.argv[2] if len(sys.argv) > 2 else None
tmp = tempfile.mkdtemp(prefix='ht-badinput-')
offline, simlog = os.path.join(bindir, 'ht-filter-offline'), os.path.join(bindir, 'ht-sim-log')


def p(name):
    return os.path.join(tmp, name)


def run(args):
    return subprocess.run(args, capture_output=True, text=True, timeout=120)


def events(data):
    """(offset, end, channel) of every whole event record: an independent reader of the format."""
    out, pos = [], 0
    while pos + 28 <= len(data):
        magic, _, _, clen, dlen = struct.unpack('>IqqII', data[pos:pos + 28])
        if magic != 0xEDA1DA01 or pos + 28 + clen + dlen > len(data):
            break
        out.append((pos, pos + 28 + clen + dlen, data[pos + 28:pos + 28 + clen].decode()))
        pos += 28 + clen + dlen
    return out


r = run([simlog, '-q', '--seconds', '3', '--rate', '100', p('good.lcm')])
check(r.returncode == 0, 'ht-sim-log wrote a log')
good = open(p('good.lcm'), 'rb').read()
evs = events(good)
check(len(evs) == 4 * 300 and evs[-1][1] == len(good), f'the log holds {len(evs)} whole events')

open(p('empty.lcm'), 'wb').close()
with open(p('random.lcm'), 'wb') as f:
    f.write(os.urandom(20000))
cut_event = 777  # cut in the middle of this event
cut = (evs[cut_event][0] + evs[cut_event][1]) // 2
with open(p('truncated.lcm'), 'wb') as f:
    f.write(good[:cut])
n_imu_before = sum(1 for _, _, ch in evs[:cut_event] if ch.startswith('IMU_'))
r = run([offline, '--no-progress', '-m', 'robust', '-l', p('est.lcm'), p('good.lcm')])
check(r.returncode == 0, 'ht-filter-offline made an estimates-only log')
n_est = len(events(open(p('est.lcm'), 'rb').read()))

cases = [('empty.lcm', 2, r'empty file \(0 bytes\): not an LCM event log'),
         ('random.lcm', 2, r'not an LCM event log: no complete event in its 20000 bytes'),
         ('est.lcm', 2, rf'no IMU_\* event in its {n_est} events: nothing to filter'),
         ('missing.lcm', 1, r'cannot open LCM log: No such file')]
for name, code, msg in cases:
    out = p(name + '.out.lcm')
    r = run([offline, '--no-progress', '--compare', '-l', out, p(name)])
    check(r.returncode == code and re.search(msg, r.stderr), f'{name}: exit {r.returncode} (want {code}), '
          f'message: {r.stderr.strip().splitlines()[0] if r.stderr.strip() else None}')
    check('| sensor |' not in r.stdout, f'{name}: no comparison table')
    check(not os.path.exists(out), f'{name}: no output log left behind')

r = run([offline, '--no-progress', '-m', 'robust', p('truncated.lcm')])
want = f'truncated after {cut_event} events: the {cut - evs[cut_event][0]} bytes from byte offset {evs[cut_event][0]}'
check(r.returncode == 0 and want in r.stderr, f'truncated log: exit {r.returncode}, warns "{want}"')
m = re.search(r'(\d+) samples in', r.stderr)
check(m and int(m.group(1)) == n_imu_before, f'truncated log: every sample before the cut used '
      f'({m.group(1) if m else None} of {n_imu_before})')

# the same through a pipe (no size, no mapping: the reader's other path)
for name, code, msg in (('truncated.lcm', 0, f'truncated after {cut_event} events: an incomplete event at the end'),
                        ('random.lcm', 2, 'not an LCM event log: no complete event in it'),
                        ('empty.lcm', 2, 'empty file')):
    r = subprocess.run(['bash', '-c', f'cat "$1" | "$2" --no-progress -m robust /dev/stdin', '-', p(name), offline],
                       capture_output=True, text=True, timeout=120)
    m = re.search(r'(\d+) samples in', r.stderr)
    check(r.returncode == code and msg in r.stderr and (code or int(m.group(1)) == n_imu_before),
          f'{name} through a pipe: exit {r.returncode}, "{msg}"')

for bad in ['nan', 'inf', '1e999', '-1', '0', '', '2x', '1e-400']:
    for opt in ('--seconds', '--rate'):
        out = p('sim-bad.lcm')
        r = run([simlog, opt, bad, out])
        check(r.returncode == 2 and opt in r.stderr and not os.path.exists(out),
              f'ht-sim-log {opt} {bad!r}: exit {r.returncode}, {r.stderr.strip()}')
for args in (['--rate', '20000'], ['--seconds', '2e6'], ['--seed', '-1'], ['--seed', '1' + '0' * 25],
             ['--seconds', '0.001'], ['--sensors', ''], ['--sensors', 'A,B,C,D,E,F,G,H,I']):
    r = run([simlog, *args, p('sim-bad.lcm')])
    check(r.returncode == 2 and r.stderr.strip() and not os.path.exists(p('sim-bad.lcm')),
          f'ht-sim-log {" ".join(args)}: exit {r.returncode}, {r.stderr.strip()}')
for bad in ['nan', 'inf', '1e999', '']:
    r = run([offline, '--no-progress', '-p', f'tilt_tau_s={bad}', p('good.lcm')])
    check(r.returncode == 2 and '--param' in r.stderr, f'ht-filter-offline -p tilt_tau_s={bad!r}: exit {r.returncode}')

if src:
    for name, msg in (('empty.lcm', 'empty file'), ('random.lcm', 'not an LCM event log')):
        r = run(['bash', os.path.join(src, 'scripts', 'replay.sh'), p(name), '--no-progress'])
        check(r.returncode == 2 and msg in r.stderr and 'new estimates in' not in r.stdout,
              f'./ht replay {name}: exit {r.returncode}, says "{msg}"')
print('bad input: passed')
