#!/usr/bin/env python3
"""ht-viewer's HAND_JOINTS handling (tools/viewer/viewer.py State, no network): what the page is sent.

usage: viewer_hand_test.py    (PYTHONPATH: the generated Python types)

- a good message: every segment's name, parent, joint type, quaternion, angles in degrees (as many as
  the type has), flags as sent (catches: radians sent as degrees, angles of the wrong segment, the
  flat arrays sliced with the wrong stride, a flag bit misread);
- the lengths: from --config (the values the file says), from the log's HT_SESSION config, from the
  shipped configs/<model>.conf (compared with the file, parsed here with a regex of its own), else
  0.04 m, and the page told which (catches: a source skipped or taken in the wrong order, lengths
  of the wrong segment);
- hostile messages: n_q != 4 n_segments, n_angles != 3 n_segments, parents out of range or themselves,
  a cycle, two roots, none, unknown joint type, NaN / non-unit quaternions, non-finite angles and
  residuals, no segments, too many, over-long and duplicate names, junk, truncated bytes, another
  type: each counted bad (by channel), the hand shown before kept, no exception, the state strict JSON
  (catches: a missing check - the page would draw a cycle forever or NaN - or a crash of the handler);
- an older step after a newer one is counted late and not shown; one far older (a new session) is;
- the live path's receiver child: export -> JSON -> merge keeps the hand and its counters;
- replay() of a log with HT_SESSION, good and hostile HAND_JOINTS and the truth.
"""
import json, math, os, re, sys, tempfile, threading

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, '..', '..'))
sys.path.insert(0, os.path.join(ROOT, 'tools', 'viewer'))
import lcm  # noqa: E402
from ht import hand_joints_t, orient_t, session_t  # noqa: E402
import viewer  # noqa: E402

failures = []


def check(ok, what):
    print(('ok: ' if ok else 'FAIL: ') + what, flush=True)
    if not ok:
        failures.append(what)


def strict(snap):
    try:
        json.dumps(snap, allow_nan=False)
        return True
    except ValueError:
        return False


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def rot(axis, a):
    v = [0.0, 0.0, 0.0]
    v['xyz'.index(axis)] = math.sin(a / 2)
    return [math.cos(a / 2)] + v


# a small hand: root, a 2dof finger base, two hinges; and a second finger (3dof, to see axial)
NAMES = ['hand', 'index1', 'index2', 'index3', 'thumb1']
PARENT = [-1, 0, 1, 2, 0]
JOINT = [0, 2, 1, 1, 3]


def msg(utime, flex=0.3, model='glove16', names=NAMES, parent=PARENT, joint=JOINT):
    m = hand_joints_t()
    n = len(names)
    m.utime, m.model, m.heading, m.n_segments = utime, model, 'constraint', n
    m.segment, m.sensor, m.parent, m.joint = list(names), [x.upper() for x in names], list(parent), list(joint)
    ang = []
    qs = []
    for i in range(n):
        a = [0.0, 0.0, 0.0]
        if joint[i] >= 1:
            a[0] = flex * (i + 1)
        if joint[i] >= 2:
            a[1] = -0.1 * i
        if joint[i] == 3:
            a[2] = 0.05
        ang += a
        q = rot('z', 0.2) if parent[i] < 0 else qmul(qs[parent[i]], qmul(rot('y', a[0]), qmul(rot('z', a[1]), rot('x', a[2]))))
        qs.append(q)
    m.n_q, m.q_wxyz = 4 * n, [x for q in qs for x in q]
    m.n_angles, m.angle_rad = 3 * n, ang
    m.residual_rad = [0.01 * i for i in range(n)]
    m.heading_offset_rad = [0.0] * n
    m.flags = [hand_joints_t.FLAG_VALID] * n
    m.flags[2] |= hand_joints_t.FLAG_LOW_QUALITY
    m.flags[3] = 0
    m.flags[4] |= hand_joints_t.FLAG_HEADING_WEAK
    return m


SHIPPED = viewer.shipped_models()

# --- a good message
st = viewer.State(shipped=SHIPPED)
m = msg(1_000_000)
st.handle('HAND_JOINTS', m.encode())
snap = st.snapshot()
h = snap['hand']
check(st.bad == 0 and h is not None and h['n'] == 1, f'a good HAND_JOINTS is shown (bad {st.bad}: {st.last_bad})')
if h:
    segs = h['segments']
    check([s['name'] for s in segs] == NAMES and [s['parent'] for s in segs] == PARENT
          and [s['joint'] for s in segs] == ['free', '2dof', 'hinge', 'hinge', '3dof'], 'names, parents, joint types as sent')
    okq = all(max(abs(a - b) for a, b in zip(s['q'], m.q_wxyz[4 * i:4 * i + 4])) < 1e-12 for i, s in enumerate(segs))
    check(okq, 'each segment its own quaternion (4 per segment)')
    want = [[], [0.6, -0.1], [0.9], [1.2], [1.5, -0.4, 0.05]]
    got = [s['angles_deg'] for s in segs]
    check(all(len(g) == len(w) and all(abs(x - math.degrees(y)) < 1e-9 for x, y in zip(g, w)) for g, w in zip(got, want)),
          f'angles in degrees, as many as the joint type has ({[[round(x, 2) for x in g] for g in got]})')
    check([s['valid'] for s in segs] == [True, True, True, False, True] and [s['low_quality'] for s in segs] == [False, False, True, False, False]
          and [s['heading_weak'] for s in segs] == [False, False, False, False, True], 'the flags: valid, low quality, heading weak')
    check(abs(segs[2]['residual_deg'] - math.degrees(0.02)) < 1e-9, 'the residual in degrees')
check(snap['hand_truth'] is None, 'no truth until HAND_JOINTS_TRUTH')
check(h['stale'] is False and 0 <= h['age_s'] < 0.5, f"just arrived: not stale (age {h['age_s']} s)")
st_old = viewer.State(stale_s=0.05, shipped=SHIPPED)
st_old.handle('HAND_JOINTS', m.encode())
import time  # noqa: E402
time.sleep(0.1)
check(st_old.snapshot()['hand']['stale'] is True, 'no step for longer than --stale-s: the hand is stale')
check(strict(snap), 'the state is strict JSON')

# --- lengths
conf_text = open(os.path.join(ROOT, 'configs', 'glove16.conf')).read()
shipped_len = {}
for sec, body in re.findall(r'^\[segment (\w+)\]\s*\n((?:(?!\[).*\n?)*)', conf_text, re.M):
    mm = re.search(r'^length_m\s*=\s*([0-9.]+)', body, re.M)
    shipped_len[sec] = float(mm.group(1)) if mm else 0.04
want = [shipped_len[x] for x in NAMES]
check(h['lengths_m'] == want and 'configs/glove16.conf' in h['lengths_from'],
      f"model glove16, no config: the shipped configs/glove16.conf's lengths {want} ({h['lengths_m']}, from {h['lengths_from']!r})")
with tempfile.TemporaryDirectory() as tmp:
    cfg = os.path.join(tmp, 'my.conf')
    with open(cfg, 'w') as f:
        f.write('[hand]\nmodel = glove16\n[segment hand]  \nsensor = HAND\njoint = free\nlength_m = 0.101 # mine\n'
                '[segment index1]\nparent = hand\nlength_m = 0.052\n[segment index2]\nparent = index1\n')
    st2 = viewer.State(config=cfg, shipped=SHIPPED)
    st2.handle('HAND_JOINTS', m.encode())
    h2 = st2.snapshot()['hand']
    check(h2['lengths_m'] == [0.101, 0.052, 0.04, 0.04, 0.04] and h2['lengths_from'].startswith('--config my.conf'),
          f"--config: its lengths, 0.04 for a segment without length_m or not in it ({h2['lengths_m']}, {h2['lengths_from']!r})")
    # the log's session config (HT_SESSION) before the shipped one, after --config
    ses = session_t()
    ses.utime, ses.session_id, ses.version, ses.n_sensors, ses.sensors, ses.serial_numbers, ses.protocols = 1, 'S1', 'v', 0, [], [], []
    ses.config = '[hand]\nmodel = glove16\n[segment hand]\nlength_m = 0.07\n[segment index3]\nlength_m = 0.019\n'
    ses.file_index = ses.run_first_index = 0
    st3 = viewer.State(shipped=SHIPPED)
    st3.handle('HT_SESSION', ses.encode())
    st3.handle('HAND_JOINTS', m.encode())
    h3 = st3.snapshot()['hand']
    check(h3['lengths_m'] == [0.07, 0.04, 0.04, 0.019, 0.04] and 'HT_SESSION S1' in h3['lengths_from'],
          f"the log's HT_SESSION config ({h3['lengths_m']}, {h3['lengths_from']!r})")
    st2.handle('HT_SESSION', ses.encode())
    check(st2.snapshot()['hand']['lengths_m'][0] == 0.101, '--config wins over HT_SESSION')
st4 = viewer.State(shipped=SHIPPED)
st4.handle('HAND_JOINTS', msg(5, model='someone-elses').encode())
h4 = st4.snapshot()['hand']
check(h4['lengths_m'] == [0.04] * 5 and 'default' in h4['lengths_from'], f"an unknown model: 0.04 m, said ({h4['lengths_from']!r})")
st5 = viewer.State(shipped=SHIPPED)
st5.handle('HAND_JOINTS', msg(5, model='glove16', names=['a', 'b', 'c', 'd', 'e']).encode())
check(st5.snapshot()['hand']['lengths_m'] == [0.04] * 5, "a model name whose config names none of the segments: the default")

# --- hostile
def shown():
    h = dict(st.snapshot()['hand'])
    h.pop('age_s')  # the time since it arrived
    return h


def bad_variant(name, f=None, data=None):
    before = shown()
    bad0, ch0 = st.bad, st.bad_by_channel.get('HAND_JOINTS', 0)
    if data is None:
        mm = msg(2_000_000)
        f(mm)
        try:
            data = mm.encode()
        except Exception as e:  # noqa: BLE001
            check(False, f'{name}: cannot even encode ({e})')
            return
    try:
        st.handle('HAND_JOINTS', data)
    except Exception as e:  # noqa: BLE001
        check(False, f'{name}: the handler raised {e!r}')
        return
    after = st.snapshot()
    check(st.bad == bad0 + 1 and st.bad_by_channel.get('HAND_JOINTS') == ch0 + 1 and shown() == before and strict(after),
          f'{name}: counted bad, skipped ({st.last_bad})')


def setq(mm, i, q):
    mm.q_wxyz[4 * i:4 * i + 4] = q


def short_q(mm):
    mm.n_q -= 4
    mm.q_wxyz = mm.q_wxyz[:-4]


def short_a(mm):
    mm.n_angles -= 1
    mm.angle_rad = mm.angle_rad[:-1]


def cycle(mm):
    mm.parent[1], mm.parent[2] = 2, 1  # index1 <-> index2, the root still there


def no_root(mm):
    mm.parent[0] = 4  # hand -> thumb1 -> hand


def many(mm):
    n = 65
    mm.n_segments, mm.segment, mm.sensor = n, [f's{i}' for i in range(n)], [f'S{i}' for i in range(n)]
    mm.parent, mm.joint = [-1] + [0] * (n - 1), [0] + [1] * (n - 1)
    mm.n_q, mm.q_wxyz, mm.n_angles, mm.angle_rad = 4 * n, [1.0, 0, 0, 0] * n, 3 * n, [0.0] * (3 * n)
    mm.residual_rad, mm.heading_offset_rad, mm.flags = [0.0] * n, [0.0] * n, [1] * n


def none(mm):
    mm.n_segments = 0
    mm.segment = mm.sensor = mm.parent = mm.joint = mm.residual_rad = mm.heading_offset_rad = mm.flags = []
    mm.n_q = mm.n_angles = 0
    mm.q_wxyz = mm.angle_rad = []


variants = [
    ('n_q = 4 n_segments - 4', short_q),
    ('n_angles = 3 n_segments - 1', short_a),
    ('a parent out of range (5 of 5 segments)', lambda mm: mm.parent.__setitem__(3, 5)),
    ('a parent -2', lambda mm: mm.parent.__setitem__(3, -2)),
    ('a segment its own parent', lambda mm: mm.parent.__setitem__(3, 3)),
    ('a cycle beside the root', cycle),
    ('no root (the root in a cycle)', no_root),
    ('two roots', lambda mm: mm.parent.__setitem__(4, -1)),
    ('an unknown joint type', lambda mm: mm.joint.__setitem__(2, 7)),
    ('a NaN quaternion', lambda mm: setq(mm, 2, [math.nan, 0.0, 0.0, 0.0])),
    ('an infinite quaternion', lambda mm: setq(mm, 0, [math.inf, 0.0, 0.0, 0.0])),
    ('a non-unit quaternion (norm 1.01)', lambda mm: setq(mm, 1, [1.01, 0.0, 0.0, 0.0])),
    ('a zero quaternion', lambda mm: setq(mm, 1, [0.0, 0.0, 0.0, 0.0])),
    ('a NaN angle', lambda mm: mm.angle_rad.__setitem__(4, math.nan)),
    ('an infinite residual', lambda mm: mm.residual_rad.__setitem__(1, math.inf)),
    ('a NaN heading offset', lambda mm: mm.heading_offset_rad.__setitem__(1, math.nan)),
    ('no segments', none),
    ('65 segments', many),
    ('a 100-character segment name', lambda mm: mm.segment.__setitem__(1, 'x' * 100)),
    ('a segment name twice', lambda mm: mm.segment.__setitem__(2, 'index1')),
]
for name, f in variants:
    bad_variant(name, f)
good = msg(3_000_000).encode()
bad_variant('junk bytes', data=os.urandom(300))
bad_variant('truncated', data=good[:len(good) // 2])
bad_variant('empty', data=b'')
o = orient_t()
o.utime, o.device_utime, o.seq, o.sensor, o.mode, o.q_wxyz, o.flags = 1, -1, 0, 'HAND', 'robust', [1.0, 0, 0, 0], 1
bad_variant('an orient_t on HAND_JOINTS', data=o.encode())
st.handle('HAND_JOINTS', good)
check(st.snapshot()['hand']['utime'] == 3_000_000, 'a good message after them is shown')
st.handle('HT_SESSION', b'\x00junk')
check(st.bad_by_channel.get('HT_SESSION') == 1, 'a bad HT_SESSION counted too')

# --- order
late0 = st.late
st.handle('HAND_JOINTS', msg(2_500_000, flex=0.9).encode())
check(st.late == late0 + 1 and st.snapshot()['hand']['utime'] == 3_000_000, 'an older step after a newer one: late, not shown')
st.handle('HAND_JOINTS', msg(3_000_000 - 10_000_000).encode())
check(st.snapshot()['hand']['utime'] == -7_000_000, 'a step 10 s older (a new session) is shown')
st.handle('HAND_JOINTS_TRUTH', msg(3_000_000, flex=0.5).encode())
sn = st.snapshot()
check(sn['hand_truth'] is not None and abs(sn['hand_truth']['segments'][1]['angles_deg'][0] - math.degrees(1.0)) < 1e-9
      and sn['hand']['utime'] == -7_000_000, 'HAND_JOINTS_TRUTH: the truth, apart from the estimate')

# --- the live path: the receiver child's state merged into the viewer's
child = viewer.State()
child.handle('HAND_JOINTS', msg(7).encode())
child.handle('HAND_JOINTS', b'junk')
parent = viewer.State(shipped=SHIPPED)
parent.merge(json.loads(json.dumps(child.export())), {'hand_n': {'HAND_JOINTS': 3}})
ps = parent.snapshot()
check(ps['hand'] is not None and ps['hand']['utime'] == 7 and ps['hand']['n'] == 4 and ps['bad'] == 1
      and ps['hand']['lengths_m'] == want, f"the receiver child's hand merged (n {ps['hand'] and ps['hand']['n']}, bad {ps['bad']})")

# --- replay of a log
with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, 'h.lcm')
    log = lcm.EventLog(path, 'w', overwrite=True)
    log.write_event(1, 'HT_SESSION', ses.encode())
    for k in range(5):
        log.write_event(1000 * k + 2, 'HAND_JOINTS', msg(1000 * k + 2, flex=0.1 * k).encode())
        log.write_event(1000 * k + 3, 'HAND_JOINTS_TRUTH', msg(1000 * k + 2, flex=0.1 * k).encode())
    bm = msg(9000)
    bm.parent[3] = 5
    log.write_event(9000, 'HAND_JOINTS', bm.encode())
    log.close()
    rs = viewer.State(shipped=SHIPPED)
    viewer.replay(rs, path, 1000.0, False, threading.Event())
    s = rs.snapshot()
    check(s['replay']['done'] and s['replay']['events'] == 12 and s['bad'] == 1 and s['hand']['utime'] == 4002
          and s['hand']['n'] == 5 and s['hand_truth']['n'] == 5 and s['hand']['lengths_m'][0] == 0.07,
          f"replay: 5 steps and 5 truths shown, the bad one counted, lengths from the log's session ({s['replay']}, bad {s['bad']})")

print(f'{len(failures)} failed' if failures else 'all passed')
sys.exit(1 if failures else 0)
