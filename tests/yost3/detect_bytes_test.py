#!/usr/bin/env python3
"""Generation detection, byte by byte: every byte ht-yost-driver (--protocol auto) writes to a 2.x
and to a 3.x emulator (their --rx-log) until it streams, parsed with each generation's framing.

usage: detect_bytes_test.py GENERATION PORT [EMULATOR-OPTION...]     (GENERATION: 2 or 3)
HT_BIN = the build's bin directory; PYTHONPATH holds the generated ht types.

3.x: the driver detected 3.x; what it sent is F7 56 56 (stop, the same in both generations), the
probe line, then only 3.x frames (settings reads FC, writes FD, F7/F9 commands of the 3.x table):
every byte is accounted for, and no F7/F9 frame carries a 2.x command that means something else or
has another length in 3.x (0xDD set header = setGpsData, 0x5F, 0xEE, 0x50, 0x52, 0x61, 0x74, ...):
the only commands are stop (56) and start (55). With --ascii-noise the 3.x emulator sends one 0x00
before its answer to the probe: the answer must still be read as 3.x, and the 2.x firmware get
F7 DF DF must not be sent (a stray byte kept in the line made it "no answer": review s10, finding 7). 2.x: the driver detected 2.x; before its first
2.x set-command it sent nothing but the stops, the probe line (no 2.x start byte in it: ignored)
and the 2.x firmware get F7 DF DF.
"""
import os, re, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'pty'))
from harness import BIN, Bus, Proc, check, fail, wait_file  # noqa: E402
from ht import driver_status_t  # noqa: E402

gen, port, emu_extra = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3:]
url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix=f'ht-detect{gen}-')
link, rx_log = os.path.join(tmp, 'tty'), os.path.join(tmp, 'rx.bin')
STOP, PROBE = bytes([0xF7, 0x56, 0x56]), b'UUU?UUU\n'

bus = Bus(url, {'DRIVER_STATUS_HAND': driver_status_t})
emu = Proc([os.path.join(BIN, 'ht-yost-emulator'), '--protocol', str(gen), '--link', link, '--no-truth',
            '--rx-log', rx_log, *emu_extra], env=env)
if not wait_file(link, 10):
    fail('the emulator did not create its pty link')
drv = Proc([os.path.join(BIN, 'ht-yost-driver'), '--port', link, '--sensor', 'HAND', '--rate', '200'], env=env)
m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.state == driver_status_t.STATE_STREAMING, 20)
if gen == 3 and m is None:  # what it sent, before saying it did not stream
    drv.stop()
    emu.stop()
    rx = open(rx_log, 'rb').read()
    check(bytes([0xF7, 0xDF, 0xDF]) not in rx, 'no 2.x firmware get F7 DF DF sent to the 3.x sensor' +
          ('' if bytes([0xF7, 0xDF, 0xDF]) not in rx else f' (sent: {rx.hex(" ")}; the driver said:\n'
                                                          + drv.output()[-600:] + ')'))
check(m is not None, 'the driver streams' + ('' if m is not None else '; its output:\n' + drv.output()[-1500:]))
check(m.protocol == gen, f'DRIVER_STATUS reports protocol {m.protocol}')
time.sleep(0.3)
check(drv.stop() == 0, 'the driver exits 0')
emu.stop()
rx = open(rx_log, 'rb').read()
print(f'{len(rx)} bytes from the driver: {rx[:48].hex(" ")} ...')

# the stops, then the probe: the same for both generations
i = 0
n_stops = 0
while rx.startswith(STOP, i):
    i += 3
    n_stops += 1
check(n_stops >= 1 and rx.startswith(PROBE, i), f'first {n_stops} x F7 56 56, then the probe line')
i += len(PROBE)

if gen == 3:
    # the 3.x table's parameter sizes: Yost's own table, from the generated vectors (y3v_cmd_table)
    vec = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'vectors', 'yost3_vectors.h')
    table = {int(m.group(1)): int(m.group(2))
             for m in re.finditer(r'^\s*\{(\d+), (-?\d+), (-?\d+), ([01]), "\w+"\},$', open(vec).read(), re.M)}
    check(len(table) > 100, f'{len(table)} commands in the 3.x table')
    cmds, settings = [], 0
    while i < len(rx):
        b = rx[i]
        if b in (0xF7, 0xF9):
            c = rx[i + 1]
            if c not in table or table[c] < 0:
                fail(f'offset {i}: F7/F9 frame with command {c:#04x}, not a fixed-length 3.x command')
            n = 2 + table[c] + 1
            if sum(rx[i + 1:i + n - 1]) % 256 != rx[i + n - 1]:
                fail(f'offset {i}: a command with a bad checksum')
            cmds.append(c)
            i += n
        elif b in (0xFC, 0xFA):
            j = rx.index(0, i)
            i = j + 2
            settings += 1
        elif b in (0xFD, 0xFB):  # key 00 value ... 00 chk: the values are typed; find the end by the checksum
            for j in range(i + 2, len(rx)):
                if rx[j - 1] == 0 and sum(rx[i + 1:j]) % 256 == rx[j]:
                    break
            else:
                fail(f'offset {i}: an unterminated settings write')
            i = j + 1
            settings += 1
        else:
            fail(f'offset {i}: byte {b:#04x} starts no 3.x frame')
    check(bytes([0xF7, 0xDF, 0xDF]) not in rx, 'no 2.x firmware get F7 DF DF sent')
    check(set(cmds) <= {0x56, 0x55}, f'3.x commands sent: {sorted(set(cmds))} (stop, start only)')
    for bad in (0xDD, 0x5F, 0xEE, 0x50, 0x52, 0x61, 0x74, 0xDF, 0xE6, 0xED):
        check(bad not in cmds, f'no 2.x command {bad:#04x} in an F7/F9 frame')
    check(settings >= 3, f'{settings} settings frames (read, write, read back)')
else:
    check(rx.startswith(bytes([0xF7, 0xDF, 0xDF]), i), 'then the 2.x firmware get F7 DF DF (and nothing else)')
    i += 3
    first_set = rx.find(bytes([0xF7, 0xDD]), i)
    check(first_set >= 0, 'the 2.x set header follows, once the generation is known')
    rest = rx[i:first_set]
    check(all(rest[k:k + 3] == STOP for k in range(0, len(rest), 3)), 'before it only stops')
print(f'detect_bytes {gen}: passed')
