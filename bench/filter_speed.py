#!/usr/bin/env python3
"""Filter cost per sample: every handtrack mode vs VQF's C++ batch update, same samples, same run.

Usage: filter_speed.py [DATASET.csv ...]
(default: the first BROAD trial and the three FIUMARGDB recordings in ../shared/data)

The machine's speed drifts (a shared VM: +-30 % between runs), so each dataset is timed in
ROUNDS rounds, each round running handtrack (every mode, best of 7) and then VQF (best of 7)
back to back; the best of each over the rounds is reported. Prints a Markdown table per
dataset and the ratio of each mode to VQF 9D.
"""
import json, os, subprocess, sys, time
import numpy as np

ROUNDS = int(os.environ.get('HT_SPEED_ROUNDS', '3'))
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
shared = os.path.join(root, '..', 'shared', 'data')
datasets = sys.argv[1:] or [os.path.join(shared, 'broad', '01_undisturbed_slow_rotation_A.csv')] + \
    [os.path.join(shared, 'fiumargdb', f'rec{i}.csv') for i in (11, 12, 13)]
present = [d for d in datasets if os.path.exists(d)]
for d in datasets:
    if d not in present:
        print(f'filter_speed: SKIP {d}: not found (../shared/data absent?)')
if not present:
    sys.exit(0)
build = os.environ.get('HT_BUILD_DIR', os.path.join(root, 'build', 'release'))

from vqf import VQF
from accuracy import broad_imu, fiumargdb_imu  # the datasets' columns and conventions, in one place


def load(data):
    d = np.genfromtxt(data, delimiter=',', names=True)
    if 'gyr_x' in d.dtype.names:  # BROAD
        imu, ts = broad_imu(d), float(np.median(np.diff(d['t'])))
    else:  # FIUMARGDB, 120 Hz
        imu, ts = fiumargdb_imu(d), 1 / 120
    return [np.ascontiguousarray(a) for a in imu] + [ts]


def time_vqf(gyr, acc, mag, ts, use_mag):
    best = 1e30
    for _ in range(7):
        v = VQF(ts)
        t0 = time.perf_counter_ns()
        v.updateBatch(gyr, acc, mag) if use_mag else v.updateBatch(gyr, acc)
        best = min(best, (time.perf_counter_ns() - t0) / len(gyr))
    return best


worst = 0.0
for data in present:
    gyr, acc, mag, ts = load(data)
    n = len(gyr)
    ours, peers = {}, {}
    for _ in range(ROUNDS):
        out = subprocess.run([os.path.join(build, 'bin', 'filter_speed'), data, '7'], check=True,
                             capture_output=True, text=True).stdout
        for m in (json.loads(l) for l in out.splitlines() if l.strip()):
            ours[m['mode']] = min(ours.get(m['mode'], 1e30), m['ns_per_sample'])
        for name, use_mag in (('vqf-9d', True), ('vqf-6d', False)):
            peers[name] = min(peers.get(name, 1e30), time_vqf(gyr, acc, mag, ts, use_mag))
    ref = peers['vqf-9d']
    print(f'\nFilter cost per sample on {os.path.basename(data)} ({n} samples), best of {ROUNDS}x7 runs\n')
    print('| filter | ns/sample | ratio to VQF 9D |')
    print('|---|---:|---:|')
    for mode, ns in ours.items():
        print(f'| handtrack {mode} | {ns:.0f} | {ns / ref:.2f} |')
    for k, v in peers.items():
        print(f'| {k} (C++ updateBatch) | {v:.0f} | {v / ref:.2f} |')
    ratio = ours['gmv'] / ref
    worst = max(worst, ratio)
    print(f'\npaper mode (gmv) / VQF 9D on {os.path.basename(data)} = {ratio:.2f} (target <= 0.5)')
print(f'\nworst paper mode (gmv) / VQF 9D over {len(present)} recordings = {worst:.2f} (target <= 0.5)')
