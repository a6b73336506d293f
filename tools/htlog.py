"""Reading session logs in the Python tools: a log of any bytes never ends in a traceback.

events(path) yields (channel, message) for the channels asked for, decoded with their types;
an event that does not decode is counted (bad[channel]) and skipped, and said once at the end
by report_bad(prog, bad)."""
import sys

import lcm


def events(path, types, bad):
    """types: {channel prefix: lcm type}; bad: a dict that counts undecodable events per channel."""
    for ev in lcm.EventLog(path, 'r'):
        for prefix, t in types.items():
            if ev.channel.startswith(prefix):
                try:
                    m = t.decode(ev.data)
                except Exception:  # lcm-gen's Python decoders raise ValueError, struct.error, ...
                    bad[ev.channel] = bad.get(ev.channel, 0) + 1
                    break
                yield ev.channel, m
                break


def report_bad(prog, bad):
    if bad:
        n = sum(bad.values())
        chans = ', '.join(f'{c} {k}' for c, k in sorted(bad.items()))
        print(f'{prog}: warning: {n} event(s) did not decode and were skipped ({chans})', file=sys.stderr)
