"""HAND_JOINTS against HAND_JOINTS_TRUTH, one rule for every tool (plot_log.py, hand_report.py):

- a message is used only if its arrays fit together and its angles are finite (hand_ok);
- steps and truths are taken in the order of their utime, never the log's (a log of a multicast
  bus is not in time order); equal stamps in a fixed order whatever the log's;
- a step's truth is the truth with the latest utime at or before the step's, at most MATCH_US
  older (match);
- angles are paired by segment name, for the angles both messages' joint types have (pairs);
- the RMSE counts every paired angle, VALID or not (how many were not is reported beside it)."""
import bisect
import math

from ht import hand_joints_t

MATCH_US = 20000          # a step's truth: the latest at or before it, at most this much older
ANGLES = ('flexion', 'abduction', 'axial')
DOF = {0: 0, 1: 1, 2: 2, 3: 3}   # angles per joint type (hand_joints_t.JOINT_*)
TYPE_NAMES = {1: 'hinge', 2: '2dof', 3: '3dof'}


def is_tree(parent):
    """One root (-1), every other parent an index, no cycle."""
    n = len(parent)
    if sum(p == -1 for p in parent) != 1 or not all(-1 <= p < n for p in parent):
        return False
    for i in range(n):
        k = 0
        while parent[i] != -1 and k <= n:
            i, k = parent[i], k + 1
        if k > n:
            return False
    return True


def hand_ok(m):
    """A HAND_JOINTS consistent enough to use: the flat arrays' lengths, known joint types, finite
    angles, the segments a tree."""
    n = m.n_segments
    return (0 < n <= 256 and m.n_angles == 3 * n and len(m.angle_rad) == 3 * n and len(m.segment) == n
            and len(m.parent) == n and len(m.joint) == n and len(m.flags) == n and all(j in DOF for j in m.joint)
            and all(math.isfinite(a) for a in m.angle_rad) and is_tree(m.parent))


def in_time_order(msgs):
    """The messages sorted by utime; equal stamps in a fixed order (by their bytes)."""
    return sorted(msgs, key=lambda m: (m.utime, m.encode()))


def match(joints, truth):
    """(step, truth or None) for each step of joints; both lists sorted by in_time_order."""
    tu = [m.utime for m in truth]
    for m in joints:
        k = bisect.bisect_right(tu, m.utime) - 1
        yield m, (truth[k] if k >= 0 and m.utime - tu[k] <= MATCH_US else None)


def pairs(m, t):
    """The paired angles of step m and its truth t: (segment, angle index, joint type, estimate deg,
    truth deg, not VALID) by segment name, for the angles both joint types have; the root (no
    joint angles) has none."""
    tidx = {n: i for i, n in enumerate(t.segment)}
    out = []
    for i, n in enumerate(m.segment):
        j = tidx.get(n)
        if j is None:
            continue
        jt = m.joint[i]
        for a in range(min(DOF[jt], DOF[t.joint[j]])):
            out.append((n, a, jt, math.degrees(m.angle_rad[3 * i + a]), math.degrees(t.angle_rad[3 * j + a]),
                        not m.flags[i] & hand_joints_t.FLAG_VALID))
    return out


def rmse_deg(errs):
    return math.sqrt(sum(e * e for e in errs) / len(errs)) if errs else float('nan')


def model_of(joints):
    """The model (segment names, parents, joint types) most steps have (the latest of equals)."""
    count, last = {}, {}
    for k, m in enumerate(joints):
        key = (tuple(m.segment), tuple(m.parent), tuple(m.joint))
        count[key] = count.get(key, 0) + 1
        last[key] = k
    return max(count, key=lambda key: (count[key], last[key]))


def compare(joints, truth):
    """Over the steps (hand_ok, in_time_order) and their truths: {(segment, angle, type): [(utime,
    estimate deg, truth deg, not VALID)]} and the number of steps that gave at least one pair."""
    per, matched = {}, 0
    for m, t in match(joints, truth):
        if t is None:
            continue
        ps = pairs(m, t)
        matched += bool(ps)
        for n, a, jt, e, tr, nv in ps:
            per.setdefault((n, a, jt), []).append((m.utime, e, tr, nv))
    return per, matched


def table(per):
    """Rows (type name, angle name or '(pooled)', RMSE deg, samples, not VALID, joints, worst key,
    worst RMSE) per joint type: each angle, and for types of more than one angle all pooled."""
    rows = []
    for jt in sorted({k[2] for k in per}):
        groups = [(ANGLES[a], [k for k in per if k[2] == jt and k[1] == a]) for a in range(DOF[jt])]
        if DOF[jt] > 1:
            groups.append(('(pooled)', [k for k in per if k[2] == jt]))
        for what, keys in groups:
            if not keys:
                continue
            ps = [p for k in keys for p in per[k]]
            worst = max(keys, key=lambda k: (rmse_deg([p[1] - p[2] for p in per[k]]), k))
            rows.append((TYPE_NAMES[jt], what, rmse_deg([p[1] - p[2] for p in ps]), len(ps), sum(p[3] for p in ps),
                         len(keys), worst, rmse_deg([p[1] - p[2] for p in per[worst]])))
    return rows
