#!/usr/bin/env python3
"""plot_log.py (./ht plot) on logs with HAND_JOINTS: the joint angle figures and the printed RMSE table.

usage: plot_hand_test.py SOURCE_DIR    (PYTHONPATH: the generated types and tools/)

A log written here with known joint angles: HAND_JOINTS every 10 ms whose angles are the truth plus a
known error per joint, HAND_JOINTS_TRUTH 1 ms before each step, and a decoy truth 0.4 ms after each
step 50 deg off (a nearest-in-time match takes it); 50 steps without truth (the first matched to
the one 11 ms before it, the others beyond 20 ms: unmatched); the events in a shuffled order (a multicast log is not in time
order); an undecodable and an inconsistent HAND_JOINTS. The printed RMSE per joint type must equal the
one computed here by a plain scan for the latest truth at or before each step within 20 ms. Catches: matching by position in the log, by the
nearest truth (the decoy) instead of the latest at or before, angles of the wrong segment or index,
radians, the pooled 2dof figure wrong, unmatched steps counted. tools/hand_report.py on the same log
gives the same figures (one rule, tools/handjoints.py). A consistent step of another model as the
latest (both tools crashed or drew the wrong model) and steps whose parents form a cycle (an endless
loop) are survived. Also: a log without HAND_JOINTS plots as before (no hand figures, no table);
HAND_JOINTS without truth: the figures, no table.
"""
import math, os, random, re, subprocess, sys, tempfile

import lcm
from ht import hand_joints_t, orient_t, ground_truth_t

src = sys.argv[1]
tmp = tempfile.mkdtemp(prefix='ht-plothand-')
fails = 0


def check(ok, what):
    global fails
    print(('ok: ' if ok else 'FAIL: ') + what, flush=True)
    fails += not ok


NAMES = ['hand', 'index1', 'index2', 'index3', 'thumb1', 'thumb2']
PARENT = [-1, 0, 1, 2, 0, 4]
JOINT = [0, 2, 1, 1, 2, 1]
T0 = 1_700_000_000_000_000
N = 1000
NO_TRUTH = range(300, 350)


def truth_angle(i, a, u):
    return 0.8 * math.sin(1e-6 * u * (0.5 + 0.1 * i) + a) * (a == 0) + 0.2 * math.cos(1e-6 * u * 0.3 + i) * (a == 1)


def err_deg(i, a, k):
    return (0.5 + 0.4 * i + 1.3 * a) * math.sin(0.37 * k + i) + 0.2 * (i - 2) * (a + 1)


def msg(u, angles, heading):
    m = hand_joints_t()
    n = len(NAMES)
    m.utime, m.model, m.heading, m.n_segments = u, 'test', heading, n
    m.segment, m.sensor, m.parent, m.joint = NAMES, [x.upper() for x in NAMES], PARENT, JOINT
    m.n_q, m.q_wxyz = 4 * n, [1.0, 0.0, 0.0, 0.0] * n
    m.n_angles, m.angle_rad = 3 * n, angles
    m.residual_rad, m.heading_offset_rad = [0.0] * n, [0.0] * n
    m.flags = [hand_joints_t.FLAG_VALID] * n
    return m


def angles(u, k=None):
    out = []
    for i in range(len(NAMES)):
        for a in range(3):
            v = truth_angle(i, a, u) if a < JOINT[i] else 0.0
            if k is not None and a < JOINT[i]:
                v += math.radians(err_deg(i, a, k))
            out.append(v)
    return out


events = []
truths = []  # (utime, angles rad) in time order
ests = []
for k in range(N):
    u = T0 + 10000 * k
    ests.append((u, angles(u - 1000, k)))
    if k not in NO_TRUTH:
        truths.append((u - 1000, angles(u - 1000)))
    if k not in range(NO_TRUTH.start - 1, NO_TRUTH.stop):  # a decoy: after the step (none in and just before the gap)
        truths.append((u + 400, [x + math.radians(50) for x in angles(u + 400)]))
for u, a in ests:
    events.append((u, 'HAND_JOINTS', msg(u, a, 'constraint').encode()))
for u, a in truths:
    events.append((u, 'HAND_JOINTS_TRUTH', msg(u, a, 'truth').encode()))
# the expected errors, by a plain scan: the latest truth at or before each step, within 20 ms
se = {}  # (type, angle or 'pooled') -> [sum e^2, n]
matched = 0
j = -1
for u, a in ests:
    while j + 1 < len(truths) and truths[j + 1][0] <= u:
        j += 1
    if j < 0 or u - truths[j][0] > 20000:
        continue
    matched += 1
    for i in range(1, len(NAMES)):
        for x in range(JOINT[i]):
            e = math.degrees(a[3 * i + x] - truths[j][1][3 * i + x])
            for key in ((JOINT[i], x), (JOINT[i], 'pooled')):
                s = se.setdefault(key, [0.0, 0])
                s[0] += e * e
                s[1] += 1
bad = msg(T0, angles(T0), 'constraint')
bad.n_angles, bad.angle_rad = 3, [0.0, 0.0, 0.0]
events += [(T0 + 5, 'HAND_JOINTS', b'\x00junk'), (T0 + 6, 'HAND_JOINTS', bad.encode())]
random.Random(7).shuffle(events)
log = os.path.join(tmp, 'hand.lcm')
w = lcm.EventLog(log, 'w', overwrite=True)
for ts, c, d in events:
    w.write_event(ts, c, d)
w.close()
want = {k: math.sqrt(s[0] / s[1]) for k, s in se.items()}

plot = os.path.join(src, 'tools', 'plot_log.py')
r = subprocess.run([sys.executable, plot, log, '--out', os.path.join(tmp, 'p1')], capture_output=True, text=True, timeout=300)
print(r.stdout)
check(r.returncode == 0 and 'Traceback' not in r.stderr, f'plot_log on the hand log: exit 0 ({r.stderr.strip()[-300:]})')
check('2 event(s) did not decode' in r.stderr or ('HAND_JOINTS 2' in r.stderr), f'the junk and the inconsistent HAND_JOINTS counted ({r.stderr.strip()})')
check(f'{matched} of {N} steps matched' in r.stdout and matched < N - 40, f'{matched} of {N} steps matched')
got = {}
for line in r.stdout.splitlines():
    mm = re.match(r'^(hinge|2dof|3dof)\s+(flexion|abduction|axial|\(pooled\))\s+([0-9.]+)\s+(\d+)', line)
    if mm:
        jt = {'hinge': 1, '2dof': 2, '3dof': 3}[mm.group(1)]
        a = {'flexion': 0, 'abduction': 1, 'axial': 2, '(pooled)': 'pooled'}[mm.group(2)]
        got[(jt, a)] = (float(mm.group(3)), int(mm.group(4)))
for key in [(1, 0), (2, 0), (2, 1), (2, 'pooled')]:
    g = got.get(key)
    check(g is not None and abs(g[0] - want[key]) < 0.006 and g[1] == se[key][1],
          f'type {key}: printed RMSE {g} = computed {want[key]:.3f} deg over {se[key][1]} samples')
check((1, 'pooled') not in got, 'no pooled row for a one-angle type')
figs = sorted(f for f in os.listdir(os.path.join(tmp, 'p1')))
check(figs == ['hand_index1.png', 'hand_thumb1.png']
      and all(os.path.getsize(os.path.join(tmp, 'p1', f)) > 10000 for f in figs), f'one figure per finger: {figs}')
check(all('RMSE' not in line or line.startswith('type') or re.match(r'^(joint|hinge|2dof)', line) for line in r.stdout.splitlines()),
      'stdout: the table and the figures')

# tools/hand_report.py (the demo's report) by the same rule, on the same shuffled log: per joint type
# all its angles pooled (hinge: flexion; 2dof: flexion and abduction)
rep = os.path.join(src, 'tools', 'hand_report.py')
r = subprocess.run([sys.executable, rep, log], capture_output=True, text=True, timeout=300)
print(r.stdout)
check(r.returncode == 0 and 'Traceback' not in r.stderr and 'HAND_JOINTS 2' in r.stderr,
      f'hand_report on the shuffled log: exit 0, the 2 bad ones counted ({r.stderr.strip()[-300:]})')
for name, key in (('hinge', (1, 0)), ('2dof', (2, 'pooled'))):
    mm = re.search(rf'^{name}: RMSE ([0-9.]+) deg over (\d+) angle samples', r.stdout, re.M)
    check(mm is not None and abs(float(mm.group(1)) - want[key]) < 0.006 and int(mm.group(2)) == se[key][1],
          f'hand_report {name}: {mm.group(0) if mm else None} = computed {want[key]:.3f} deg over {se[key][1]}')
check(f'{N} HAND_JOINTS ({matched} matched)' in r.stdout, f'hand_report: {matched} of {N} steps matched')

# a consistent HAND_JOINTS of another model (index2 a 3dof joint) as the latest step, 30 ms after the
# last truth (unmatched: the figures stay those above): both tools go on
odd = msg(T0 + 10000 * N + 30000, angles(T0 + 10000 * N - 1000), 'constraint')
odd.joint = [0, 2, 3, 1, 2, 1]
log4 = os.path.join(tmp, 'other_model.lcm')
w = lcm.EventLog(log4, 'w', overwrite=True)
for ts, c, d in events + [(T0 + 10000 * N + 30000, 'HAND_JOINTS', odd.encode())]:
    w.write_event(ts, c, d)
w.close()
r = subprocess.run([sys.executable, plot, log4, '--out', os.path.join(tmp, 'p4')], capture_output=True, text=True, timeout=300)
check(r.returncode == 0 and 'Traceback' not in r.stderr and re.search(r'^hinge\s+flexion\s+1\.39', r.stdout, re.M)
      and sorted(os.listdir(os.path.join(tmp, 'p4'))) == ['hand_index1.png', 'hand_thumb1.png'],
      f'plot_log with a step of another model last: the table and the figures of the model most steps have ({r.stderr.strip()[-300:]})')
r = subprocess.run([sys.executable, rep, log4], capture_output=True, text=True, timeout=300)
check(r.returncode == 0 and 'Traceback' not in r.stderr and re.search(r'^hinge: RMSE 1\.39', r.stdout, re.M),
      f'hand_report with a step of another model last ({r.stdout.strip()[-200:]} {r.stderr.strip()[-300:]})')
# a step whose parents form a cycle (no root): counted and skipped, not an endless loop
cyc = msg(T0 + 10000 * N + 5, angles(T0 + 10000 * N - 1000), 'constraint')
cyc.parent = [1, 0, 1, 2, 0, 4]
log5 = os.path.join(tmp, 'cycle.lcm')
w = lcm.EventLog(log5, 'w', overwrite=True)
for ts, c, d in events + [(T0 + 10000 * N + 5, 'HAND_JOINTS', cyc.encode())] * 3:
    w.write_event(ts, c, d)
w.close()
for tool in (plot, rep):
    r = subprocess.run([sys.executable, tool, log5] + (['--out', os.path.join(tmp, 'p5')] if tool == plot else []),
                       capture_output=True, text=True, timeout=120)
    check(r.returncode == 0 and 'HAND_JOINTS 5' in r.stderr, f'{os.path.basename(tool)}: steps whose parents form a cycle counted and skipped ({r.stderr.strip()[-200:]})')

# HAND_JOINTS without truth
log2 = os.path.join(tmp, 'notruth.lcm')
w = lcm.EventLog(log2, 'w', overwrite=True)
for ts, c, d in sorted(events):
    if c == 'HAND_JOINTS':
        w.write_event(ts, c, d)
w.close()
r = subprocess.run([sys.executable, plot, log2, '--out', os.path.join(tmp, 'p2')], capture_output=True, text=True, timeout=300)
check(r.returncode == 0 and 'RMSE' not in r.stdout and sorted(os.listdir(os.path.join(tmp, 'p2'))) == ['hand_index1.png', 'hand_thumb1.png'],
      f'HAND_JOINTS without truth: the figures, no RMSE table ({r.stdout.strip()[:200]} {r.stderr.strip()[-200:]})')

# a log without HAND_JOINTS: as before
log3 = os.path.join(tmp, 'plain.lcm')
w = lcm.EventLog(log3, 'w', overwrite=True)
for k in range(200):
    u = T0 + 10000 * k
    o = orient_t()
    o.utime, o.device_utime, o.seq, o.sensor, o.mode = u, k * 10000, k, 'HAND', 'robust'
    o.q_wxyz, o.flags = [math.cos(0.001 * k), 0.0, 0.0, math.sin(0.001 * k)], orient_t.FLAG_VALID
    w.write_event(u, 'ORIENT_HAND', o.encode())
    t = ground_truth_t()
    for f, v in (('utime', u), ('device_utime', k * 10000), ('sensor', 'HAND'), ('valid', 1)):
        setattr(t, f, v)
    t.q_wxyz = [math.cos(0.001 * k), 0.0, 0.0, math.sin(0.001 * k)]
    for f in t.__slots__:
        if getattr(t, f, None) is None:
            setattr(t, f, 0 if f != 'source' else '')
    try:
        w.write_event(u, 'TRUTH_HAND', t.encode())
    except Exception as e:  # noqa: BLE001 - the type's other fields: left to their defaults
        print(f'note: no TRUTH_HAND written ({e})')
        break
w.close()
r = subprocess.run([sys.executable, plot, log3, '--out', os.path.join(tmp, 'p3')], capture_output=True, text=True, timeout=300)
figs = sorted(os.listdir(os.path.join(tmp, 'p3')))
check(r.returncode == 0 and 'joint angles' not in r.stdout and 'quaternions_HAND.png' in figs
      and not any(f.startswith('hand_') for f in figs), f'a log without HAND_JOINTS: the usual figures only ({figs}; {r.stderr.strip()[-200:]})')

print(f'{fails} failed' if fails else 'all passed')
sys.exit(1 if fails else 0)
