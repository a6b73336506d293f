#!/usr/bin/env python3
"""Orientation error of every ORIENT_* channel against TRUTH_* (same sensor, matched by seq).

Usage: compare_truth.py TRUTH_LOG ESTIMATE_LOG [--skip-s 1.0] [--max-rmse-deg X --mode M]
Both logs may be the same file. Prints a Markdown table: sensor, mode, RMSE, max, samples.
Exit 1 when --max-rmse-deg is given and mode M exceeds it on any sensor.
"""
import argparse, math, sys
import lcm
from ht import ground_truth_t, orient_t


def angle_deg(a, b):
    d = abs(sum(x * y for x, y in zip(a, b)))
    return math.degrees(2 * math.acos(min(1.0, d)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('truth_log')
    ap.add_argument('estimate_log')
    ap.add_argument('--skip-s', type=float, default=1.0, help='ignore the first seconds (initialisation)')
    ap.add_argument('--max-rmse-deg', type=float)
    ap.add_argument('--mode', default='robust')
    a = ap.parse_args()
    truth = {}
    for ev in lcm.EventLog(a.truth_log, 'r'):
        if ev.channel.startswith('TRUTH_'):
            g = ground_truth_t.decode(ev.data)
            if g.valid:
                truth[(g.sensor, g.seq)] = (g.utime, g.q_wxyz)
    if not truth:
        sys.exit(f'compare_truth: no TRUTH_* events in {a.truth_log}')
    t0 = min(v[0] for v in truth.values())
    acc = {}
    for ev in lcm.EventLog(a.estimate_log, 'r'):
        if not ev.channel.startswith('ORIENT_'):
            continue
        o = orient_t.decode(ev.data)
        t = truth.get((o.sensor, o.seq))
        if t is None or (t[0] - t0) * 1e-6 < a.skip_s:
            continue
        e = angle_deg(o.q_wxyz, t[1])
        s = acc.setdefault((o.sensor, o.mode), [0.0, 0.0, 0])
        s[0] += e * e; s[1] = max(s[1], e); s[2] += 1
    print('| sensor | mode | RMSE (deg) | max (deg) | samples |')
    print('|---|---|---:|---:|---:|')
    bad = False
    for (sensor, mode), (se, mx, n) in sorted(acc.items()):
        rmse = math.sqrt(se / n)
        print(f'| {sensor} | {mode} | {rmse:.2f} | {mx:.2f} | {n} |')
        if a.max_rmse_deg is not None and mode == a.mode and rmse > a.max_rmse_deg:
            bad = True
    if a.max_rmse_deg is not None and a.mode not in {m for _, m in acc}:
        sys.exit(f'compare_truth: no estimates of mode {a.mode}')
    sys.exit(1 if bad else 0)


if __name__ == '__main__':
    main()
