#!/usr/bin/env python3
"""A moving glove16 hand on HAND_JOINTS (and a truth 5 deg away on HAND_JOINTS_TRUTH), live over LCM,
for the browser test of the viewer's skeleton. The model (names, parents, joints) is read from
configs/glove16.conf; the angles are known functions of time, the quaternions composed from them
(q_child = q_parent (x) Ry(flexion) (x) Rz(abduction), the root turning about z and y). Every 25th
message is a hostile one (n_q wrong, a cycle, a NaN quaternion): the viewer must count and skip them.

usage: hand_stream.py SECONDS    (LCM_DEFAULT_URL, PYTHONPATH set by the caller)
"""
import math, os, re, sys, time

import lcm
from ht import hand_joints_t

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
JOINTS = {'free': 0, 'hinge': 1, '2dof': 2, '3dof': 3}


def model():
    text = open(os.path.join(ROOT, 'configs', 'glove16.conf')).read()
    segs = []
    for name, body in re.findall(r'^\[segment (\w+)\]\s*\n((?:(?!\[).*\n?)*)', text, re.M):
        kv = dict((k, v.split('#')[0].strip()) for k, v in re.findall(r'^(\w+)\s*=\s*(.*)$', body, re.M))
        segs.append((name, kv['sensor'], kv.get('parent', ''), JOINTS[kv['joint']]))
    names = [s[0] for s in segs]
    return [(n, sen, names.index(p) if p else -1, j) for n, sen, p, j in segs]


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def rot(axis, a):
    v = [0.0, 0.0, 0.0]
    v['xyz'.index(axis)] = math.sin(a / 2)
    return [math.cos(a / 2)] + v


def make(segs, t, utime, offset_rad):
    m = hand_joints_t()
    n = len(segs)
    # markup in a string from the network: the page must show it as text
    m.utime, m.model, m.heading, m.n_segments = utime, 'glove16', 'truth' if offset_rad else 'constraint<img id="inj" src="x">', n
    m.segment = [s[0] for s in segs]
    m.sensor = [s[1] for s in segs]
    m.parent = [s[2] for s in segs]
    m.joint = [s[3] for s in segs]
    qs, ang = [], []
    for i, (_, _, p, j) in enumerate(segs):
        a = [0.0, 0.0, 0.0]
        if j >= 1:
            a[0] = 0.6 + 0.6 * math.sin(0.8 * t + 0.4 * i) + offset_rad
        if j >= 2:
            a[1] = 0.2 * math.sin(0.5 * t + i)
        ang += a
        if p < 0:
            q = qmul(rot('z', 0.6 * math.sin(0.3 * t)), rot('y', 0.3 * math.sin(0.45 * t)))
        else:
            q = qmul(qs[p], qmul(rot('y', a[0]), rot('z', a[1])))
        qs.append(q)
    m.n_q, m.q_wxyz = 4 * n, [x for q in qs for x in q]
    m.n_angles, m.angle_rad = 3 * n, ang
    m.residual_rad = [0.0] * n
    m.heading_offset_rad = [0.0] * n
    m.flags = [hand_joints_t.FLAG_VALID] * n
    m.flags[5] |= hand_joints_t.FLAG_LOW_QUALITY  # index2
    m.flags[8] = 0                                # middle2: not valid
    return m


def main():
    seconds = float(sys.argv[1])
    segs = model()
    lc = lcm.LCM()
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < seconds:
        t = time.monotonic() - t0
        u = int(time.time() * 1e6)
        k += 1
        if k % 25 == 0:
            m = make(segs, t, u, 0.0)
            kind = (k // 25) % 3
            if kind == 0:
                m.n_q -= 4
                m.q_wxyz = m.q_wxyz[:-4]
            elif kind == 1:
                m.parent[2], m.parent[3] = 3, 2
            else:
                m.q_wxyz[4 * 6] = float('nan')
            lc.publish('HAND_JOINTS', m.encode())
        else:
            lc.publish('HAND_JOINTS', make(segs, t, u, 0.0).encode())
            lc.publish('HAND_JOINTS_TRUTH', make(segs, t, u, math.radians(5)).encode())
        time.sleep(0.02)


if __name__ == '__main__':
    main()
