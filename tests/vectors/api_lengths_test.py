#!/usr/bin/env python3
"""The protocol library's command table and the emulator's parser against Yost's own API's table.

usage: api_lengths_test.py PROBE CACHE_DIR
PROBE: the build's yost_emu_probe (tests/yost_emu_probe.c). The API (PyPI threespace 2.0.2.3) is
installed into CACHE_DIR by yost_api.py; skips (exit 77) when PyPI is unreachable.

For every command of the API's USB sensor, wireless sensor and dongle classes (its command_dict:
byte, reply length, parameter length):
  - yost_proto's table (ht_yost_cmd_info) has it, with the API's parameter and reply lengths
    (0x54, whose reply the API sizes from the slots at run time: "varies", -1), and marks it for
    the classes the API has it in;
  - the emulator (a USB unit) reads exactly the API's parameter bytes: a command with that many
    parameters, then a serial-number request, gets one reply echoing the command and one echoing
    0xED, nothing else; the reply is the API's reply length on success, 0 with the failure byte;
    with F7 the same number of data bytes, none on failure. A USB command succeeds (those refused
    with these parameters, all 0xF9/0xED bytes, are listed), a wireless- or dongle-only one fails.
"""
import os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import yost_api  # noqa: E402

probe, cache = sys.argv[1], sys.argv[2]
try:
    site = yost_api.install(cache, pyserial=True)
except yost_api.Unreachable as e:
    yost_api.skip(e)
sys.path.insert(0, site)
import warnings  # noqa: E402
warnings.simplefilter('ignore', SyntaxWarning)
import threespace.threespace_api as ts  # noqa: E402

ON = {'USB': 1, 'WL': 2, 'DNG': 4}
classes = {'USB': ts.TSUSBSensor, 'WL': ts.TSWLSensor, 'DNG': ts.TSDongle}
api = {}  # byte -> {class: (name, out_len, in_len)}
base = set(ts._TSSensor.command_dict)
for cls, k in classes.items():
    for name, v in k.command_dict.items():
        if name == 'null':
            continue
        # the wireless class shares the base sensor commands: those are "USB" (every sensor's)
        c = 'USB' if cls == 'WL' and name in base else cls
        api.setdefault(v[0], {})[c] = (name, v[1], v[3])

lines = ''.join(f'{b:02X} {max(e[2] for e in cs.values())}\n' for b, cs in sorted(api.items()))
out = subprocess.run([probe], input=lines, capture_output=True, text=True, check=True).stdout.splitlines()
fails, refused, n = [], [], 0
for line, (b, cs) in zip(out, sorted(api.items())):
    table, f9, f7 = [x.strip() for x in line.split('|')]
    _, _, tp, tr, tu = table.split()
    names = '/'.join(sorted({e[0] for e in cs.values()}))
    outs = {e[1] for e in cs.values()}
    ins = {e[2] for e in cs.values()}
    if len(outs) != 1 or len(ins) != 1:
        fails.append(f'0x{b:02X} {names}: the API\'s classes disagree on its lengths {cs}')
        continue
    out_len, in_len = outs.pop(), ins.pop()
    n += 1
    if tp == '-':
        fails.append(f'0x{b:02X} {names}: not in yost_proto\'s table')
        continue
    want_reply = -1 if b == 0x54 else out_len
    if int(tp) != in_len or int(tr) != want_reply:
        fails.append(f'0x{b:02X} {names}: yost_proto says {tp} parameter / {tr} reply bytes, the API {in_len} / {want_reply}')
    units = int(tu)
    for c in cs:
        if not units & ON[c]:
            fails.append(f'0x{b:02X} {names}: yost_proto does not mark it for {c}')
    # the emulator
    frames = [] if f9.split(':', 1)[1].strip() == 'none' else [x.split(':') for x in f9.split(':', 1)[1].split(',')]
    frames = [(int(e, 16), int(s), int(ln)) for e, s, ln in frames]
    usb = 'USB' in cs
    if b == 0xE2:  # the software reset: no answer, as the real unit's (it re-enumerates)
        ok_shape = len(frames) == 1 and frames[0][0] == 0xED
    else:
        ok_shape = len(frames) == 2 and frames[0][0] == b and frames[1][0] == 0xED and frames[1][1] == 0
    if not ok_shape:
        fails.append(f'0x{b:02X} {names}: the emulator does not read {in_len} parameter bytes: replies {frames}')
        continue
    if b == 0xE2:
        continue
    echo, status, length = frames[0]
    f7n = int(f7.split(':')[1])
    if status == 0:
        want = out_len if b != 0x54 else length
        if length != want or f7n != want:
            fails.append(f'0x{b:02X} {names}: success with {length} (F9) / {f7n} (F7) bytes, the API reads {want}')
        if not usb:
            fails.append(f'0x{b:02X} {names}: a USB unit answers a {"/".join(cs)}-only command')
    else:
        if length != 0 or f7n != 0:
            fails.append(f'0x{b:02X} {names}: failure with data ({length} / {f7n} bytes)')
        if usb:
            refused.append(f'0x{b:02X} {names}')

for r in refused:
    print(f'refused with all-0xF9/0xED parameters (a value the unit rejects): {r}')
for f in fails:
    print(f'FAIL: {f}')
print(f'{n} commands of the API\'s USB, wireless and dongle classes checked; {len(fails)} failed')
if fails:
    sys.exit(1)
usb_n = sum(1 for cs in api.values() if 'USB' in cs)
if usb_n != 133:
    print(f'FAIL: the API\'s USB class has {usb_n} commands, expected 133')
    sys.exit(1)
print('PASS')
