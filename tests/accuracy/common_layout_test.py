#!/usr/bin/env python3
"""bench/accuracy.py's common-layout path: the reader on a real Inria recording, the scoring protocol on
synthetic cases with a known answer.

usage: common_layout_test.py synthetic | inria DATA_DIR
  synthetic    the k-fold selection on a known case; truth = W (x) estimate for a constant world rotation W -> RMSE ~ 0; a constant body-side
               offset is NOT fitted away; a heading drift after the alignment window shows as heading only.
  inria        the reader on DATA_DIR/inria (exit 77, 'SKIP: <why>', when the folder is missing): row count,
               time base, units (|acc| ~ 9.81 at rest, gyro in rad/s against the reference's own rate),
               the dataset discovery and its disturbed split.
"""
import os, sys
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'bench'))
import accuracy as A  # noqa: E402

fails = []


def check(cond, what):
    print(f"{'ok  ' if cond else 'FAIL'} {what}")
    if not cond:
        fails.append(what)


def axis_angle(axis, ang):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * axis])


def synthetic():
    rng = np.random.default_rng(7)
    n = 6000
    t = np.cumsum(rng.uniform(0.004, 0.012, n)); t -= t[0]       # irregular dt
    w = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)             # a smooth random body rate
    q = np.zeros((n, 4)); q[0] = A.qnorm(rng.normal(size=4))
    for i in range(1, n):
        a = w[i] * (t[i] - t[i - 1])
        q[i] = A.qnorm(A.qmul(q[i - 1], axis_angle(a, np.linalg.norm(a)) if np.linalg.norm(a) > 0 else [1, 0, 0, 0]))
    W = A.qnorm(rng.normal(size=4))
    truth = A.qmul(W, q)
    valid = np.ones(n, bool); valid[:150] = False; valid[2000:2300] = False    # reference gaps
    truth[~valid] = np.nan
    r, err = A.common_protocol(q, truth, valid, t)
    print(f'  constant world rotation: {r}')
    check(r['total'] < 1e-6 and r['heading'] < 1e-6 and r['inclination'] < 1e-6, 'truth = W (x) est: RMSE ~ 0')
    check(np.isnan(err[~valid]).all() and np.nanmax(err) < 1e-6, 'error curve: NaN where no reference, ~0 elsewhere')
    # a constant body-side offset (mounting) is an error the protocol must keep: 5 deg about x
    m = axis_angle([1, 0, 0], np.radians(5))
    r2, _ = A.common_protocol(A.qmul(q, m), truth, valid, t)
    check(4.5 < r2['total'] < 5.5, f"a body-side 5 deg offset is not fitted away (scored {r2['total']:.3f} deg)")
    # a heading drift starting after the alignment window: heading error only
    t_a = max(A.SETTLE_S, t[valid][0])
    th = np.where(t > t_a + A.ALIGN_S, np.radians(2.0) * (t - t_a - A.ALIGN_S), 0.0)
    rz = np.column_stack([np.cos(th / 2), 0 * th, 0 * th, np.sin(th / 2)])
    truth3 = A.qmul(rz, truth)
    truth3[~valid] = np.nan
    r3, e3 = A.common_protocol(q, truth3, valid, t)
    sel = valid & (t >= t_a)
    expect = float(np.degrees(np.sqrt(np.mean(th[sel]**2))))
    print(f'  heading drift: {r3}, expected total = heading = {expect:.3f}')
    check(abs(r3['total'] - expect) < 1e-3 and abs(r3['heading'] - expect) < 1e-3 and r3['inclination'] < 1e-3,
          'world-z drift after the window: total = heading = RMS drift, inclination 0')
    # k-fold by recording: folds are i mod k of the sorted names; a known case where CV and in-sample differ
    names = [f'r{i}' for i in range(6)]
    errs = {('p1',): dict(zip(names, [1, 1, 1, 1, 10, 10])), ('p2',): dict(zip(names, [3.5] * 6))}
    cvm, folds, ins, insm = A.cross_validate(errs, names, 3)
    check(abs(cvm - 29 / 6) < 1e-12 and [f[1] for f in folds] == [('p2',), ('p1',), ('p1',)] and ins == ('p2',)
          and insm == 3.5, f'cross-validation: cv {cvm:.4f} (expected {29 / 6:.4f}), folds {folds}, in-sample {ins} {insm}')
    check(A.parse_grid(['a=1,2', 'b=x']) == [['a=1', 'b=x'], ['a=2', 'b=x']], 'parameter grid: the cartesian product')
    check(A.is_disturbed('Jakob_iPhone5_Dist_AR') and not A.is_disturbed('Jakob_iPhone5_NoDist_AR')
          and A.is_disturbed('24_disturbed_tapping_A') and not A.is_disturbed('01_undisturbed_slow_rotation_A'),
          'disturbed group by name (_Dist_, disturbed; not _NoDist_, undisturbed)')


def inria(data):
    folder = os.path.join(data, 'inria')
    if not os.path.isdir(folder):
        print(f'SKIP: no Inria dataset folder {folder}')
        sys.exit(77)
    name = 'Jakob_iPhone4S_NoDist_AR.csv'
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        print(f'SKIP: {path} missing')
        sys.exit(77)
    with open(path) as f:
        lines = [l for l in f.read().splitlines() if l.strip()]
    c = A.read_common(path)
    check(len(c['t']) == len(lines) - 1, f"rows: {len(c['t'])} read = {len(lines) - 1} data lines")
    check(c['gyr'].shape == c['acc'].shape == c['mag'].shape == (len(c['t']), 3) and c['ref'].shape == (len(c['t']), 4),
          'columns: gyro, acc, mag 3 each, reference 4')
    dt = np.diff(c['t'])
    check(c['t'][0] == 0 and (dt > 0).all() and dt.max() < 0.1, f'time base: from 0, increasing, max dt {dt.max():.4f} s')
    check(np.isfinite(c['gyr']).all() and np.isfinite(c['acc']).all() and np.isfinite(c['mag']).all(), 'IMU columns finite')
    check(0.5 < c['valid'].mean() <= 1 and (~c['valid']).any() == np.isnan(c['ref']).any(),
          f"reference valid on {c['valid'].mean():.1%} of rows, NaN rows = invalid")
    g = np.linalg.norm(c['gyr'], axis=1)
    rest = g <= np.percentile(g, 5)  # the recordings hold no true rest: the quietest 5 % of rows
    a_rest = np.median(np.linalg.norm(c['acc'][rest], axis=1))
    check(abs(a_rest - 9.81) < 0.3, f'|acc| on the quietest 5 % of rows (|gyro| <= {g[rest].max():.3f} rad/s): '
          f'{a_rest:.3f} m/s^2 (m/s^2: ~9.81; g would be ~1)')
    # gyro in rad/s: its magnitude against the reference's own rotation rate (consecutive valid rows)
    v = c['valid'][:-1] & c['valid'][1:]
    ang = np.radians(A.qangle_deg(c['ref'][:-1][v], c['ref'][1:][v])) / dt[v]
    ratio = np.median(g[:-1][v]) / np.median(ang)
    check(0.7 < ratio < 1.4, f'median |gyro| / reference rate = {ratio:.2f} (rad/s: ~1; deg/s would be ~57)')
    mn = np.median(np.linalg.norm(c['mag'], axis=1))
    check(15 < mn < 80, f'median |mag| {mn:.1f} (uT)')
    ds = A.common_datasets(data)
    check('inria' in ds and 'broad' not in ds and 'fiumargdb' not in ds, f'common-layout datasets found: {list(ds)}')
    files = A.common_files(folder)
    nd = sum(A.is_disturbed(os.path.basename(f)) for f in files)
    ndist = sum('_Dist_' in f for f in os.listdir(folder) if f.endswith('.csv'))
    check(len(files) == len([f for f in os.listdir(folder) if f.endswith('.csv')]) and nd == ndist and 0 < nd < len(files),
          f'{len(files)} recordings, {nd} disturbed (_Dist_)')
    bdir = os.path.join(data, 'broad')
    if os.path.isdir(bdir):
        b = sorted(os.listdir(bdir))[0]
        try:
            A.read_common(os.path.join(bdir, b))
            check(False, 'a BROAD file is refused by the common-layout reader')
        except ValueError as e:
            check('common layout' in str(e), f'a BROAD file is refused: {e}')


if __name__ == '__main__':
    if len(sys.argv) < 2 or sys.argv[1] not in ('synthetic', 'inria') or (sys.argv[1] == 'inria' and len(sys.argv) != 3):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    synthetic() if sys.argv[1] == 'synthetic' else inria(sys.argv[2])
    if fails:
        print(f'{len(fails)} check(s) failed')
        sys.exit(1)
    print('all checks passed')
