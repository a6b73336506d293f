#!/usr/bin/env python3
"""Figures from any handtrack log, like the seed paper's Figs. 6-7, and more.

usage: plot_log.py LOG [--out DIR] [--sensor NAME]

Writes to DIR (default: next to the log, LOG without .lcm + '-plots'):
  quaternions_<SENSOR>.png  w, x, y, z over time: the onboard (Yost Kalman) quaternion when the
                            sensor streamed it, every handtrack mode, and the truth when present
  error_<SENSOR>.png        angle to the truth over time (each filter run tared once at its start)
  diagnostics_<SENSOR>.png  gyro bias estimate, alpha and mu, stillness, over time
  hand_<FINGER>.png         with HAND_JOINTS (ht-hand): per finger (each chain from the root) its
                            joint angles over time, flexion and, for 2dof/3dof joints, abduction
                            (and axial), against HAND_JOINTS_TRUTH when the log has it, each
                            joint's RMSE in its legend; the RMSE per joint type is printed
                            (not with --sensor)
Every series is drawn in the order of its samples' host time, not the log's (a log of a multicast
bus is not in time order). The truth of a HAND_JOINTS step is the HAND_JOINTS_TRUTH with the latest
utime at or before the step's, within 20 ms (as tools/hand_report.py matches them).
"""
import argparse, math, os, sys

import numpy as np
from ht import filter_diag_t, ground_truth_t, hand_joints_t, imu_t, orient_t
import htlog
from handjoints import ANGLES, DOF, MATCH_US, compare, hand_ok, in_time_order, model_of, rmse_deg, table
from session_report import tared_errors, truth_index


def canon(q):
    return q * np.where(q[:, :1] < 0, -1, 1)  # w >= 0, so the curves do not jump sign


def load(path):
    imu, orient, diag, truth = {}, {}, {}, {}
    hand = {'HAND_JOINTS': [], 'HAND_JOINTS_TRUTH': []}
    log = htlog.open_or_exit('plot_log', path)
    bad = log.bad
    types = {'IMU_': imu_t, 'ORIENT_': orient_t, 'FILTER_DIAG_': filter_diag_t, 'TRUTH_': ground_truth_t,
             'HAND_JOINTS': hand_joints_t}
    for c, m in log.events(types):
        if c.startswith('HAND_JOINTS'):
            if c in hand:
                if hand_ok(m):
                    hand[c].append(m)
                else:
                    bad[c] = bad.get(c, 0) + 1  # decodes, but its arrays do not fit together: skipped
        elif c.startswith('IMU_'):
            if m.has_onboard_quat:
                imu.setdefault(m.sensor, []).append((m.utime, m.device_utime, m.onboard_quat_wxyz))
        elif c.startswith('ORIENT_'):
            orient.setdefault((m.sensor, m.mode), []).append((m.utime, m.device_utime, m.q_wxyz, m.flags))
        elif c.startswith('FILTER_DIAG_'):
            diag.setdefault((m.sensor, m.mode), []).append((m.utime, m.gyro_bias_rad_s, m.alpha, m.mu, m.is_static))
        elif m.valid:
            truth.setdefault(m.sensor, []).append((m.utime, m.device_utime, m.q_wxyz))
    log.report('plot_log')
    # a log of a multicast bus is not in time order: every series by the host time of its sample
    for d in (imu, orient, diag, truth):
        for lst in d.values():
            lst.sort()
    for c in hand:
        hand[c] = in_time_order(hand[c])
    return imu, orient, diag, truth, hand


def gaps(t0, pts, gap_us=100000):
    """x (s), y of a line broken where the samples are more than gap_us apart (no line across a gap)."""
    xs, ys, last = [], [], None
    for u, v in pts:
        if last is not None and u - last > gap_us:
            xs.append(float('nan')); ys.append(float('nan'))
        xs.append((u - t0) * 1e-6); ys.append(v)
        last = u
    return xs, ys


def hand_figures(out, t0, hand, plt, written):
    joints, truth = hand['HAND_JOINTS'], hand['HAND_JOINTS_TRUTH']
    if not joints:
        return
    names, parents, types = model_of(joints)
    ti = {n: types[i] for i, n in enumerate(names)}
    est = {}  # (segment, angle) -> [(utime, deg)], the model's segments and angles
    for m in joints:
        for i, n in enumerate(m.segment):
            if ti.get(n) == m.joint[i]:
                for a in range(DOF[m.joint[i]]):
                    est.setdefault((n, a), []).append((m.utime, math.degrees(m.angle_rad[3 * i + a])))
    per, matched = compare(joints, truth) if truth else ({}, 0)
    tru = {(n, a): v for (n, a, jt), v in per.items() if ti.get(n) == jt}  # the figures' truths
    # the RMSE table per joint type (hinge: flexion; 2dof: flexion, abduction and pooled)
    if per:
        print(f'joint angles, HAND_JOINTS against HAND_JOINTS_TRUTH: {matched} of {len(joints)} steps matched '
              f'(truth at or before the step, within {MATCH_US // 1000} ms)')
        print(f'{"type":6} {"angle":10} {"RMSE_deg":>9} {"samples":>8} {"not_valid":>9} {"joints":>6}  worst')
        for tn, what, r, n, nv, nj, worst, wr in table(per):
            print(f'{tn:6} {what:10} {r:9.2f} {n:8d} {nv:9d} {nj:6d}  {worst[0]} {ANGLES[worst[1]]} {wr:.2f}')
    elif truth:
        print(f'joint angles: no HAND_JOINTS step has a HAND_JOINTS_TRUTH within {MATCH_US // 1000} ms before it '
              f'with a segment of the same name')
    # one figure per finger: each child of the root with its descendants
    root = parents.index(-1) if -1 in parents else 0
    kids = {}
    for i, p in enumerate(parents):
        kids.setdefault(p, []).append(i)
    for f in kids.get(root, []):
        chain, todo = [], [f]
        while todo:
            i = todo.pop(0)
            chain.append(i)
            todo = kids.get(i, []) + todo
        keys = [(names[i], a) for i in chain for a in range(DOF[types[i]]) if (names[i], a) in est]
        if not keys:
            continue
        fig, axes = plt.subplots(len(keys), 1, figsize=(10, 1.7 * len(keys) + 0.7), squeeze=False, sharex=True)
        for ax, key in zip(axes[:, 0], keys):
            ax.plot(*gaps(t0, [(u, v) for u, v in est[key]]), lw=0.8,
                    label='estimate' + (f' (RMSE {rmse_deg([x[1] - x[2] for x in tru[key]]):.2f}°)' if key in tru else ''))
            if key in tru:
                ax.plot(*gaps(t0, [(x[0], x[2]) for x in tru[key]]), lw=0.8, ls='--', label='truth')
            ax.set_ylabel(f'{key[0]} {ANGLES[key[1]]}\n(deg)', fontsize=8)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc='upper right')
        axes[-1, 0].set_xlabel('time (s)')
        fig.suptitle(f'{names[f]}: joint angles' + (' against the truth' if tru else '') + f' ({joints[-1].model}, heading {joints[-1].heading})')
        fig.tight_layout()
        safe = ''.join(c if c.isalnum() or c in '-_' else '_' for c in names[f])[:40]
        p = os.path.join(out, f'hand_{safe}.png'); fig.savefig(p, dpi=85); plt.close(fig); written.append(p)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('log')
    ap.add_argument('--out')
    ap.add_argument('--sensor')
    a = ap.parse_args()
    htlog.open_or_exit('plot_log', a.log)  # before any folder is made: a path that is no log file says why
    out = a.out or (a.log[:-4] if a.log.endswith('.lcm') else a.log) + '-plots'
    os.makedirs(out, exist_ok=True)
    imu, orient, diag, truth, hand = load(a.log)
    sensors = sorted({s for s, _ in orient} | set(imu) | set(truth))
    if a.sensor:
        sensors = [s for s in sensors if s == a.sensor]
    if not sensors and not hand['HAND_JOINTS']:
        sys.exit(f'plot_log: no IMU_*, ORIENT_*, TRUTH_* or HAND_JOINTS data in {a.log}')
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    firsts = [x[0][0] for x in list(orient.values()) + list(imu.values()) + list(truth.values()) if x]
    firsts += [m[0].utime for m in hand.values() if m]
    t0 = min(firsts)
    written = []
    if not a.sensor:
        hand_figures(out, t0, hand, plt, written)
    for s in sensors:
        series = []
        if s in imu:
            series.append(('onboard Kalman (Yost)', imu[s]))
        series += [(mode, [(u, d, q) for u, d, q, _ in v]) for (ss, mode), v in sorted(orient.items()) if ss == s]
        if s in truth:
            series.append(('truth', truth[s]))
        fig, axes = plt.subplots(len(series), 1, figsize=(10, 1.9 * len(series) + 0.6), squeeze=False, sharex=True)
        for ax, (label, rows) in zip(axes[:, 0], series):
            t = (np.array([r[0] for r in rows]) - t0) * 1e-6
            q = canon(np.array([r[2] for r in rows]))
            for j, c in enumerate('wxyz'):
                ax.plot(t, q[:, j], lw=0.8, label=c)
            ax.set_ylim(-1.05, 1.05)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
        axes[0, 0].legend(ncol=4, fontsize=8, loc='upper right')
        axes[-1, 0].set_xlabel('time (s)')
        fig.suptitle(f'{s}: orientation quaternions (w, x, y, z)')
        fig.tight_layout()
        p = os.path.join(out, f'quaternions_{s}.png'); fig.savefig(p, dpi=85); plt.close(fig); written.append(p)
        if s in truth:
            tq = truth_index(truth[s])
            fig, ax = plt.subplots(figsize=(10, 3.2))
            for (ss, mode), v in sorted(orient.items()):
                if ss != s:
                    continue
                ts, es = tared_errors(v, tq)
                ts = [(u - t0) * 1e-6 for u in ts]
                ax.plot(ts, es, lw=0.8, label=mode)
            ax.set_ylabel('error vs truth (deg)'); ax.set_xlabel('time (s)'); ax.grid(alpha=0.3); ax.legend(fontsize=8)
            ax.set_title(f'{s}: orientation error')
            fig.tight_layout()
            p = os.path.join(out, f'error_{s}.png'); fig.savefig(p, dpi=85); plt.close(fig); written.append(p)
        ds = [(mode, v) for (ss, mode), v in sorted(diag.items()) if ss == s]
        if ds:
            fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
            for mode, v in ds:
                t = (np.array([r[0] for r in v]) - t0) * 1e-6
                b = np.degrees(np.array([r[1] for r in v]))
                for j, c in enumerate('xyz'):
                    axes[0].plot(t, b[:, j], lw=0.8, label=f'{mode} {c}')
                axes[1].plot(t, [r[2] for r in v], lw=0.8, label=f'{mode} alpha')
                axes[1].plot(t, [r[3] for r in v], lw=0.8, ls='--', label=f'{mode} mu')
                axes[2].plot(t, [r[4] for r in v], lw=0.8, label=mode)
            axes[0].set_ylabel('gyro bias (deg/s)'); axes[1].set_ylabel('alpha, mu'); axes[2].set_ylabel('static')
            for ax in axes:
                ax.grid(alpha=0.3); ax.legend(fontsize=7, ncol=3, loc='upper right')
            axes[-1].set_xlabel('time (s)')
            fig.suptitle(f'{s}: filter diagnostics')
            fig.tight_layout()
            p = os.path.join(out, f'diagnostics_{s}.png'); fig.savefig(p, dpi=85); plt.close(fig); written.append(p)
    for p in written:
        print(p)


if __name__ == '__main__':
    main()
