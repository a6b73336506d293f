#!/usr/bin/env python3
"""Accuracy on real recordings with optical ground truth: every handtrack mode and the public peers.

usage: accuracy.py [--data DIR] [--out DIR] [--only broad|fiumargdb] [--modes LIST] [--no-peers]

DIR holds broad/*.csv and fiumargdb/rec*.csv in the layouts of ../shared/data (default
../shared/data). Writes OUT/accuracy.md, OUT/accuracy.json and error plots; prints the tables.

BROAD: the official metric (broad_utils.calculateRMSE: total, heading and inclination RMSE over
the movement phase, estimate compared directly with the OMC truth in ENU / magnetic north).
Filters whose frame is not ENU (handtrack's modes: the sensor frame at start; VQF 6D: arbitrary
heading; ahrs' NED) are mapped to ENU once, from the initial rest samples only (1-5 s, mean
accelerometer and magnetometer, no ground truth). VQF 9D and Fusion (ENU) are compared directly.

FIUMARGDB: the protocol of its README: one sample per row on the 120 Hz row clock (repeated rows
fed as they are), right-handed conversion, mounting fitted from gyro vs truth (Kabsch), tare at H
(1.5-0.25 s before the first motion), RMS over tracked rows from the tare window on; before / at /
after the distorted location B (pos_x < 0.03 m). The onboard Kalman quaternion is scored the
same way, and also as the authors compare it (no alignment, every row).
"""
import argparse, json, os, subprocess, sys, time
import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get('HT_BUILD_DIR', os.path.join(root, 'build', 'release'))
HT_MODES = ['robust', 'gmv', 'gmv-d', 'gmvdmk', 'gyro']
G = 9.80665


# ---------- quaternion helpers (w, x, y, z; Hamilton) ----------
def qmul(a, b):
    a = np.asarray(a, float); b = np.asarray(b, float)
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0); w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack([w1*w2 - x1*x2 - y1*y2 - z1*z2, w1*x2 + x1*w2 + y1*z2 - z1*y2,
                     w1*y2 - x1*z2 + y1*w2 + z1*x2, w1*z2 + x1*y2 - y1*x2 + z1*w2], axis=-1)


def qconj(q):
    return np.asarray(q, float) * np.array([1, -1, -1, -1])


def qnorm(q):
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def qangle_deg(a, b):
    d = qmul(qconj(a), b)
    return np.degrees(2 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0])))


def quat_from_matrix(R):
    # rows of R: the new axes in old coordinates (v_new = R v_old); robust branch selection
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1) * 2
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = np.sqrt(1 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def enu_from_acc_mag(acc, mag):
    """Sensor -> ENU orientation from one accelerometer and magnetometer vector (at rest)."""
    up = acc / np.linalg.norm(acc)
    north = mag - mag.dot(up) * up
    north /= np.linalg.norm(north)
    east = np.cross(north, up)
    return quat_from_matrix(np.array([east, north, up]))


def quat_mean(qs):
    qs = np.asarray(qs)
    qs = qs * np.sign(qs @ qs[0])[:, None]
    m = qs.mean(axis=0)
    return m / np.linalg.norm(m)


# ---------- filters ----------
PARAMS = []  # --param KEY=VALUE overrides (for exploring; the results in the README use none)


def run_handtrack(csv_path, modes):
    extra = [a for kv in PARAMS for a in ('--param', kv)]
    out = subprocess.run([os.path.join(BUILD, 'bin', 'ht-filter-offline'), '--no-progress', '-q', '-m', ','.join(modes),
                          *extra, '-o', '-', csv_path], check=True, capture_output=True, text=True).stdout
    rows = [l.split(',') for l in out.splitlines()[1:]]
    res = {}
    for m in modes:
        r = [x for x in rows if x[1] == m]
        res[m] = np.array([[float(x[4]), float(x[5]), float(x[6]), float(x[7])] for x in r])
    return res


def run_peers(gyr, acc, mag, ts, which):
    res = {}
    if 'vqf-9d' in which or 'vqf-6d' in which:
        from vqf import VQF
        v = VQF(ts)
        o = v.updateBatch(np.ascontiguousarray(gyr), np.ascontiguousarray(acc), np.ascontiguousarray(mag))
        res['vqf-9d'], res['vqf-6d'] = o['quat9D'], o['quat6D']
    if 'fusion' in which:
        import imufusion
        a = imufusion.Ahrs()
        s = imufusion.AhrsSettings()
        s.convention = imufusion.CONVENTION_ENU  # set as a property: the constructor argument is ignored
        s.gain = 0.5
        s.gyroscope_range = 2000
        s.acceleration_rejection = 10
        s.magnetic_rejection = 10
        s.rejection_timeout = int(5 / ts)
        s.sample_rate = round(1 / ts)
        a.set_settings(s)
        q = np.empty((len(gyr), 4))
        gd, ag = np.degrees(gyr), acc / G
        for i in range(len(gyr)):
            a.update(gd[i], ag[i], mag[i])
            qq = a.get_quaternion()
            q[i] = qq.wxyz if hasattr(qq, 'wxyz') else qq
        res['fusion'] = q
    if 'madgwick' in which or 'mahony' in which:
        from ahrs.filters import Madgwick, Mahony
        if 'madgwick' in which:
            res['madgwick'] = Madgwick(gyr=gyr, acc=acc, mag=mag, frequency=1 / ts, gain=0.041).Q
        if 'mahony' in which:
            res['mahony'] = Mahony(gyr=gyr, acc=acc, mag=mag, frequency=1 / ts).Q
    return res


# ahrs' filters: NED earth frame; their quaternions map sensor -> earth like ours
NEEDS_REST_MAP = {'vqf-6d', 'madgwick', 'mahony'} | set(HT_MODES)


def map_rest_enu(q, acc, mag, i0, i1):
    """A constant rotation that puts the estimate into ENU, from samples i0..i1 at rest (no truth)."""
    q_enu = enu_from_acc_mag(acc[i0:i1].mean(axis=0), mag[i0:i1].mean(axis=0))
    r = qmul(q_enu, qconj(quat_mean(q[i0:i1])))
    return qnorm(qmul(r, q))


# ---------- BROAD ----------
def broad_metric(est, ref, movement):
    e = qnorm(qmul(qnorm(est), qconj(ref)))
    tot = 2 * np.arccos(np.clip(np.abs(e[:, 0]), 0, 1))
    head = 2 * np.arctan(np.abs(e[:, 3] / e[:, 0]))
    incl = 2 * np.arccos(np.clip(np.sqrt(e[:, 0]**2 + e[:, 3]**2), 0, 1))
    rm = lambda x: float(np.degrees(np.sqrt(np.nanmean(x[movement]**2))))
    return {'total': rm(tot), 'heading': rm(head), 'inclination': rm(incl)}, np.degrees(tot)


def broad_imu(d):
    """Gyro (rad/s), accelerometer (m/s^2), magnetometer (uT) of a BROAD trial: as recorded."""
    return tuple(np.column_stack([d[f'{s}_x'], d[f'{s}_y'], d[f'{s}_z']]) for s in ('gyr', 'acc', 'mag'))


def fiumargdb_imu(d):
    """The same for a FIUMARGDB recording, right-handed (README 'Frame conventions' 3), g and G to SI."""
    gyr = np.column_stack([-d['gyro_x'], -d['gyro_y'], d['gyro_z']])
    acc = np.column_stack([d['acc_x'], d['acc_y'], -d['acc_z']]) * G
    mag = np.column_stack([d['mag_x'], d['mag_y'], -d['mag_z']]) * 100
    return gyr, acc, mag


def run_broad(data_dir, modes, peers, out_dir):
    files = sorted(f for f in os.listdir(data_dir) if f.endswith('.csv'))
    results, curves = {}, {}
    for f in files:
        name = f[:-4]
        d = np.genfromtxt(os.path.join(data_dir, f), delimiter=',', names=True)
        gyr, acc, mag = broad_imu(d)
        ref = np.column_stack([d['q_w'], d['q_x'], d['q_y'], d['q_z']])
        mov = d['movement'].astype(bool)
        ts = float(np.median(np.diff(d['t'])))
        ests = run_handtrack(os.path.join(data_dir, f), modes)
        ests.update(run_peers(gyr, acc, mag, ts, peers))
        i0, i1 = int(1 / ts), int(5 / ts)
        r = {}
        for k, q in ests.items():
            if k in NEEDS_REST_MAP:
                q = map_rest_enu(q, acc, mag, i0, i1)
            r[k], tot = broad_metric(q, ref, mov)
            curves.setdefault(name, {})[k] = (d['t'], tot)
        results[name] = {'disturbed': name.split('_')[1] == 'disturbed', 'rmse': r}
        print(f"  {name}: " + ', '.join(f"{k} {v['total']:.2f}" for k, v in r.items()), flush=True)
    return results, curves


# ---------- FIUMARGDB ----------
def kabsch(a, b):
    """R minimising |b - R a| (rows are vectors)."""
    h = a.T @ b
    u, s, vt = np.linalg.svd(h)
    dd = np.sign(np.linalg.det(vt.T @ u.T))
    return vt.T @ np.diag([1, 1, dd]) @ u.T


def fiu_protocol(q_est, q_trio, tracked, gyr, pos_x, t, q_m, skip):
    g15 = np.convolve(np.linalg.norm(gyr, axis=1), np.ones(15) / 15, mode='same')
    first_motion = int(np.argmax(g15 > 0.15))
    w0, w1 = first_motion - int(1.5 * 120), first_motion - int(0.25 * 120)
    w0 = max(w0, skip)
    est_b = qmul(q_est, qconj(q_m))
    win = [i for i in range(w0, w1) if tracked[i]]
    q_ref = quat_mean(qmul(q_trio[win], qconj(est_b[win])))
    aligned = qmul(q_ref, est_b)
    err = qangle_deg(q_trio, aligned)
    sel = tracked.copy(); sel[:w0] = False
    at_b = pos_x < 0.03
    seen = np.cumsum(at_b) > 0
    rms = lambda m: float(np.sqrt(np.mean(err[m]**2))) if m.any() else float('nan')
    return {'all': rms(sel), 'before_B': rms(sel & ~seen), 'at_B': rms(sel & at_b), 'after_B': rms(sel & seen & ~at_b)}, err


def run_fiumargdb(data_dir, modes, peers, out_dir):
    files = sorted(f for f in os.listdir(data_dir) if f.startswith('rec') and f.endswith('.csv'))
    results, curves = {}, {}
    for f in files:
        name = f[:-4]
        d = np.genfromtxt(os.path.join(data_dir, f), delimiter=',', names=True, autostrip=True)
        skip = 2 if name == 'rec13' else 0  # two stale rows from another pose (README)
        gyr, acc, mag = fiumargdb_imu(d)
        cam = np.column_stack([d['cam_qw'], -d['cam_qx'], -d['cam_qy'], d['cam_qz']])
        kf = np.column_stack([d['ss_qw'], -d['ss_qx'], -d['ss_qy'], d['ss_qz']])
        tracked = d['isTracked'].astype(bool)
        pos_x = d['pos_x']
        t = np.arange(len(d)) / 120.0
        ts = 1 / 120.0
        # mounting from gyro vs the Trio body rate (tracked rows, both neighbours tracked)
        dq = qmul(qconj(cam[:-2]), cam[2:])
        w_trio = 2 * dq[:, 1:] / (2 * ts) * np.sign(dq[:, :1])
        ok = tracked[:-2] & tracked[2:] & tracked[1:-1]
        r_m = kabsch(gyr[1:-1][ok], w_trio[ok])
        q_m = quat_from_matrix(r_m)
        ests = run_handtrack(os.path.join(data_dir, f), modes)
        ests.update(run_peers(gyr, acc, mag, ts, peers))
        ests['onboard-kf'] = kf
        r = {}
        for k, q in ests.items():
            r[k], err = fiu_protocol(q, cam, tracked, gyr, pos_x, t, q_m, skip)
            curves.setdefault(name, {})[k] = (t, err)
        r['onboard-kf (authors: direct, all rows)'] = {'all': float(np.sqrt(np.mean(qangle_deg(cam[skip:], kf[skip:])**2)))}
        results[name] = {'rmse': r}
        print(f"  {name}: " + ', '.join(f"{k} {v['all']:.1f}" for k, v in r.items()), flush=True)
    return results, curves


def plot(curves, path, title, keys):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    n = len(curves)
    fig, axes = plt.subplots(n, 1, figsize=(11, 2.3 * n), squeeze=False)
    for ax, (name, cs) in zip(axes[:, 0], sorted(curves.items())):
        for k in keys:
            if k in cs:
                t, e = cs[k]
                ax.plot(t, e, lw=0.7, label=k)
        ax.set_title(name, fontsize=8)
        ax.set_ylabel('error (deg)')
        ax.set_yscale('log')
        ax.set_ylim(0.1, 200)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(ncol=len(keys), fontsize=7, loc='upper left')
    axes[-1, 0].set_xlabel('time (s)')
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=80 if n <= 6 else 55)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--data', default=os.path.join(root, '..', 'shared', 'data'))
    ap.add_argument('--out', default=os.path.join(root, 'out', 'accuracy'))
    ap.add_argument('--only', choices=['broad', 'fiumargdb'])
    ap.add_argument('--modes', default=','.join(HT_MODES))
    ap.add_argument('--no-peers', action='store_true')
    ap.add_argument('--param', action='append', default=[], help='KEY=VALUE filter parameter override (exploration)')
    ap.add_argument('--check', action='append', default=[], metavar='DATASET:MODE:MAX',
                    help='exit 1 if MODE\'s mean total error on DATASET (broad, fiumargdb) exceeds MAX deg (a test)')
    a = ap.parse_args()
    PARAMS.extend(a.param)
    modes = a.modes.split(',')
    peers = [] if a.no_peers else ['vqf-9d', 'vqf-6d', 'fusion', 'madgwick', 'mahony']
    os.makedirs(a.out, exist_ok=True)
    report = {'modes': modes, 'peers': peers}
    md = []
    t0 = time.time()
    bdir, fdir = os.path.join(a.data, 'broad'), os.path.join(a.data, 'fiumargdb')
    if a.only != 'fiumargdb':
        if not os.path.isdir(bdir) or not any(f.endswith('.csv') for f in os.listdir(bdir)):
            print(f'accuracy: SKIP BROAD: no trials in {bdir}')
        else:
            print('BROAD:')
            res, curves = run_broad(bdir, modes, peers, a.out)
            report['broad'] = res
            keys = list(next(iter(res.values()))['rmse'].keys())
            md.append('### BROAD: mean of per-trial RMSE (deg), total / heading / inclination\n')
            md.append('| filter | all | undisturbed | disturbed | ratio to VQF 9D (all / undist. / dist.) |')
            md.append('|---|---|---|---|---|')
            groups = {'all': list(res), 'undisturbed': [k for k in res if not res[k]['disturbed']],
                      'disturbed': [k for k in res if res[k]['disturbed']]}
            means = {}
            for k in keys:
                means[k] = {g: {m: float(np.mean([res[t]['rmse'][k][m] for t in ts])) for m in ('total', 'heading', 'inclination')}
                            for g, ts in groups.items()}
            report['broad_means'] = means
            for k in keys:
                cell = lambda g: '{total:.2f} / {heading:.2f} / {inclination:.2f}'.format(**means[k][g])
                ratio = ' / '.join(f"{means[k][g]['total'] / means['vqf-9d'][g]['total']:.2f}" for g in groups) if 'vqf-9d' in means else ''
                md.append(f'| {k} | {cell("all")} | {cell("undisturbed")} | {cell("disturbed")} | {ratio} |')
            md.append('')
            md.append('Per trial (total RMSE, deg):\n')
            md.append('| trial | ' + ' | '.join(keys) + ' |')
            md.append('|---|' + '---:|' * len(keys))
            for t in sorted(res):
                md.append(f'| {t} | ' + ' | '.join(f"{res[t]['rmse'][k]['total']:.2f}" for k in keys) + ' |')
            md.append('')
            plot(curves, os.path.join(a.out, 'broad_error.png'), 'BROAD: total error over time',
                 [k for k in ('robust', 'gmv', 'vqf-9d') if k in keys])
    if a.only != 'broad':
        if not os.path.isdir(fdir) or not any(f.startswith('rec') and f.endswith('.csv') for f in os.listdir(fdir)):
            print(f'accuracy: SKIP FIUMARGDB: no records in {fdir}')
        else:
            print('FIUMARGDB:')
            res, curves = run_fiumargdb(fdir, modes, peers, a.out)
            report['fiumargdb'] = res
            keys = list(next(iter(res.values()))['rmse'].keys())
            md.append('### FIUMARGDB (rec11-13): mean of per-record RMS error (deg)\n')
            md.append('| filter | all | before B | at B | after B |')
            md.append('|---|---:|---:|---:|---:|')
            means = {}
            def mean_present(vals):  # nan where no record has the segment (e.g. the authors' direct figure)
                vals = [v for v in vals if not np.isnan(v)]
                return float(np.mean(vals)) if vals else float('nan')
            for k in keys:
                means[k] = {s: mean_present([res[r]['rmse'][k].get(s, np.nan) for r in res])
                            for s in ('all', 'before_B', 'at_B', 'after_B')}
                fmt = lambda v: '' if np.isnan(v) else f'{v:.1f}'
                md.append(f"| {k} | {fmt(means[k]['all'])} | {fmt(means[k]['before_B'])} | {fmt(means[k]['at_B'])} | {fmt(means[k]['after_B'])} |")
            report['fiumargdb_means'] = means
            md.append('')
            plot(curves, os.path.join(a.out, 'fiumargdb_error.png'), 'FIUMARGDB: error over time (aligned at H)',
                 [k for k in ('robust', 'gmv', 'vqf-9d', 'onboard-kf') if k in keys])
    md.append(f'({time.time() - t0:.0f} s; regenerate: `./ht bench accuracy`)')
    text = '\n'.join(md)
    open(os.path.join(a.out, 'accuracy.md'), 'w').write(text + '\n')
    json.dump(report, open(os.path.join(a.out, 'accuracy.json'), 'w'), indent=1)
    print()
    print(text)
    bad, skipped = False, []
    for c in a.check:
        ds, mode, mx = c.split(':')
        key = 'broad_means' if ds == 'broad' else 'fiumargdb_means'
        if key not in report:
            print(f'check {c}: SKIP (no {ds} data)')
            skipped.append(c)
            continue
        v = report[key][mode]['all']['total'] if ds == 'broad' else report[key][mode]['all']
        ok = v <= float(mx)
        bad |= not ok
        print(f"check {ds} {mode}: {v:.2f} deg {'<=' if ok else '>'} {mx}: {'ok' if ok else 'FAIL'}")
    if bad:
        sys.exit(1)
    if skipped:  # a check that could not run is a skip, not a pass (ctest: SKIP_RETURN_CODE 77)
        print(f"SKIP: {', '.join(skipped)}: dataset folder missing or empty under {a.data}")
        sys.exit(77)


if __name__ == '__main__':
    main()
