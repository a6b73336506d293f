#!/usr/bin/env python3
"""Accuracy on real recordings with optical ground truth: every handtrack mode and the public peers.

usage: accuracy.py [--data DIR] [--out DIR] [--only NAME[,NAME...]] [--modes LIST] [--no-peers]
                   [--jobs N] [--mag-scale S] [--cv K --param-grid KEY=v1,v2,...]

DIR holds broad/*.csv and fiumargdb/rec*.csv in the layouts of ../shared/data (default
../shared/data), and any number of further subfolders of CSVs in the common layout (below), each
scored as a dataset of its own, named after its folder (e.g. inria). Writes OUT/accuracy.md,
OUT/accuracy.json and error plots; prints the tables. Recordings are scored in parallel (--jobs,
default the CPU count); the peers' estimates are cached (OUT/../accuracy-cache, keyed by the
file's content hash, the peer's package version and its settings), so a rerun redoes handtrack only.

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

Common layout (a header t_s,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,q_w,q_x,q_y,q_z;
s, rad/s, m/s^2, any magnetometer unit, reference quaternion sensor -> world scalar-first, NaN where
it is missing): every filter gets the same samples with their real dt (handtrack: a BROAD-layout
copy, which ht-filter-offline reads with its timestamps; Fusion, Madgwick, Mahony: dt per sample;
VQF's API takes one fixed sampling time: the median dt). The world frame is aligned once per
recording and filter: the constant rotation W = mean(q_ref (x) q_est*) (chordal quaternion mean)
over the valid-reference rows in the first ALIGN_S seconds from t_a = max(SETTLE_S, first valid
reference time); the score is the RMS of the total angle (and its heading / inclination parts about
the world z axis) of W (x) q_est against q_ref over every valid-reference row from t_a on. No other fit to
the reference (no mounting, no bias, no per-recording tuning); the same code for every filter.
Files whose name contains _Dist_ or disturbed (not undisturbed) form the disturbed group.
"""
import argparse, hashlib, itertools, json, multiprocessing, os, re, subprocess, sys, tempfile, time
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


def run_handtrack(csv_path, modes, params=None, faults=None):
    """{mode: estimates (n x 4)}; faults (a dict), if given, gets {mode: {'sample_rejected': n, 'dt_fault': n}}."""
    extra = [a for kv in (PARAMS if params is None else params) for a in ('--param', kv)]
    out = subprocess.run([os.path.join(BUILD, 'bin', 'ht-filter-offline'), '--no-progress', '-q', '-m', ','.join(modes),
                          *extra, '-o', '-', csv_path], check=True, capture_output=True, text=True).stdout
    rows = [l.split(',') for l in out.splitlines()[1:]]
    res = {}
    for m in modes:
        r = [x for x in rows if x[1] == m]
        res[m] = np.array([[float(x[4]), float(x[5]), float(x[6]), float(x[7])] for x in r])
        if faults is not None:
            fl = np.array([int(x[8]) for x in r], dtype=np.int64)
            faults[m] = {'sample_rejected': int(np.count_nonzero(fl & 32)), 'dt_fault': int(np.count_nonzero(fl & 64))}
    return res


def run_peers(gyr, acc, mag, ts, which, dt=None):
    """dt: per-sample time steps (dt[i] = t[i] - t[i-1], dt[0] = ts) for the peers whose API takes them."""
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
            if dt is None:
                a.update(gd[i], ag[i], mag[i])
            else:
                a.set_sample_period(float(dt[i]))  # imufusion 1.3: the step of the next update
                a.update(gd[i], ag[i], mag[i])
            qq = a.get_quaternion()
            q[i] = qq.wxyz if hasattr(qq, 'wxyz') else qq
        res['fusion'] = q
    if 'madgwick' in which or 'mahony' in which:
        from ahrs.filters import Madgwick, Mahony
        if dt is not None:  # the batch form takes one rate: the same loop as its _compute_all, with dt
            import ahrs.filters.madgwick as amw, ahrs.filters.mahony as amh
            for name in ('madgwick', 'mahony'):
                if name not in which:
                    continue
                f = Madgwick(frequency=1 / ts, gain=0.041) if name == 'madgwick' else Mahony(frequency=1 / ts)
                q = np.zeros((len(gyr), 4))
                q[0] = amw.ecompass(acc[0], mag[0], frame='NED', representation='quaternion') if name == 'madgwick' \
                    else amh.am2q(acc[0], mag[0])
                for i in range(1, len(gyr)):
                    q[i] = f.updateMARG(q[i - 1], gyr[i], acc[i], mag[i], dt=float(dt[i]))
                res[name] = q
            return res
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


# ---------- peer cache, magnetometer scale ----------
PEER_PKG = {'vqf-9d': 'vqf', 'vqf-6d': 'vqf', 'fusion': 'imufusion', 'madgwick': 'ahrs', 'mahony': 'ahrs'}


def file_sha256(path):
    h = hashlib.sha256()
    with open(path, 'rb') as f:
        for blk in iter(lambda: f.read(1 << 20), b''):
            h.update(blk)
    return h.hexdigest()


def cached_peers(path, cfg, gyr, acc, mag, ts, which, dt=None):
    """run_peers, with each peer's result cached under the file's content hash, the peer's package
    version, the code of run_peers and how its input was made (dataset protocol, magnetometer scale)."""
    cache = cfg.get('cache')
    if not which:
        return {}
    if not cache:
        return run_peers(gyr, acc, mag, ts, which, dt)
    import inspect
    from importlib.metadata import version
    code = hashlib.sha256(inspect.getsource(run_peers).encode()).hexdigest()[:16]
    sha = file_sha256(path)
    keys = {}
    for pname in which:
        k = json.dumps([sha, pname, version(PEER_PKG[pname]), code, cfg['kind'], cfg['mag_scale'], dt is not None])
        keys[pname] = os.path.join(cache, sha[:2], hashlib.sha256(k.encode()).hexdigest()[:32] + '.npy')
    res, todo = {}, []
    for pname, f in keys.items():
        if os.path.exists(f):
            res[pname] = np.load(f)
        else:
            todo.append(pname)
    if todo:
        new = run_peers(gyr, acc, mag, ts, todo, dt)
        for pname in todo:
            res[pname] = new[pname]
            os.makedirs(os.path.dirname(keys[pname]), exist_ok=True)
            tmp = keys[pname] + f'.{os.getpid()}.tmp.npy'
            np.save(tmp, new[pname])
            os.replace(tmp, keys[pname])
    return res


def scaled_copy(path, scale, tmpdir, common=False):
    """A copy of the CSV with mag_x/y/z times scale; common layout: also in the BROAD layout
    (t_s -> t, a movement column of 1) that ht-filter-offline reads with its real timestamps."""
    with open(path) as f:
        header = [h.strip() for h in f.readline().strip().split(',')]
    d = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)
    for c in ('mag_x', 'mag_y', 'mag_z'):
        d[:, header.index(c)] *= scale
    if common:
        header = ['t' if h == 't_s' else h for h in header] + ['movement']
        d = np.column_stack([d, np.ones(len(d))])
    out = os.path.join(tmpdir, os.path.basename(path))
    np.savetxt(out, d, fmt='%.10g', delimiter=',', header=','.join(header), comments='')
    return out


def handtrack_input(path, cfg, tmpdir, common=False):
    return scaled_copy(path, cfg['mag_scale'], tmpdir, common) if common or cfg['mag_scale'] != 1 else path


FAULTS = {}  # {dataset: {mode: {'sample_rejected': n, 'dt_fault': n}}}: handtrack's output flags, summed
PLOT_KEYS = ('robust', 'gmv', 'vqf-9d', 'onboard-kf')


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


def broad_one(path, cfg):
    name = os.path.basename(path)[:-4]
    d = np.genfromtxt(path, delimiter=',', names=True)
    gyr, acc, mag = broad_imu(d)
    mag = mag * cfg['mag_scale']
    ref = np.column_stack([d['q_w'], d['q_x'], d['q_y'], d['q_z']])
    mov = d['movement'].astype(bool)
    ts = float(np.median(np.diff(d['t'])))
    with tempfile.TemporaryDirectory() as tmp:
        ests = run_handtrack(handtrack_input(path, cfg, tmp), cfg['modes'], cfg['params'], faults := {})
    ests.update(cached_peers(path, cfg, gyr, acc, mag, ts, cfg['peers']))
    i0, i1 = int(1 / ts), int(5 / ts)
    r, curves = {}, {}
    for k, q in ests.items():
        if k in NEEDS_REST_MAP:
            q = map_rest_enu(q, acc, mag, i0, i1)
        r[k], tot = broad_metric(q, ref, mov)
        if k in PLOT_KEYS:
            curves[k] = (d['t'], tot)
    return name, {'disturbed': name.split('_')[1] == 'disturbed', 'rmse': r, 'ht_faults': faults}, curves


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


def fiumargdb_one(path, cfg):
    name = os.path.basename(path)[:-4]
    d = np.genfromtxt(path, delimiter=',', names=True, autostrip=True)
    skip = 2 if name == 'rec13' else 0  # two stale rows from another pose (README)
    gyr, acc, mag = fiumargdb_imu(d)
    mag = mag * cfg['mag_scale']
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
    with tempfile.TemporaryDirectory() as tmp:
        ests = run_handtrack(handtrack_input(path, cfg, tmp), cfg['modes'], cfg['params'], faults := {})
    ests.update(cached_peers(path, cfg, gyr, acc, mag, ts, cfg['peers']))
    ests['onboard-kf'] = kf
    r, curves = {}, {}
    for k, q in ests.items():
        r[k], err = fiu_protocol(q, cam, tracked, gyr, pos_x, t, q_m, skip)
        if k in PLOT_KEYS:
            curves[k] = (t, err)
    if True:
        r['onboard-kf (authors: direct, all rows)'] = {'all': float(np.sqrt(np.mean(qangle_deg(cam[skip:], kf[skip:])**2)))}
    return name, {'rmse': r, 'ht_faults': faults}, curves


# ---------- common layout ----------
COMMON_COLS = ['t_s', 'gyr_x', 'gyr_y', 'gyr_z', 'acc_x', 'acc_y', 'acc_z', 'mag_x', 'mag_y', 'mag_z',
               'q_w', 'q_x', 'q_y', 'q_z']
SETTLE_S = 2.0  # the filters' start-up transient left out of the alignment and the score
ALIGN_S = 5.0   # the world alignment window (valid-reference rows), s
OWN_PROTOCOL = ('broad', 'fiumargdb')


def is_common_csv(path):
    try:
        with open(path) as f:
            return [h.strip() for h in f.readline().strip().split(',')] == COMMON_COLS
    except (OSError, UnicodeDecodeError):
        return False


def common_files(folder):
    return sorted(os.path.join(folder, f) for f in os.listdir(folder)
                  if f.endswith('.csv') and is_common_csv(os.path.join(folder, f)))


def common_datasets(data_dir):
    """{name: folder} for every subfolder of data_dir (but broad/, fiumargdb/) holding common-layout CSVs."""
    out = {}
    if not os.path.isdir(data_dir):
        return out
    for n in sorted(os.listdir(data_dir)):
        p = os.path.join(data_dir, n)
        if n not in OWN_PROTOCOL and os.path.isdir(p) and common_files(p):
            out[n] = p
    return out


def is_disturbed(name):
    return bool(re.search(r'_Dist_|(?<![Uu]n)disturbed', name))


def read_common(path):
    """A common-layout CSV: dict of t (s), gyr (rad/s), acc (m/s^2), mag (as recorded), ref (w,x,y,z;
    NaN where missing), valid (reference present). ValueError for a file in another layout."""
    if not is_common_csv(path):
        raise ValueError(f'{path}: header is not the common layout ({",".join(COMMON_COLS)})')
    d = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)
    if d.shape[1] != len(COMMON_COLS):
        raise ValueError(f'{path}: {d.shape[1]} columns, expected {len(COMMON_COLS)}')
    ref = d[:, 10:14]
    valid = np.all(np.isfinite(ref), axis=1)
    return {'t': d[:, 0], 'gyr': d[:, 1:4], 'acc': d[:, 4:7], 'mag': d[:, 7:10], 'ref': ref, 'valid': valid}


def common_protocol(q_est, ref, valid, t):
    """World alignment from the first ALIGN_S s of valid reference after SETTLE_S, then RMS of the
    total / heading / inclination angle over the valid rows from there on. Returns (rmse dict, err deg)."""
    if not valid.any():
        raise ValueError('no row with a reference')
    t_a = max(SETTLE_S, float(t[valid][0]))
    sel = valid & (t >= t_a)
    if not sel.any():
        t_a = float(t[valid][0]); sel = valid & (t >= t_a)
    win = sel & (t < t_a + ALIGN_S)
    q_est = qnorm(np.asarray(q_est, float))
    w = quat_mean(qmul(ref[win], qconj(q_est[win])))
    aligned = qmul(w, q_est)
    refn = np.where(valid[:, None], ref, [1.0, 0, 0, 0])
    r, tot = broad_metric(aligned, qnorm(refn), sel)
    tot = np.where(valid, tot, np.nan)
    return r, tot


def common_one(path, cfg):
    name = os.path.basename(path)[:-4]
    c = read_common(path)
    t, gyr, acc, mag = c['t'], c['gyr'], c['acc'], c['mag'] * cfg['mag_scale']
    dt = np.diff(t, prepend=t[0])
    ts = float(np.median(np.diff(t)))
    dt[0] = ts
    with tempfile.TemporaryDirectory() as tmp:
        ests = run_handtrack(handtrack_input(path, cfg, tmp, common=True), cfg['modes'], cfg['params'], faults := {})
    for k, q in ests.items():
        if len(q) != len(t):
            raise RuntimeError(f'{name}: {k}: {len(q)} estimates for {len(t)} samples')
    ests.update(cached_peers(path, cfg, gyr, acc, mag, ts, cfg['peers'], dt))
    r, curves = {}, {}
    for k, q in ests.items():
        r[k], tot = common_protocol(q, c['ref'], c['valid'], t)
        if k in PLOT_KEYS:
            curves[k] = (t, tot)
    return name, {'disturbed': is_disturbed(name), 'rmse': r, 'ht_faults': faults}, curves


# ---------- running a dataset ----------
def _job(args):
    fn, path, cfg = args
    try:
        return fn(path, cfg)
    except (ValueError, RuntimeError, OSError, subprocess.CalledProcessError) as e:  # one bad file: counted, skipped
        detail = (e.stderr or '').strip().splitlines()[-1:] if isinstance(e, subprocess.CalledProcessError) else []
        return os.path.basename(path)[:-4], None, ' '.join([str(e)] + detail)


ERRORS = []  # (dataset, recording, message): recordings that could not be scored (left out of the means)


def run_dataset(kind, files, cfg, jobs):
    """Scores every file (in parallel over recordings); prints a line per recording, in file order."""
    fn = {'broad': broad_one, 'fiumargdb': fiumargdb_one}.get(kind, common_one)
    cfg = dict(cfg, kind=kind if kind in OWN_PROTOCOL else 'common')
    tasks = [(fn, f, cfg) for f in files]
    results, curves = {}, {}
    fmt = '.1f' if kind == 'fiumargdb' else '.2f'
    key = 'all' if kind == 'fiumargdb' else 'total'
    if jobs > 1 and len(tasks) > 1:
        with multiprocessing.get_context('fork').Pool(min(jobs, len(tasks))) as pool:
            it = pool.imap(_job, tasks)
            outs = list(_printing(it, fmt, key, cfg.get('quiet'), kind))
    else:
        outs = list(_printing(map(_job, tasks), fmt, key, cfg.get('quiet'), kind))
    for name, res, cv in outs:
        results[name], curves[name] = res, cv
    if not results:
        raise SystemExit(f'accuracy: error: no recording of {kind} could be scored (see the errors above)')
    tot = {}
    for res in results.values():
        for m, f in res.get('ht_faults', {}).items():
            for k, v in f.items():
                tot.setdefault(m, {}).setdefault(k, 0)
                tot[m][k] += v
    bad = {m: f for m, f in tot.items() if any(f.values())}
    if bad:  # e.g. a magnetometer unit whose |m| exceeds max_mag_ut: every sample rejected
        print(f'  WARNING {kind}: handtrack samples rejected / dt faults: ' +
              ', '.join(f"{m} {f['sample_rejected']} / {f['dt_fault']}" for m, f in bad.items()), flush=True)
    FAULTS[kind] = tot
    return results, curves


def _printing(it, fmt, key, quiet, kind=''):
    for name, res, cv in it:
        if res is None:
            print(f'  ERROR {name}: {cv} (left out)', flush=True)
            ERRORS.append((kind, name, cv))
            continue
        if not quiet:
            print(f"  {name}: " + ', '.join(f"{k} {v[key]:{fmt}}" for k, v in res['rmse'].items() if key in v), flush=True)
        yield name, res, cv


def group_means(res, keys):
    groups = {'all': list(res), 'undisturbed': [k for k in res if not res[k]['disturbed']],
              'disturbed': [k for k in res if res[k]['disturbed']]}
    nan = float('nan')
    means = {k: {g: {m: (float(np.mean([res[t]['rmse'][k][m] for t in ts])) if ts else nan)
                     for m in ('total', 'heading', 'inclination')} for g, ts in groups.items()} for k in keys}
    return groups, means


def common_tables(ds, res, peers):
    keys = list(next(iter(res.values()))['rmse'].keys())
    groups, means = group_means(res, keys)
    md = [f'### {ds} (common layout, {len(res)} recordings: {len(groups["undisturbed"])} undisturbed, '
          f'{len(groups["disturbed"])} disturbed): mean of per-recording RMSE (deg), total / heading / inclination\n']
    present = [p for p in peers if p in means]
    best = {g: min(present, key=lambda p: means[p][g]['total']) for g in groups if groups[g]} if present else {}
    md.append('| filter | all | undisturbed | disturbed | ratio to the best peer (all / undist. / dist.) |')
    md.append('|---|---|---|---|---|')
    fmt = lambda v: '{total:.2f} / {heading:.2f} / {inclination:.2f}'.format(**v)
    for k in keys:
        ratio = ' / '.join(f"{means[k][g]['total'] / means[best[g]][g]['total']:.2f}" if g in best else '-' for g in groups) if best else ''
        md.append(f'| {k} | ' + ' | '.join(fmt(means[k][g]) if groups[g] else '' for g in groups) + f' | {ratio} |')
    if best:
        md.append('\nBest peer: ' + ', '.join(f'{g} {best[g]}' for g in best) + '.')
    md.append('')
    md.append('Per recording (total RMSE, deg):\n')
    md.append('| recording | dist. | ' + ' | '.join(keys) + ' |')
    md.append('|---|---|' + '---:|' * len(keys))
    for t in sorted(res):
        md.append(f'| {t} | {"yes" if res[t]["disturbed"] else ""} | ' +
                  ' | '.join(f"{res[t]['rmse'][k]['total']:.2f}" for k in keys) + ' |')
    md.append('')
    return md, means, best


# ---------- k-fold cross-validation by recording ----------
def parse_grid(items):
    grid = []
    for it in items:
        k, _, vs = it.partition('=')
        if not k or not vs:
            raise SystemExit(f'accuracy: --param-grid {it!r}: expected KEY=v1,v2,...')
        grid.append([f'{k}={v}' for v in vs.split(',')])
    return [list(p) for p in itertools.product(*grid)]


def cross_validate(errs, names, k):
    """errs: {point: {recording: error}}. Folds: recordings in sorted order, i mod k. For each fold the
    point with the lowest mean error on the other folds is scored on the held-out fold. Returns
    (cv mean over all recordings, [(fold, chosen point, held-out mean)], in-sample best point, its mean)."""
    names = sorted(names)
    folds = [[n for i, n in enumerate(names) if i % k == f] for f in range(k)]
    held, per_fold = [], []
    for f, test in enumerate(folds):
        train = [n for n in names if n not in test]
        best = min(errs, key=lambda p: np.mean([errs[p][n] for n in train]))
        per_fold.append((f, best, float(np.mean([errs[best][n] for n in test]))))
        held += [errs[best][n] for n in test]
    ins = min(errs, key=lambda p: np.mean([errs[p][n] for n in names]))
    return float(np.mean(held)), per_fold, ins, float(np.mean([errs[ins][n] for n in names]))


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


def write_report(out, name, md, report):
    """OUT/NAME.md (the tables) and OUT/NAME.json (every figure), and the tables on stdout."""
    text = '\n'.join(md)
    open(os.path.join(out, name + '.md'), 'w').write(text + '\n')
    json.dump(report, open(os.path.join(out, name + '.json'), 'w'), indent=1)
    print()
    print(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--data', default=os.path.join(root, '..', 'shared', 'data'))
    ap.add_argument('--out', default=os.path.join(root, 'out', 'accuracy'))
    ap.add_argument('--only', help='comma-separated dataset names: broad, fiumargdb, or a common-layout subfolder of --data')
    ap.add_argument('--modes', default=','.join(HT_MODES))
    ap.add_argument('--no-peers', action='store_true')
    ap.add_argument('--param', action='append', default=[], help='KEY=VALUE filter parameter override (exploration)')
    ap.add_argument('--jobs', type=int, default=os.cpu_count() or 1, help='worker processes (default: the CPU count)')
    ap.add_argument('--cache', help="peers' results cache (default OUT/../accuracy-cache)")
    ap.add_argument('--no-cache', action='store_true')
    ap.add_argument('--mag-scale', type=float, default=1.0,
                    help='multiply every magnetometer sample by this, for every filter (unit independence test)')
    ap.add_argument('--limit', type=int, default=0, help='only the first N recordings of each dataset (development)')
    ap.add_argument('--cv', type=int, default=0, metavar='K',
                    help='k-fold cross-validation by recording over --param-grid, for the first of --modes (no peers)')
    ap.add_argument('--param-grid', action='append', default=[], metavar='KEY=v1,v2,...')
    ap.add_argument('--check', action='append', default=[], metavar='DATASET:MODE:MAX',
                    help='exit 1 if MODE\'s mean total error on DATASET (broad, fiumargdb, a common-layout folder) exceeds MAX deg (a test)')
    a = ap.parse_args()
    PARAMS.extend(a.param)
    modes = a.modes.split(',')
    peers = [] if a.no_peers else ['vqf-9d', 'vqf-6d', 'fusion', 'madgwick', 'mahony']
    if a.mag_scale <= 0:
        ap.error('--mag-scale must be > 0')
    os.makedirs(a.out, exist_ok=True)
    cache = None if a.no_cache else (a.cache or os.path.join(os.path.dirname(os.path.abspath(a.out)), 'accuracy-cache'))
    commons = common_datasets(a.data)
    known = list(OWN_PROTOCOL) + list(commons)
    only = a.only.split(',') if a.only else None
    for n in only or []:
        if n not in known:  # a missing folder is a skip (exit 77 below if nothing is scored), with the names known
            print(f"accuracy: SKIP {n}: no such dataset under {a.data} (broad, fiumargdb, or a subfolder of "
                  f"common-layout CSVs; found: {', '.join(commons) or 'none'})")
    want = lambda n: only is None or n in only
    for c in a.check:
        if len(c.split(':')) != 3:
            ap.error(f'--check {c}: expected DATASET:MODE:MAX')
    cfg = {'modes': modes, 'peers': peers, 'params': list(a.param), 'mag_scale': a.mag_scale, 'cache': cache}
    report = {'modes': modes, 'peers': peers, 'mag_scale': a.mag_scale, 'params': list(a.param)}
    md = []
    if a.mag_scale != 1:
        md.append(f'(magnetometer scaled by {a.mag_scale:g} for every filter)\n')
    t0 = time.time()
    lim = lambda fs: fs[:a.limit] if a.limit > 0 else fs
    bdir, fdir = os.path.join(a.data, 'broad'), os.path.join(a.data, 'fiumargdb')
    if a.cv:
        return main_cv(a, modes[0], commons, want, lim, cfg)
    if want('broad'):
        if not os.path.isdir(bdir) or not any(f.endswith('.csv') for f in os.listdir(bdir)):
            print(f'accuracy: SKIP BROAD: no trials in {bdir}')
        else:
            print('BROAD:')
            files = lim(sorted(os.path.join(bdir, f) for f in os.listdir(bdir) if f.endswith('.csv')))
            res, curves = run_dataset('broad', files, cfg, a.jobs)
            report['broad'] = res
            keys = list(next(iter(res.values()))['rmse'].keys())
            md.append('### BROAD: mean of per-trial RMSE (deg), total / heading / inclination\n')
            md.append('| filter | all | undisturbed | disturbed | ratio to VQF 9D (all / undist. / dist.) |')
            md.append('|---|---|---|---|---|')
            groups, means = group_means(res, keys)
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
    if want('fiumargdb'):
        if not os.path.isdir(fdir) or not any(f.startswith('rec') and f.endswith('.csv') for f in os.listdir(fdir)):
            print(f'accuracy: SKIP FIUMARGDB: no records in {fdir}')
        else:
            print('FIUMARGDB:')
            files = lim(sorted(os.path.join(fdir, f) for f in os.listdir(fdir) if f.startswith('rec') and f.endswith('.csv')))
            res, curves = run_dataset('fiumargdb', files, cfg, a.jobs)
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
    for ds, folder in commons.items():
        if not want(ds):
            continue
        print(f'{ds} (common layout):')
        res, curves = run_dataset(ds, lim(common_files(folder)), cfg, a.jobs)
        report[ds] = res
        tab, means, best = common_tables(ds, res, peers)
        report[f'{ds}_means'], report[f'{ds}_best_peer'] = means, best
        md += tab
        keys = list(next(iter(res.values()))['rmse'].keys())
        plot(dict(sorted(curves.items())[:24]), os.path.join(a.out, f'{ds}_error.png'),
             f'{ds}: total error over time (first 24 recordings)', [k for k in ('robust', 'gmv', 'vqf-9d') if k in keys])
    elapsed = time.time() - t0
    report['elapsed_s'], report['jobs'], report['ht_faults'] = elapsed, a.jobs, FAULTS
    report['errors'] = [{'dataset': d, 'recording': n, 'message': m} for d, n, m in ERRORS]
    if ERRORS:
        md.append(f'**{len(ERRORS)} recording(s) could not be scored (left out of the means):** ' +
                  '; '.join(f'{d}/{n}: {m}' for d, n, m in ERRORS) + '\n')
    for ds, tot in FAULTS.items():
        bad = {m: f for m, f in tot.items() if any(f.values())}
        if bad:
            md.append(f'**{ds}: handtrack flagged samples rejected / dt faults:** ' +
                      ', '.join(f"{m} {f['sample_rejected']} / {f['dt_fault']}" for m, f in bad.items()) + '\n')
    md.append(f'({elapsed:.0f} s, {a.jobs} worker processes; regenerate: `./ht bench accuracy`)')
    write_report(a.out, 'accuracy', md, report)
    bad, skipped = False, []
    for c in a.check:
        ds, mode, mx = c.split(':')
        key = f'{ds}_means'
        if key not in report:
            print(f'check {c}: SKIP (no {ds} data)')
            skipped.append(c)
            continue
        v = report[key][mode]['all'] if ds == 'fiumargdb' else report[key][mode]['all']['total']
        ok = v <= float(mx)
        bad |= not ok
        print(f"check {ds} {mode}: {v:.2f} deg {'<=' if ok else '>'} {mx}: {'ok' if ok else 'FAIL'}")
    if ERRORS:
        print(f'accuracy: error: {len(ERRORS)} recording(s) could not be scored (see above)', file=sys.stderr)
        bad = True
    if bad:
        sys.exit(1)
    scored = [k for k in report if k.endswith('_means')]
    if not scored:
        print(f'SKIP: no dataset scored under {a.data}')
        sys.exit(77)
    if skipped:  # a check that could not run is a skip, not a pass (ctest: SKIP_RETURN_CODE 77)
        print(f"SKIP: {', '.join(skipped)}: dataset folder missing or empty under {a.data}")
        sys.exit(77)


def main_cv(a, mode, commons, want, lim, cfg):
    """--cv K: every --param-grid point on every selected dataset (mode only, no peers), then k-fold by recording."""
    if not a.param_grid:
        raise SystemExit('accuracy: --cv needs at least one --param-grid KEY=v1,v2,...')
    points = parse_grid(a.param_grid)
    t0 = time.time()
    sets = {}
    bdir, fdir = os.path.join(a.data, 'broad'), os.path.join(a.data, 'fiumargdb')
    if want('broad') and os.path.isdir(bdir):
        sets['broad'] = sorted(os.path.join(bdir, f) for f in os.listdir(bdir) if f.endswith('.csv'))
    if want('fiumargdb') and os.path.isdir(fdir):
        sets['fiumargdb'] = sorted(os.path.join(fdir, f) for f in os.listdir(fdir) if f.startswith('rec') and f.endswith('.csv'))
    for ds, folder in commons.items():
        if want(ds):
            sets[ds] = common_files(folder)
    md = [f'### {a.cv}-fold cross-validation by recording: {mode}, grid ' + ', '.join(a.param_grid) + '\n',
          '| dataset | n | in-sample best point | its mean (deg) | cross-validated mean (deg) | defaults (deg) | chosen per fold |',
          '|---|---:|---|---:|---:|---:|---|']
    report = {'mode': mode, 'grid': a.param_grid, 'k': a.cv, 'datasets': {}}
    for ds, files in sets.items():
        files = lim(files)
        if len(files) < a.cv:
            print(f'accuracy: SKIP cv {ds}: {len(files)} recordings < K={a.cv}')
            continue
        errs = {}
        for pt in [()] + [tuple(p) for p in points]:
            c = dict(cfg, modes=[mode], peers=[], params=list(cfg['params']) + list(pt), quiet=True)
            res, _ = run_dataset(ds, files, c, a.jobs)
            key = 'all' if ds == 'fiumargdb' else 'total'
            errs[pt] = {n: res[n]['rmse'][mode][key] for n in res}
            print(f"  {ds} {' '.join(pt) or 'defaults'}: mean {np.mean(list(errs[pt].values())):.3f}", flush=True)
        names = sorted(set.intersection(*[set(e) for e in errs.values()]))  # scored at every grid point
        default = float(np.mean([errs[()][n] for n in names]))
        grid_errs = {pt: v for pt, v in errs.items() if pt}
        cvm, per_fold, ins, insm = cross_validate(grid_errs, names, a.cv)
        md.append(f"| {ds} | {len(files)} | {' '.join(ins)} | {insm:.2f} | {cvm:.2f} | {default:.2f} | " +
                  '; '.join(f"{f}: {' '.join(p)} ({m:.2f})" for f, p, m in per_fold) + ' |')
        report['datasets'][ds] = {'errors': {' '.join(p) or 'defaults': v for p, v in errs.items()}, 'cv_mean': cvm,
                                  'in_sample_best': ' '.join(ins), 'in_sample_mean': insm, 'defaults_mean': default,
                                  'folds': [{'fold': f, 'chosen': ' '.join(p), 'held_out_mean': m} for f, p, m in per_fold]}
    done = report['datasets']
    if len(done) > 1:  # leave one dataset out: choose on the others (mean ratio to their defaults), score on it
        md += ['', 'Leave one dataset out (the point with the lowest mean, over the other datasets, of its mean error '
               'divided by their defaults\' mean; scored on the held-out dataset):\n',
               '| held-out dataset | chosen on the others | its mean (deg) | defaults (deg) | in-sample best (deg) |',
               '|---|---|---:|---:|---:|']
        pts = [p for p in done[next(iter(done))]['errors'] if p != 'defaults']
        mean_of = lambda ds, p: float(np.mean(list(done[ds]['errors'][p].values())))
        for ds in done:
            others = [o for o in done if o != ds]
            ch = min(pts, key=lambda p: np.mean([mean_of(o, p) / done[o]['defaults_mean'] for o in others]))
            done[ds]['lodo'] = {'chosen': ch, 'mean': mean_of(ds, ch)}
            md.append(f"| {ds} | {ch} | {mean_of(ds, ch):.2f} | {done[ds]['defaults_mean']:.2f} | {done[ds]['in_sample_mean']:.2f} |")
    md.append(f'\n({time.time() - t0:.0f} s, {a.jobs} worker processes)')
    write_report(a.out, 'accuracy_cv', md, report)


if __name__ == '__main__':
    main()
