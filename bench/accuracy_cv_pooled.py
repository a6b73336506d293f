#!/usr/bin/env python3
"""Pooled cross-validation over finished accuracy runs, one parameter point per run.

usage: bench/accuracy_cv_pooled.py NAME=DIR[+DIR...] ...   (the first point is the reference)

Each DIR is the --out of a `bench/accuracy.py --modes robust --no-peers [--param KEY=VALUE ...]` run (its
accuracy.json); DIR+DIR joins runs of different datasets (--only) of one point. Printed: each point's mean per
dataset; per dataset, 3-fold by recording (recording i of the sorted names in fold i mod 3, the point best on
the other folds scored on the held-out fold); pooled, one point for every dataset, folds stratified by dataset,
chosen on the training folds by the mean over datasets of its error relative to the first point's; and leave
one dataset out (chosen the same way on the others). docs/accuracy.md reports the mag_new_s choice with it.
"""
import json, os, sys
import numpy as np
if len(sys.argv) < 3 or any('=' not in a for a in sys.argv[1:]):
    sys.exit(__doc__.split('\n\n')[1])
pts = [a.split('=', 1) for a in sys.argv[1:]]
E = {}
for name, d in pts:
    j = {}
    for dd in d.split('+'):
        try:
            with open(os.path.join(dd, 'accuracy.json')) as fh:
                j.update({k: v for k, v in json.load(fh).items() if k in ('broad', 'fiumargdb', 'inria')})
        except (OSError, ValueError) as e:
            sys.exit(f'accuracy_cv_pooled: error: {dd}: {e}')
    for ds in ('broad', 'fiumargdb', 'inria'):
        key = 'all' if ds == 'fiumargdb' else 'total'
        try:
            E.setdefault(ds, {})[name] = {r: v['rmse']['robust'][key] for r, v in j[ds].items()}
        except (KeyError, TypeError, AttributeError) as e:
            sys.exit(f'accuracy_cv_pooled: error: {d}: no robust {key} for {ds} ({e!r}): run accuracy.py on every dataset')
names = [p[0] for p in pts]
K = 3
def folds(ds):
    recs = sorted(E[ds][names[0]])
    return [[r for i, r in enumerate(recs) if i % K == f] for f in range(K)]
print('| dataset | ' + ' | '.join(names) + ' | 3-fold CV (chosen per fold) |')
print('|---|' + '---:|' * len(names) + '---|')
for ds in E:
    fs = folds(ds); held = []; ch = []
    for f in range(K):
        train = [r for g in range(K) if g != f for r in fs[g]]
        best = min(names, key=lambda n: (np.mean([E[ds][n][r] for r in train]), names.index(n)))
        ch.append(best); held += [E[ds][best][r] for r in fs[f]]
    print(f'| {ds} | ' + ' | '.join(f'{np.mean(list(E[ds][n].values())):.2f}' for n in names) + f' | {np.mean(held):.2f} ({", ".join(ch)}) |')
# pooled, stratified
def score(n, sel):  # mean over datasets of the error ratio to the first point
    return np.mean([np.mean([E[ds][n][r] for r in sel[ds]]) / np.mean([E[ds][names[0]][r] for r in sel[ds]]) for ds in sel])
F = {ds: folds(ds) for ds in E}
out = {ds: [] for ds in E}; ch = []
for f in range(K):
    train = {ds: [r for g in range(K) if g != f for r in F[ds][g]] for ds in E}
    best = min(names, key=lambda n: (score(n, train), names.index(n)))
    ch.append(best)
    for ds in E:
        out[ds] += [E[ds][best][r] for r in F[ds][f]]
print('pooled stratified 3-fold: chosen', ch, '; held-out means', {ds: round(float(np.mean(v)), 2) for ds, v in out.items()})
for hold in E:
    train = {ds: list(E[ds][names[0]]) for ds in E if ds != hold}
    best = min(names, key=lambda n: (score(n, train), names.index(n)))
    print(f'leave {hold} out: chosen {best}; {hold} scores {np.mean(list(E[hold][best].values())):.2f} '
          f'(first point {np.mean(list(E[hold][names[0]].values())):.2f})')
