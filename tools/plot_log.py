#!/usr/bin/env python3
"""Figures from any handtrack log, like the seed paper's Figs. 6-7, and more.

usage: plot_log.py LOG [--out DIR] [--sensor NAME]

Writes to DIR (default: next to the log, LOG without .lcm + '-plots'):
  quaternions_<SENSOR>.png  w, x, y, z over time: the onboard (Yost Kalman) quaternion when the
                            sensor streamed it, every handtrack mode, and the truth when present
  error_<SENSOR>.png        angle to the truth over time (each filter run tared once at its start)
  diagnostics_<SENSOR>.png  gyro bias estimate, alpha and mu, stillness, over time
Every series is drawn in the order of its samples' host time, not the log's (a log of a multicast
bus is not in time order).
"""
import argparse, os, sys

import numpy as np
from ht import filter_diag_t, ground_truth_t, imu_t, orient_t
import htlog
from session_report import tared_errors


def canon(q):
    return q * np.where(q[:, :1] < 0, -1, 1)  # w >= 0, so the curves do not jump sign


def load(path):
    imu, orient, diag, truth = {}, {}, {}, {}
    bad = {}
    types = {'IMU_': imu_t, 'ORIENT_': orient_t, 'FILTER_DIAG_': filter_diag_t, 'TRUTH_': ground_truth_t}
    for c, m in htlog.events(path, types, bad):
        if c.startswith('IMU_'):
            if m.has_onboard_quat:
                imu.setdefault(m.sensor, []).append((m.utime, m.device_utime, m.onboard_quat_wxyz))
        elif c.startswith('ORIENT_'):
            orient.setdefault((m.sensor, m.mode), []).append((m.utime, m.device_utime, m.q_wxyz, m.flags))
        elif c.startswith('FILTER_DIAG_'):
            diag.setdefault((m.sensor, m.mode), []).append((m.utime, m.gyro_bias_rad_s, m.alpha, m.mu, m.is_static))
        elif m.valid:
            truth.setdefault(m.sensor, []).append((m.utime, m.device_utime, m.q_wxyz))
    htlog.report_bad('plot_log', bad)
    # a log of a multicast bus is not in time order: every series by the host time of its sample
    for d in (imu, orient, diag, truth):
        for lst in d.values():
            lst.sort()
    return imu, orient, diag, truth


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('log')
    ap.add_argument('--out')
    ap.add_argument('--sensor')
    a = ap.parse_args()
    if not os.path.isfile(a.log):
        sys.exit(f'plot_log: {a.log}: no such file')
    out = a.out or (a.log[:-4] if a.log.endswith('.lcm') else a.log) + '-plots'
    os.makedirs(out, exist_ok=True)
    imu, orient, diag, truth = load(a.log)
    sensors = sorted({s for s, _ in orient} | set(imu) | set(truth))
    if a.sensor:
        sensors = [s for s in sensors if s == a.sensor]
    if not sensors:
        sys.exit(f'plot_log: no IMU_*, ORIENT_* or TRUTH_* data in {a.log}')
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t0 = min(x[0][0] for x in list(orient.values()) + list(imu.values()) + list(truth.values()) if x)
    written = []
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
            tq = {d & 0xFFFFFFFF: tuple(q) for _, d, q in truth[s]}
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
