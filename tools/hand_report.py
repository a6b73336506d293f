#!/usr/bin/env python3
"""Joint angles of a session log against the simulated glove's truth (docs/hand.md).

usage: hand_report.py LOG.lcm
HAND_JOINTS (ht-hand) against HAND_JOINTS_TRUTH (the emulator of the glove's root), by the rule of
tools/handjoints.py (as ./ht plot): in the order of their utime, not the log's; a step's truth the
latest at or before it, within 20 ms; angles paired by segment name. RMSE per joint type over all its
angles (and the three worst joints), in degrees, over every HAND_JOINTS (they start at the
calibration's end). Messages that do not decode or whose arrays do not fit together are counted and
skipped. Exit 1 if no angle could be paired (no HAND_JOINTS, no truth, or none within 20 ms).
"""
import sys

from ht import hand_calibration_t, hand_joints_t
import htlog
from handjoints import ANGLES, MATCH_US, TYPE_NAMES, compare, hand_ok, in_time_order, rmse_deg


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    log = htlog.open_or_exit('hand_report', sys.argv[1])
    msgs = {'HAND_JOINTS': [], 'HAND_JOINTS_TRUTH': []}
    cal = None
    for c, m in log.events({'HAND_JOINTS': hand_joints_t, 'HAND_CALIBRATION': hand_calibration_t}):
        if c in msgs:
            if hand_ok(m):
                msgs[c].append(m)
            else:
                log.bad[c] = log.bad.get(c, 0) + 1  # decodes, but its arrays do not fit together
        elif c == 'HAND_CALIBRATION' and (cal is None or m.utime >= cal.utime):
            cal = m  # the latest by its time step, not by its place in the log
    log.report('hand_report')
    joints, truth = in_time_order(msgs['HAND_JOINTS']), in_time_order(msgs['HAND_JOINTS_TRUTH'])
    if cal:
        print(f'calibration: status {cal.status}{" (" + cal.message + ")" if cal.message else ""}, '
              f'axes for {sum(1 for x in cal.has_axis if x)} joints')
    per, matched = compare(joints, truth)
    if not per:
        print(f'hand_report: {len(joints)} HAND_JOINTS, {len(truth)} HAND_JOINTS_TRUTH: nothing to compare '
              f'(no step with a truth within {MATCH_US // 1000} ms before it)')
        return 1
    for kind in sorted({k[2] for k in per}):
        errs = [p[1] - p[2] for k, v in per.items() if k[2] == kind for p in v]
        print(f'{TYPE_NAMES[kind]}: RMSE {rmse_deg(errs):.2f} deg over {len(errs)} angle samples')
    worst = sorted(((rmse_deg([p[1] - p[2] for p in v]), k) for k, v in per.items()), reverse=True)[:3]
    print('worst: ' + ', '.join(f'{k[0]} {ANGLES[k[1]]} {r:.2f} deg' for r, k in worst))
    print(f'{len(joints)} HAND_JOINTS ({matched} matched), {len(truth)} truth messages')
    return 0


if __name__ == '__main__':
    sys.exit(main())
