#!/usr/bin/env python3
"""Filter cost per sample: every handtrack mode vs VQF's C++ batch update, same samples, same run.

Usage: filter_speed.py [DATASET.csv] (default: the first BROAD trial in ../shared/data/broad)
Prints a Markdown table and the ratio of each mode to VQF 9D.
"""
import json, os, subprocess, sys, time
import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, '..', 'shared', 'data', 'broad',
                                                          '01_undisturbed_slow_rotation_A.csv')
if not os.path.exists(data):
    print(f'filter_speed: SKIP: dataset {data} not found (../shared/data absent)')
    sys.exit(0)
build = os.environ.get('HT_BUILD_DIR', os.path.join(root, 'build', 'release'))
out = subprocess.run([os.path.join(build, 'bin', 'filter_speed'), data, '7'], check=True,
                     capture_output=True, text=True).stdout
modes = [json.loads(l) for l in out.splitlines() if l.strip()]

from vqf import VQF
d = np.genfromtxt(data, delimiter=',', names=True)
if 'gyr_x' in d.dtype.names:
    gyr = np.ascontiguousarray(np.column_stack([d['gyr_x'], d['gyr_y'], d['gyr_z']]))
    acc = np.ascontiguousarray(np.column_stack([d['acc_x'], d['acc_y'], d['acc_z']]))
    mag = np.ascontiguousarray(np.column_stack([d['mag_x'], d['mag_y'], d['mag_z']]))
    ts = float(d['t'][1] - d['t'][0])
else:
    gyr = np.ascontiguousarray(np.column_stack([-d['gyro_x'], -d['gyro_y'], d['gyro_z']]))
    acc = np.ascontiguousarray(np.column_stack([d['acc_x'], d['acc_y'], -d['acc_z']]) * 9.80665)
    mag = np.ascontiguousarray(np.column_stack([d['mag_x'], d['mag_y'], -d['mag_z']]) * 100)
    ts = 1 / 120
n = len(gyr)
peers = {}
for name, use_mag in (('vqf-9d', True), ('vqf-6d', False)):
    best = 1e30
    for _ in range(7):
        v = VQF(ts)
        t0 = time.perf_counter_ns()
        v.updateBatch(gyr, acc, mag) if use_mag else v.updateBatch(gyr, acc)
        best = min(best, (time.perf_counter_ns() - t0) / n)
    peers[name] = best
ref = peers['vqf-9d']
print(f'Filter cost per sample on {os.path.basename(data)} ({n} samples), best of 7 runs\n')
print('| filter | ns/sample | ratio to VQF 9D |')
print('|---|---:|---:|')
for m in modes:
    print(f"| handtrack {m['mode']} | {m['ns_per_sample']:.0f} | {m['ns_per_sample'] / ref:.2f} |")
for k, v in peers.items():
    print(f'| {k} (C++ updateBatch) | {v:.0f} | {v / ref:.2f} |')
gmv = next(m for m in modes if m['mode'] == 'gmv')['ns_per_sample']
print(f"\npaper mode (gmv) / VQF 9D = {gmv / ref:.2f} (target <= 0.5)")
