"""Reading session logs in the Python tools: a log of any bytes never ends in a traceback.

The LCM log format is read here, in Python, not by liblcm's EventLog: liblcm's reader ends the
iteration at the first damaged header (a prefix of the log is then used as if it were the whole),
raises UnicodeDecodeError on a channel name that is not UTF-8, and allocates whatever length a
header says. Here every event header is checked (the magic, 0 < channel length < 1000 as liblcm
writes them, the data inside the file); a damaged stretch is skipped up to the next event's magic
and counted, a truncated last event is counted, and an event whose channel is not UTF-8 (none of
handtrack's) is counted and skipped.

    log = htlog.Log(path)                  # OSError if the file cannot be opened
    for ts_us, channel, data in log.raw(): ...         # every readable event, in the file's order
    for channel, msg in log.events(types): ...         # {channel prefix: lcm type}: decoded
    log.report(prog)                       # says on stderr what was skipped, once

`log.bad` counts undecodable events per channel; `log.damage` the rest (bytes skipped at damaged
headers, their number, a truncated tail, non-UTF-8 channels)."""
import errno
import mmap
import os
import stat
import struct
import sys

MAGIC = 0xEDA1DA01
_MAGIC_BYTES = struct.pack('>I', MAGIC)
_HEAD = struct.Struct('>Iqqii')  # magic, event number, timestamp (us), channel length, data length
MAX_CHANNEL_LEN = 1000           # liblcm's bound when it reads a log


class Log:
    def __init__(self, path):
        self.path = path
        self.bad = {}
        self.damage = {'damaged_headers': 0, 'skipped_bytes': 0, 'truncated_bytes': 0, 'non_utf8_channels': 0}
        self.n_events = 0
        st = os.stat(path)  # raises OSError (no such file, no permission)
        if stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), path)
        if not stat.S_ISREG(st.st_mode):  # a FIFO would block the open, a device has no end
            raise OSError(errno.EINVAL, 'not a regular file', path)
        with open(path, 'rb') as f:
            f.seek(0, 2)
            self._size = f.tell()
            self._buf = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) if self._size else b''

    def raw(self):
        """(timestamp_us, channel, data) of every readable event, in the file's order."""
        buf, n, pos = self._buf, self._size, 0
        d = self.damage
        while pos < n:
            if n - pos < _HEAD.size:
                if buf[pos:pos + min(4, n - pos)] == _MAGIC_BYTES[:min(4, n - pos)] and buf.find(_MAGIC_BYTES, pos + 1) < 0:
                    d['truncated_bytes'] += n - pos  # a header cut short at the end
                    break
            else:
                magic, _, ts, clen, dlen = _HEAD.unpack_from(buf, pos)
                end = pos + _HEAD.size + clen + dlen
                if magic == MAGIC and 0 < clen < MAX_CHANNEL_LEN and dlen >= 0:
                    # the event must end where the next one starts (or at the end of the file): a
                    # damaged length would otherwise swallow the events after it; a magic inside the
                    # event's span says the length is wrong (one after it: the next header is damaged)
                    if end <= n and (end == n or buf[end:end + 4] == _MAGIC_BYTES
                                     or not 0 <= buf.find(_MAGIC_BYTES, pos + 1, end) < end):
                        c0 = pos + _HEAD.size
                        ch, data = bytes(buf[c0:c0 + clen]), bytes(buf[c0 + clen:end])
                        pos = end
                        try:
                            ch = ch.decode('utf-8')
                        except UnicodeDecodeError:
                            d['non_utf8_channels'] += 1
                            continue
                        self.n_events += 1
                        yield ts, ch, data
                        continue
                    if buf.find(_MAGIC_BYTES, pos + 1) < 0:
                        d['truncated_bytes'] += n - pos  # the last event, cut short
                        break
            # a damaged header: skip to the next event's magic
            nxt = buf.find(_MAGIC_BYTES, pos + 1)
            if nxt < 0:
                nxt = n
            d['damaged_headers'] += 1
            d['skipped_bytes'] += nxt - pos
            pos = nxt

    def events(self, types):
        """(channel, message) for the channels whose prefix is in types {prefix: lcm type}; an event
        that does not decode is counted (self.bad[channel]) and skipped."""
        for _, ch, data in self.raw():
            for prefix, t in types.items():
                if ch.startswith(prefix):
                    try:
                        m = t.decode(data)
                    except Exception:  # lcm-gen's Python decoders raise ValueError, struct.error, ...
                        self.bad[ch] = self.bad.get(ch, 0) + 1
                        break
                    yield ch, m
                    break

    def damage_text(self):
        """What was skipped, in words ('' if nothing)."""
        d, parts = self.damage, []
        if d['damaged_headers']:
            parts.append(f"{d['skipped_bytes']} byte(s) skipped at {d['damaged_headers']} damaged place(s)")
        if d['truncated_bytes']:
            parts.append(f"a truncated last event ({d['truncated_bytes']} byte(s))")
        if d['non_utf8_channels']:
            parts.append(f"{d['non_utf8_channels']} event(s) with a channel name that is not UTF-8")
        return '; '.join(parts)

    def report(self, prog):
        if self.bad:
            k = sum(self.bad.values())
            chans = ', '.join(f'{c} {v}' for c, v in sorted(self.bad.items()))
            print(f'{prog}: warning: {k} event(s) did not decode and were skipped ({chans})', file=sys.stderr)
        text = self.damage_text()
        if text:
            print(f'{prog}: warning: {self.path}: damaged log: {text}; {self.n_events} event(s) read', file=sys.stderr)


def open_or_exit(prog, path):
    """A Log, or exit 1 with the reason (no such file, a directory, ...)."""
    try:
        return Log(path)
    except OSError as e:
        sys.exit(f'{prog}: {path}: {e.strerror or e}')
    except ValueError as e:  # mmap of something that is not a regular file
        sys.exit(f'{prog}: {path}: {e}')
