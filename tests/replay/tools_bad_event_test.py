#!/usr/bin/env python3
"""session_report and plot_log on a session log that holds undecodable ORIENT_ / TRUTH_ / IMU_ events
(a log of a bus anyone can send to): no traceback, the good events used, the bad ones counted.
usage: tools_bad_event_test.py BIN_DIR SOURCE_DIR"""
import os, subprocess, sys, tempfile

import lcm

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
print('tools_bad_event: ' + ('FAILED' if fails else 'passed'))
sys.exit(1 if fails else 0)
