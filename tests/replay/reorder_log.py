#!/usr/bin/env python3
"""Rewrite an LCM log with its events in another order, as a multicast bus may deliver them.

usage: reorder_log.py merge A.lcm B.lcm OUT.lcm
           the events of both, by time stamp (A's first at equal stamps): a causally ordered session
       reorder_log.py permute IN.lcm OUT.lcm [--seed N] [--window W] [--any-order] [--drop-last CH:N] [--drop-every CH:N]
           every ORIENT_* / FILTER_DIAG_* event moved before the IMU_* sample it answers (same sensor
           and seq), then the channels interleaved at random within windows of W events (each channel
           keeps its own order: one sender's datagrams reach a socket in order; --any-order shuffles
           the windows freely, as two senders on one channel or merged logs could); every event keeps
           its time stamp, so they go backwards. --drop-last drops the last N events of channel CH,
           --drop-every every N-th one.
"""
import argparse, random, sys

import lcm
from ht import filter_diag_t, imu_t, orient_t


def read(path):
    return [(ev.timestamp, ev.channel, ev.data) for ev in lcm.EventLog(path, 'r')]


def write(path, events):
    out = lcm.EventLog(path, 'w', overwrite=True)
    for ts, ch, data in events:
        out.write_event(ts, ch, data)
    out.close()


def key(ch, data):
    """(sensor, seq) of a sample or of an answer to one, else None."""
    for prefix, t in (('IMU_', imu_t), ('ORIENT_', orient_t), ('FILTER_DIAG_', filter_diag_t)):
        if ch.startswith(prefix):
            m = t.decode(data)
            return m.sensor, m.seq
    return None


def chan_count(spec):
    ch, _, n = spec.rpartition(':')
    return ch, int(n)


def permute(events, rng, window, any_order, drop_last, drop_every):
    answers, rest = {}, []
    for ev in events:
        if ev[1].startswith(('ORIENT_', 'FILTER_DIAG_')):
            answers.setdefault(key(ev[1], ev[2]), []).append(ev)
        else:
            rest.append(ev)
    moved = []
    for ev in rest:
        if ev[1].startswith('IMU_'):
            moved += answers.pop(key(ev[1], ev[2]), [])
        moved.append(ev)
    for lst in answers.values():  # answers to no sample in the log: kept, at the end
        moved += lst
    out = []
    for i in range(0, len(moved), window):
        win = moved[i:i + window]
        if any_order:
            rng.shuffle(win)
            out += win
            continue
        per_chan = {}
        for ev in win:
            per_chan.setdefault(ev[1], []).append(ev)
        order = [ev[1] for ev in win]
        rng.shuffle(order)
        pos = {ch: 0 for ch in per_chan}
        for ch in order:
            out.append(per_chan[ch][pos[ch]])
            pos[ch] += 1
    for spec in drop_last:
        ch, n = chan_count(spec)
        idx = [i for i, ev in enumerate(out) if ev[1] == ch][-n:] if n else []
        out = [ev for i, ev in enumerate(out) if i not in set(idx)]
    for spec in drop_every:
        ch, n = chan_count(spec)
        k, kept = 0, []
        for ev in out:
            if ev[1] == ch:
                k += 1
                if k % n == 0:
                    continue
            kept.append(ev)
        out = kept
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest='cmd', required=True)
    m = sub.add_parser('merge')
    m.add_argument('a'); m.add_argument('b'); m.add_argument('out')
    p = sub.add_parser('permute')
    p.add_argument('inp'); p.add_argument('out')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--window', type=int, default=64)
    p.add_argument('--any-order', action='store_true')
    p.add_argument('--drop-last', action='append', default=[])
    p.add_argument('--drop-every', action='append', default=[])
    a = ap.parse_args()
    if a.cmd == 'merge':
        evs = [(ts, r, i, ch, d) for r, path in enumerate((a.a, a.b)) for i, (ts, ch, d) in enumerate(read(path))]
        evs.sort(key=lambda e: e[:3])
        write(a.out, [(ts, ch, d) for ts, _, _, ch, d in evs])
    else:
        if a.window < 1:
            sys.exit('reorder_log: --window must be >= 1')
        write(a.out, permute(read(a.inp), random.Random(a.seed), a.window, a.any_order, a.drop_last, a.drop_every))


if __name__ == '__main__':
    main()
