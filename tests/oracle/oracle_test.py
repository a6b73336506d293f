"""The C++ paper modes against the NumPy oracle (paper_oracle.py), sample by sample,
on the simulator (ht-sim-log) and on real recordings (BROAD, FIUMARGDB).

Both see bit-identical inputs: an LCM log of IMU_<SENSOR> events (ht-sim-log's,
or dataset_to_log's from the CSV through the project's reader), which
ht-filter-offline filters (its ORIENT_* events hold the C++ estimates as exact
doubles) and the oracle reads.

Agreement: the rotation angle between the two estimates of every sample, every
mode, must stay below TOL (default 1e-9 rad). Why that bound: the two
implementations compute the same functions in different ways (series vs
trigonometric SLERP, body-rate vs Eq. 5 exp, Eigen's rotation vs triple
products, running moments vs stored samples), so they differ by rounding,
~1e-16 per operation. Every decision of these modes (stillness, bias samples,
alpha) depends on the input only, never on the estimate, and the corrections
contract the orientation error, so the rounding differences do not grow:
measured maxima: 2.1e-14 rad on the simulator, 1.6e-14 on FIUMARGDB, 7.2e-16 on BROAD, over 4,000-6,000 samples (printed per
run). 1e-9 rad leaves four orders of magnitude for other compilers and
libms, and any wrong equation, weight or argument order shows as >= 1e-4 rad
within a few samples. The flags (valid, initialising, static, magnetic
disturbance, accelerometer rejected, dt fault) must be identical.

Exit 0: all agree. 1: a disagreement (the first sample, the mode, both
quaternions printed). 77: a dataset folder is missing (the simulator cases
still ran; "SKIP:" says which). usage: oracle_test.py BIN_DIR DATA_DIR WORK_DIR
"""
import math
import os
import subprocess
import sys

import numpy as np

import lcm
from ht import imu_t, orient_t

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paper_oracle as po  # noqa: E402

MODES = ('gmv', 'gmv-d', 'gmvdmk')
TOL = float(os.environ.get('HT_ORACLE_TOL', '1e-9'))
ROWS = 4000


def read_imu(path):
    out = {}
    for ev in lcm.EventLog(path, 'r'):
        if ev.channel.startswith('IMU_'):
            m = imu_t.decode(ev.data)
            out.setdefault(m.sensor, []).append(m)
    return out


def read_orient(path):
    out = {}
    for ev in lcm.EventLog(path, 'r'):
        if ev.channel.startswith('ORIENT_'):
            o = orient_t.decode(ev.data)
            out.setdefault((o.sensor, o.mode), []).append(o)
    return out


def sample(m):
    return dict(t_us=m.device_utime if m.device_utime >= 0 else m.utime, gyro=np.array(m.gyro_rad_s),
                accel=np.array(m.accel_m_s2), mag=np.array(m.mag_ut), has_mag=bool(m.has_mag),
                has_confidence=bool(m.has_confidence), confidence=float(m.confidence))


def compare(name, bin_dir, in_log, work):
    est_log = os.path.join(work, name + '-est.lcm')
    subprocess.run([os.path.join(bin_dir, 'ht-filter-offline'), '-q', '--no-progress', '--no-diag', '-m',
                    ','.join(MODES), '--out-log', est_log, in_log], check=True)
    imu, est = read_imu(in_log), read_orient(est_log)
    ok = True
    for sensor, msgs in sorted(imu.items()):
        smps = [sample(m) for m in msgs]
        for mode in MODES:
            cpp = est.get((sensor, mode), [])
            if len(cpp) != len(smps):
                print(f'{name} {sensor} {mode}: {len(cpp)} C++ estimates for {len(smps)} samples')
                ok = False
                continue
            f = po.PaperFilter(mode)
            worst, worst_i, bad_flags, first_bad = 0.0, -1, 0, None
            tail = 0.0
            for i, (s, o) in enumerate(zip(smps, cpp)):
                q, flags = f.step(s)
                qc = np.array(o.q_wxyz)
                e = po.qangle(q, qc)
                if not math.isfinite(e):
                    e = math.inf
                if e > worst:
                    worst, worst_i = e, i
                if i >= len(smps) - 500:
                    tail = max(tail, e)
                if flags != o.flags:
                    bad_flags += 1
                if first_bad is None and (e > TOL or flags != o.flags):
                    first_bad = (i, q, flags, qc, o.flags)
            print(f'{name} {sensor} {mode}: {len(smps)} samples, max difference {worst:.3g} rad (sample {worst_i}),'
                  f' last 500 samples {tail:.3g} rad, {bad_flags} flag mismatches')
            if first_bad:
                i, q, fl, qc, fc = first_bad
                print(f'  FAIL: first disagreement at sample {i} (seq {msgs[i].seq}): oracle {np.round(q, 12)} flags '
                      f'{fl}, C++ {np.round(qc, 12)} flags {fc} ({po.qangle(q, qc):.3g} rad; tolerance {TOL:g})')
                ok = False
    return ok


def main():
    bin_dir, data_dir, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    ok, skipped = True, []
    sim = os.path.join(work, 'sim.lcm')
    subprocess.run([os.path.join(bin_dir, 'ht-sim-log'), '-q', '--seconds', '60', '--seed', '3', '--sensors',
                    'HAND,INDEX', sim], check=True)
    ok &= compare('sim', bin_dir, sim, work)
    cases = [('broad', '01_undisturbed_slow_rotation_A.csv'), ('broad', '15_undisturbed_fast_translation_A.csv'),
             ('broad', '28_disturbed_stationary_magnet_A.csv'), ('fiumargdb', 'rec11.csv'), ('fiumargdb', 'rec13.csv')]
    for ds, fname in cases:
        path = os.path.join(data_dir, ds, fname)
        if not os.path.isfile(path):
            skipped.append(path)
            continue
        name = f'{ds}-{fname[:-4]}'
        log = os.path.join(work, name + '.lcm')
        subprocess.run([os.path.join(bin_dir, 'dataset_to_log'), path, log, str(ROWS)], check=True)
        ok &= compare(name, bin_dir, log, work)
    if not ok:
        print('oracle: the C++ paper modes disagree with the oracle')
        return 1
    if skipped:
        print('SKIP: recordings not found (the simulator cases passed): ' + ', '.join(skipped))
        return 77
    print(f'oracle: every sample of every case agrees within {TOL:g} rad, flags identical')
    return 0


if __name__ == '__main__':
    sys.exit(main())
