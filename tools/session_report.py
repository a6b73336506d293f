#!/usr/bin/env python3
"""Orientation error of a recorded session against the emulator's truth, with a plot.

usage: session_report.py LOG [--out DIR] [--max-rmse-deg X --mode M] [--skip-s S]

Matches ORIENT_* estimates to TRUTH_* by sensor and device time stamp (the emulator's 32-bit
stamp wraps every 71.6 min: of the truths with that stamp, the one nearest in host time), in the
order of the samples' host time (not the log's order, which a multicast bus does not keep).
Estimates and truths that cannot be scored (no device time, a quaternion that is not finite and
unit) are counted and left out. The
filters' reference frame is the sensor frame at their start, so each filter
run (also after a restart: INITIALIZING -> VALID) is aligned to the truth once,
at its first valid estimate (a tare; no later fitting). Prints a Markdown
table; writes DIR/error.png and DIR/report.json. Exit 1 if nothing could be scored, or with
--max-rmse-deg if a run of --mode is above it (or not a number).
"""
import argparse, json, math, os, sys

import numpy as np
from ht import ground_truth_t, orient_t
import htlog

FLAG_VALID, FLAG_INIT = 1, 2


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1*w2 - x1*x2 - y1*y2 - z1*z2, w1*x2 + x1*w2 + y1*z2 - z1*y2,
            w1*y2 - x1*z2 + y1*w2 + z1*x2, w1*z2 + x1*y2 - y1*x2 + z1*w2)


def conj(q):
    return (q[0], -q[1], -q[2], -q[3])


def angle_deg(a, b):
    d = qmul(conj(a), b)
    return math.degrees(2 * math.atan2(math.sqrt(d[1]**2 + d[2]**2 + d[3]**2), abs(d[0])))


def unit_quat(q):
    """q as a tuple if it is a finite unit quaternion (within 1e-3), else None."""
    try:
        q = tuple(float(x) for x in q)
    except (TypeError, ValueError):
        return None
    if len(q) != 4 or not all(math.isfinite(x) for x in q) or abs(math.sqrt(sum(x * x for x in q)) - 1) > 1e-3:
        return None
    return q


def truth_at(truth_q, dev, utime):
    """The truth for device stamp dev: truth_q {dev & 0xFFFFFFFF: q, or [(utime, q), ...] when the
    stamp repeats (the 32-bit stamp wraps)}: the candidate nearest in host time."""
    v = truth_q.get(dev & 0xFFFFFFFF)
    if isinstance(v, list):
        return min(v, key=lambda c: (abs(c[0] - utime), c[0]))[1] if v else None
    return v


def truth_index(rows):
    """{dev & 0xFFFFFFFF: [(utime, q), ...]} from [(utime, dev, q)] (truth_at's form); rows without a
    device time (dev < 0) or whose q is not a finite unit quaternion are left out."""
    out = {}
    for utime, dev, q in rows:
        q = unit_quat(q)
        if q is not None and dev >= 0:
            out.setdefault(dev & 0xFFFFFFFF, []).append((utime, q))
    return out


def tared_errors(estimates, truth_q, skip_s=0.0):
    """Angle to the truth (deg) of one sensor's estimates [(utime, device_utime, q, flags)], matched
    by device time in truth_q (as truth_at takes it). The filter's frame is the sensor frame
    at its start, so each run (also after a restart: not VALID -> VALID) is tared once, at its first
    valid estimate, and the next skip_s seconds are left out. An estimate or truth that is not a
    finite unit quaternion is never scored nor tared on. Returns (utimes, errors)."""
    align, t_align, errs, ts = None, None, [], []
    prev_valid = False
    for utime, dev, q, flags in estimates:
        valid = bool(flags & FLAG_VALID)
        q = unit_quat(q) if valid else None
        tq = truth_at(truth_q, dev, utime) if q is not None and dev >= 0 else None
        if not valid:
            prev_valid = False
            continue
        if tq is None:  # nothing to score it against (or not a quaternion): not a restart either
            continue
        if not prev_valid or align is None:  # start or restart of a filter: tare once
            align, t_align = qmul(tq, conj(q)), utime
        prev_valid = True
        if (utime - t_align) * 1e-6 < skip_s:
            continue
        errs.append(angle_deg(tq, qmul(align, q)))
        ts.append(utime)
    return ts, errs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('log')
    ap.add_argument('--out')
    ap.add_argument('--skip-s', type=float, default=0.5, help='after each alignment, skip this long')
    ap.add_argument('--max-rmse-deg', type=float)
    ap.add_argument('--mode', default='robust')
    a = ap.parse_args()
    log = htlog.open_or_exit('session_report', a.log)
    truth, est = {}, {}
    n_bad_q = {'TRUTH_': 0, 'ORIENT_': 0}
    n_no_dev = 0
    for c, m in log.events({'TRUTH_': ground_truth_t, 'ORIENT_': orient_t}):
        if c.startswith('TRUTH_'):
            if m.valid:
                q = unit_quat(m.q_wxyz)
                if q is None or m.device_utime < 0:
                    n_bad_q['TRUTH_'] += 1
                    continue
                truth.setdefault(m.sensor, []).append((m.utime, m.device_utime, q))
        else:
            if m.flags & FLAG_VALID:
                n_bad_q['ORIENT_'] += unit_quat(m.q_wxyz) is None
                n_no_dev += m.device_utime < 0
            est.setdefault((m.sensor, m.mode), []).append((m.utime, m.device_utime, tuple(m.q_wxyz), m.flags))
    log.report('session_report')
    if n_bad_q['TRUTH_'] or n_bad_q['ORIENT_'] or n_no_dev:
        print(f"session_report: warning: left out: {n_bad_q['TRUTH_']} valid TRUTH_* and {n_bad_q['ORIENT_']} valid "
              f"ORIENT_* whose quaternion is not a finite unit one (or a truth without device time), {n_no_dev} "
              f"ORIENT_* without device time", file=sys.stderr)
    if not truth:
        sys.exit(f'session_report: no TRUTH_* in {a.log} (not an emulated session?)')
    # a log of a multicast bus is not in time order: each sensor's estimates by the time of their sample
    for lst in est.values():
        lst.sort()
    tidx = {s: truth_index(sorted(rows)) for s, rows in truth.items()}
    rows, series = [], {}
    for (sensor, mode), lst in sorted(est.items()):
        ts, errs = tared_errors(lst, tidx.get(sensor, {}), a.skip_s)
        if not errs:
            continue
        e = np.array(errs)
        rows.append({'sensor': sensor, 'mode': mode, 'rmse_deg': float(np.sqrt(np.mean(e**2))),
                     'max_deg': float(e.max()), 'samples': len(e)})
        series[(sensor, mode)] = (np.array(ts), e)
    if not rows:
        sys.exit(f'session_report: no valid ORIENT_* estimate in {a.log} matches a TRUTH_* by sensor and device time: nothing to score')
    print('| sensor | mode | RMSE vs truth (deg) | max (deg) | samples |')
    print('|---|---|---:|---:|---:|')
    for r in rows:
        print(f"| {r['sensor']} | {r['mode']} | {r['rmse_deg']:.2f} | {r['max_deg']:.2f} | {r['samples']} |")
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        with open(os.path.join(a.out, 'report.json'), 'w') as f:
            json.dump(rows, f, indent=1)
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        sensors = sorted({s for s, _ in series})
        fig, axes = plt.subplots(len(sensors), 1, figsize=(10, 3.2 * len(sensors)), squeeze=False, sharex=True)
        t0 = min(t[0] for t, _ in series.values())
        for ax, s in zip(axes[:, 0], sensors):
            for (sensor, mode), (t, e) in sorted(series.items()):
                if sensor == s:
                    ax.plot((t - t0) * 1e-6, e, lw=0.8, label=mode)
            ax.set_ylabel(f'{s} error (deg)')
            ax.set_yscale('log')
            ax.grid(alpha=0.3)
            ax.legend(loc='upper left', ncol=4, fontsize=8)
        axes[-1, 0].set_xlabel('time (s)')
        fig.suptitle('Orientation error vs the emulator truth')
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, 'error.png'), dpi=90)
        print(f"plot: {os.path.join(a.out, 'error.png')}")
    if a.max_rmse_deg is not None:
        mine = [r for r in rows if r['mode'] == a.mode]
        if not mine:
            sys.exit(f'session_report: no estimates of mode {a.mode}')
        if any(not r['rmse_deg'] <= a.max_rmse_deg for r in mine):  # a NaN fails too
            sys.exit(f'session_report: mode {a.mode} above {a.max_rmse_deg} deg')


if __name__ == '__main__':
    main()
