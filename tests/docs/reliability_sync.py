#!/usr/bin/env python3
"""The README's reliability promises are the promise column of docs/reliability.md, word for word and
in the same order (a promise changed in one place and not the other is a failure)."""
import os, re, sys

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def table_promises(text):
    out = []
    for line in text.splitlines():
        if not line.startswith('| ') or line.startswith('| fault') or line.startswith('|---'):
            continue
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if len(cells) < 6:
            sys.exit(f'reliability_sync: a row of docs/reliability.md has {len(cells)} cells, not 6: {line[:80]}')
        if cells[1] in ('', '—'):
            sys.exit(f'reliability_sync: a row of docs/reliability.md has no promise: {cells[0]}')
        out.append(cells[1])
    return out


def readme_promises(text):
    m = re.search(r'^## Reliability\n(.*?)(?=^## )', text, re.S | re.M)
    if not m:
        sys.exit('reliability_sync: README.md has no "## Reliability" section')
    return [l[2:].strip() for l in m.group(1).splitlines() if l.startswith('- ')]


table = table_promises(open(os.path.join(root, 'docs', 'reliability.md')).read())
readme = readme_promises(open(os.path.join(root, 'README.md')).read())
if not table:
    sys.exit('reliability_sync: no rows in docs/reliability.md')
bad = 0
for i in range(max(len(table), len(readme))):
    a = table[i] if i < len(table) else '(none)'
    b = readme[i] if i < len(readme) else '(none)'
    if a != b:
        print(f'differs at promise {i + 1}:\n  docs/reliability.md: {a}\n  README.md:           {b}')
        bad += 1
if bad:
    sys.exit(f'reliability_sync: {bad} promise(s) differ')
print(f'reliability_sync: the README\'s {len(readme)} promises are docs/reliability.md\'s, word for word')
