#!/usr/bin/env python3
"""session_report, plot_log and hand_report on hostile logs: no traceback, the good events used, the
bad ones counted.
- undecodable ORIENT_ / TRUTH_ / IMU_ events (a log of a bus anyone can send to);
- a log damaged in the middle: a header with a channel length of 5000, an event on a channel that is
  not UTF-8, a header claiming 2 GB of data, and a truncated last event (liblcm's reader ends at the
  first bad header, raises UnicodeDecodeError on the channel, allocates the length): every real
  event still read (the same table as the clean log), the damage said on stderr;
- estimates that cannot be scored (a zero and a NaN quaternion as a run's first estimates, no device
  time): left out and counted, never tared on (a zero quaternion tare made every error 0 deg);
- one event's data length damaged: only that event lost (it swallowed the events after it);
- a FIFO with no writer, a directory: exit 1 with the reason (the FIFO blocked the tools for ever);
- nothing to score: exit 1 with a message (also with --out), not a traceback or an empty table.
usage: tools_bad_event_test.py BIN_DIR SOURCE_DIR"""
import os, re, struct, subprocess, sys, tempfile

import lcm
from ht import orient_t

bin_dir, src = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp(prefix='ht-toolsbad-')
fails = 0


def check(ok, what):
    global fails
    print(('ok: ' if ok else 'FAIL: ') + what)
    fails += not ok


def run(args):
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


sim, est, mix = (os.path.join(tmp, n) for n in ('sim.lcm', 'est.lcm', 'mix.lcm'))
r = run([os.path.join(bin_dir, 'ht-sim-log'), '--seconds', '5', sim])
check(r.returncode == 0, 'ht-sim-log wrote a session')
r = run([os.path.join(bin_dir, 'ht-filter-offline'), '-q', '--no-progress', '-m', 'robust', '-l', est, sim])
check(r.returncode == 0, 'ht-filter-offline estimated it')
out = lcm.EventLog(mix, 'w', overwrite=True)
for p in (sim, est):
    for ev in lcm.EventLog(p, 'r'):
        out.write_event(ev.timestamp, ev.channel, ev.data)
bad = {'ORIENT_HAND': b'\x00' * 8 + b'\xff' * 40, 'TRUTH_HAND': b'junk', 'IMU_HAND': b'\x01' * 30,
       'FILTER_DIAG_HAND': b''}
for i, (c, d) in enumerate(bad.items()):
    out.write_event(i + 1, c, d)
out.close()
tools = os.path.join(src, 'tools')
py = sys.executable
r = run([py, os.path.join(tools, 'session_report.py'), mix])
check(r.returncode == 0 and 'Traceback' not in r.stderr, f'session_report: exit 0, no traceback ({r.stderr.strip()[-300:]})')
check('| HAND | robust |' in r.stdout, 'session_report: the good estimates are scored')
check('2 event(s) did not decode' in r.stderr, 'session_report: the 2 bad ORIENT_/TRUTH_ events counted')
r = run([py, os.path.join(tools, 'plot_log.py'), mix, '--out', os.path.join(tmp, 'plots')])
check(r.returncode == 0 and 'Traceback' not in r.stderr, f'plot_log: exit 0, no traceback ({r.stderr.strip()[-300:]})')
check('4 event(s) did not decode' in r.stderr, 'plot_log: the 4 bad events counted')
check(os.path.exists(os.path.join(tmp, 'plots', 'error_HAND.png')), 'plot_log: the figures written')


def table(out):
    return [ln for ln in out.splitlines() if ln.startswith('| HAND |') or ln.startswith('| INDEX |')]


def write(path, evs):
    w = lcm.EventLog(path, 'w', overwrite=True)
    for ts, c, d in evs:
        w.write_event(ts, c, d)
    w.close()


good = []
for pth in (sim, est):
    good += [(ev.timestamp, ev.channel, ev.data) for ev in lcm.EventLog(pth, 'r')]
clean = os.path.join(tmp, 'clean.lcm')
write(clean, good)
r0 = run([py, os.path.join(tools, 'session_report.py'), clean])
want = table(r0.stdout)
check(r0.returncode == 0 and len(want) >= 1, f'session_report on the clean log: {want}')

# a log damaged in the middle
half, rest = os.path.join(tmp, 'half.lcm'), os.path.join(tmp, 'rest.lcm')
write(half, good[:len(good) // 2])
write(rest, good[len(good) // 2:])
hdr = struct.Struct('>IqqII')
bad_ch = b'ORIENT_\xff\xfe'
damage = (hdr.pack(0xEDA1DA01, 0, 1, 5000, 10) + b'x' * 20                      # channel length 5000
          + hdr.pack(0xEDA1DA01, 0, 1, len(bad_ch), 4) + bad_ch + b'abcd'      # not UTF-8
          + hdr.pack(0xEDA1DA01, 0, 1, 11, 0x7FFFFFF0) + b'ORIENT_HAND')       # 2 GB of data
last = open(half, 'rb').read()[:40]                                           # a cut event at the end
dmg = os.path.join(tmp, 'damaged.lcm')
open(dmg, 'wb').write(open(half, 'rb').read() + damage + open(rest, 'rb').read() + last)
r = run([py, os.path.join(tools, 'session_report.py'), dmg])
check(r.returncode == 0 and 'Traceback' not in r.stderr and table(r.stdout) == want,
      f'session_report on the damaged log: every real event read, the same table ({table(r.stdout)}; {r.stderr.strip()[-300:]})')
check('damaged log' in r.stderr and '2 damaged place' in r.stderr and 'not UTF-8' in r.stderr and 'truncated last event' in r.stderr,
      f'session_report: the damage said ({r.stderr.strip()[-400:]})')
r = run([py, os.path.join(tools, 'plot_log.py'), dmg, '--out', os.path.join(tmp, 'plots-dmg')])
check(r.returncode == 0 and 'Traceback' not in r.stderr and 'damaged log' in r.stderr
      and os.path.exists(os.path.join(tmp, 'plots-dmg', 'error_HAND.png')), f'plot_log on the damaged log ({r.stderr.strip()[-300:]})')
r = run([py, os.path.join(tools, 'hand_report.py'), dmg])
check(r.returncode == 1 and 'Traceback' not in r.stderr and 'nothing to compare' in r.stdout and 'damaged log' in r.stderr,
      f'hand_report on the damaged log without HAND_JOINTS: exit 1, said ({r.returncode}; {r.stdout.strip()[-200:]} {r.stderr.strip()[-200:]})')
# one event's data length damaged (+5000: inside the file): that event alone is lost, not the ones it
# would swallow
raw = bytearray(open(clean, 'rb').read())
offs, pos = [], 0
while pos + 28 <= len(raw):
    _, _, _, cl, dl = hdr.unpack_from(raw, pos)
    offs.append(pos)
    pos += 28 + cl + dl
mid = offs[len(offs) // 2]
_, _, _, cl, dl = hdr.unpack_from(raw, mid)
struct.pack_into('>I', raw, mid + 24, dl + 5000)
onelen = os.path.join(tmp, 'onelen.lcm')
open(onelen, 'wb').write(bytes(raw))
r = run([py, os.path.join(tools, 'session_report.py'), onelen])
check(r.returncode == 0 and f'{len(offs) - 1} event(s) read' in r.stderr and '1 damaged place' in r.stderr,
      f'a damaged data length: only that event lost, of {len(offs)} ({r.stderr.strip()[-200:]})')
for name, data in (('empty', b''), ('random', os.urandom(5000))):
    pth = os.path.join(tmp, name + '.lcm')
    open(pth, 'wb').write(data)
    for tool in ('session_report.py', 'plot_log.py', 'hand_report.py'):
        r = run([py, os.path.join(tools, tool), pth])
        check(r.returncode == 1 and 'Traceback' not in r.stderr, f'{tool} on {name} bytes: exit 1, no traceback ({r.stderr.strip()[-200:]})')
r = run([py, os.path.join(tools, 'session_report.py'), tmp])
check(r.returncode == 1 and 'Traceback' not in r.stderr and 'directory' in r.stderr.lower(), f'session_report on a directory: {r.stderr.strip()}')
fifo = os.path.join(tmp, 'fifo.lcm')
os.mkfifo(fifo)
for tool in ('session_report.py', 'plot_log.py', 'hand_report.py'):
    try:
        r = subprocess.run([py, os.path.join(tools, tool), fifo], capture_output=True, text=True, timeout=60)
        check(r.returncode == 1 and 'not a regular file' in r.stderr, f'{tool} on a FIFO: exit 1, said ({r.stderr.strip()[-200:]})')
    except subprocess.TimeoutExpired:
        check(False, f'{tool} on a FIFO with no writer: it hung')


def orient(u, dev, q, flags=orient_t.FLAG_VALID):
    o = orient_t()
    o.utime, o.device_utime, o.seq, o.sensor, o.mode, o.q_wxyz, o.flags = u, dev, 0, 'HAND', 'robust', q, flags
    return o.encode()


# estimates that cannot be scored, as a run's first: a zero and a NaN quaternion, no device time
firsts = sorted((ev.timestamp, orient_t.decode(ev.data)) for ev in lcm.EventLog(est, 'r') if ev.channel == 'ORIENT_HAND')
u0, m0 = next((u, m) for u, m in firsts if m.flags & orient_t.FLAG_VALID)
odd = [(u0, 'ORIENT_HAND', orient(m0.utime - 2, m0.device_utime, [0.0, 0.0, 0.0, 0.0])),
       (u0, 'ORIENT_HAND', orient(m0.utime - 1, m0.device_utime, [float('nan'), 0.0, 0.0, 1.0])),
       (u0, 'ORIENT_HAND', orient(m0.utime - 3, -1, [1.0, 0.0, 0.0, 0.0]))]
zq = os.path.join(tmp, 'zero.lcm')
write(zq, odd + good)
r = run([py, os.path.join(tools, 'session_report.py'), zq])
check(r.returncode == 0 and table(r.stdout) == want, f'zero, NaN and stamp-less estimates first: the same table as without them ({table(r.stdout)})')
check('0 valid TRUTH_* and 2 valid ORIENT_*' in r.stderr and '1 ORIENT_* without device time' in r.stderr,
      f'and counted ({r.stderr.strip()[-300:]})')

# nothing to score: truth, but no valid estimate
nothing = os.path.join(tmp, 'nothing.lcm')
write(nothing, [e for e in good if not e[1].startswith('ORIENT_')] + [(u0, 'ORIENT_HAND', orient(m0.utime, m0.device_utime, [1.0, 0, 0, 0], 0))])
for extra in ([], ['--out', os.path.join(tmp, 'nothing-out')]):
    r = run([py, os.path.join(tools, 'session_report.py'), nothing] + extra)
    check(r.returncode == 1 and 'Traceback' not in r.stderr and 'nothing to score' in r.stderr,
          f'nothing to score {extra}: exit 1 with a message ({r.returncode}; {r.stderr.strip()[-200:]})')
print('tools_bad_event: ' + ('FAILED' if fails else 'passed'))
sys.exit(1 if fails else 0)
