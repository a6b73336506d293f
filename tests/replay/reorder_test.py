#!/usr/bin/env python3
"""A log of a multicast bus is not causally ordered: the replay comparison, the session report and
the plots must give the same answer whatever the order of the events.

usage: reorder_test.py BIN_DIR SOURCE_DIR

A session log is made without any process (ht-sim-log, then ht-filter-offline's estimates merged
in after their samples), then rewritten by reorder_log.py: every estimate before the sample it
answers and the channels interleaved at random within windows (each channel in its own order), and
once shuffled freely (one channel's events out of order too). Then:
- ht-filter-offline --compare: every recorded estimate compared and bit-identical on the ordered and
  the reordered log, the same table; with samples and estimates dropped, the counts of recorded
  estimates with no input and of inputs with no recorded estimate are exactly the dropped ones;
- the timestamps going backwards are warned about once, with their count;
- session_report.py and plot_log.py: the same table and byte-identical figures on every order.
"""
import os, re, subprocess, sys, tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pty'))
from harness import check, fail  # noqa: E402

import lcm
from ht import imu_t, orient_t

bindir, src = sys.argv[1], sys.argv[2]
here = os.path.dirname(os.path.abspath(__file__))
tmp = tempfile.mkdtemp(prefix='ht-reorder-')
py = sys.executable
MODES = ['robust', 'gmv']
SECONDS, RATE = 12, 100


def run(args, **kw):
    r = subprocess.run(args, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        fail(f'{" ".join(args)} exited {r.returncode}')
    return r


def p(name):
    return os.path.join(tmp, name)


def reorder(*args):
    run([py, os.path.join(here, 'reorder_log.py'), *args])


def compare(log):
    r = run([os.path.join(bindir, 'ht-filter-offline'), '--compare', '--no-progress', '-m', ','.join(MODES), log])
    rows = {(s, m): tuple(int(x) for x in rest)
            for s, m, *rest in re.findall(r'^\| (\w+) \| ([\w-]+) \| (\d+) \| (\d+) \| [^|]+ \| [^|]+ \| (\d+) \| (\d+) \|$',
                                           r.stdout, re.M)}
    table = [l for l in r.stdout.splitlines() if l.startswith('|') or l.startswith('compare:')]
    return rows, table, r.stderr


def expected(log):
    """Per (sensor, mode): (compared, recorded with no input, inputs with no recorded), from the log itself."""
    inputs, recorded, n_back, prev = {}, {}, 0, None
    for ev in lcm.EventLog(log, 'r'):
        if prev is not None and ev.timestamp < prev:
            n_back += 1
        prev = ev.timestamp
        if ev.channel.startswith('IMU_'):
            m = imu_t.decode(ev.data)
            inputs.setdefault(m.sensor, set()).add(m.seq)
        elif ev.channel.startswith('ORIENT_'):
            o = orient_t.decode(ev.data)
            recorded.setdefault((o.sensor, o.mode), set()).add(o.seq)
    out = {}
    for s in inputs:
        for m in MODES:
            i, r = inputs[s], recorded.get((s, m), set())
            out[(s, m)] = (len(i & r), len(r - i), len(i - r))
    return out, n_back


# a causally ordered session: each sample followed by its estimates
run([os.path.join(bindir, 'ht-sim-log'), '-q', '--seconds', str(SECONDS), '--rate', str(RATE), '--seed', '3', p('sim.lcm')])
run([os.path.join(bindir, 'ht-filter-offline'), '--no-progress', '-q', '-m', ','.join(MODES), '-l', p('est.lcm'), p('sim.lcm')])
reorder('merge', p('sim.lcm'), p('est.lcm'), p('ordered.lcm'))
reorder('permute', p('ordered.lcm'), p('reordered.lcm'), '--seed', '7', '--window', '64')
reorder('permute', p('ordered.lcm'), p('shuffled.lcm'), '--seed', '8', '--window', '64', '--any-order')
reorder('permute', p('ordered.lcm'), p('dropped.lcm'), '--seed', '9', '--window', '64',
        '--drop-last', 'IMU_HAND:5', '--drop-every', 'ORIENT_INDEX:97', '--drop-every', 'ORIENT_HAND_GMV:250')

exp, back0 = expected(p('ordered.lcm'))
n_samples = exp[('HAND', 'robust')][0]
check(back0 == 0 and n_samples == SECONDS * RATE, f'the ordered log: time stamps in order, {n_samples} samples per sensor')
rows0, table0, err0 = compare(p('ordered.lcm'))
check(len(rows0) == 4 and all(v == (n_samples, n_samples, 0, 0) for v in rows0.values()),
      f'ordered log: every recorded estimate compared and bit-identical, none unmatched: {rows0}')
check('backwards' not in err0, 'ordered log: no warning about time stamps')

rows1, table1, err1 = compare(p('reordered.lcm'))
_, back1 = expected(p('reordered.lcm'))
check(back1 > 100, f'the reordered log has its time stamps going backwards {back1} times')
check(rows1 == rows0 and table1 == table0,
      f'reordered log (every estimate before its sample, windows interleaved): the same comparison {rows1}')
warn = [l for l in err1.splitlines() if 'backwards' in l]
check(len(warn) == 1 and f'backwards {back1} times' in warn[0], f'warned once with the count: {warn}')

rows2, _, _ = compare(p('dropped.lcm'))
exp2, _ = expected(p('dropped.lcm'))
got2 = {k: (v[0], v[2], v[3]) for k, v in rows2.items()}
check(got2 == exp2, f'samples and estimates dropped: compared / recorded with no input / inputs with no recorded '
      f'exactly as in the log: {got2}')
check(exp2[('HAND', 'robust')][1] == 5 and exp2[('INDEX', 'robust')][2] == n_samples // 97
      and exp2[('HAND', 'gmv')][1] + exp2[('HAND', 'gmv')][2] >= 5, 'the drops are the ones made')
check(all(v[0] == v[1] for v in rows2.values()), 'the estimates that remain compared are all bit-identical')

# the session report and the plots, on every order
tools = os.path.join(src, 'tools')
rep, figs = {}, {}
for name in ('ordered', 'reordered', 'shuffled'):
    r = run([py, os.path.join(tools, 'session_report.py'), p(f'{name}.lcm')])
    rep[name] = r.stdout
    out = p(f'plots-{name}')
    r = run([py, os.path.join(tools, 'plot_log.py'), p(f'{name}.lcm'), '--out', out])
    figs[name] = {os.path.basename(f): open(f, 'rb').read() for f in r.stdout.split()}
print(rep['ordered'])
check(rep['ordered'].count('\n') >= 6, 'session report: a table of 2 sensors x 2 modes')
for name in ('reordered', 'shuffled'):
    check(rep[name] == rep['ordered'], f'session report on the {name} log: the same table')
    check(len(figs['ordered']) == 6 and figs[name] == figs['ordered'],
          f'plots of the {name} log: the same {len(figs[name])} figures, byte for byte')
print('reorder: passed')
