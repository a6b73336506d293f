#!/usr/bin/env python3
"""Framing and counting faults of the Yost drivers (review s10, findings 3, 4, 8, 9): the real driver
against the emulator on a pty, over real LCM.

usage: framing_test.py CASE PORT
  stray         2.x: a 0x00 before the GET_HEADER reply: configured at once (no timeout, no reconnect)
  stray_dongle  the dongle: a 0x00 before every 0xD0 (wireless table) reply: the same
  wrap          2.x: the sensor clock wraps (2^32 us), then the stream stalls: device time increases across
  wrap_dongle   a wireless sensor's clock wraps, then it is out of range: the same
  jump          2.x: one real clock jump and one packet with a failure status, on a clean line: each
                counted as one rejection, no resync, no byte dropped
  jump3         3.x: the same
  ts63          3.x: one packet whose u64 time stamp is >= 2^63 (checksum valid): counted (time order)
  jump_dongle   the dongle: a real clock jump of every sensor and one failure status: the same as jump
HT_BIN = the build's bin directory; PYTHONPATH holds the generated ht types.
"""
import os, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import BIN, Bus, check, fail, read_json, wait_file
from harness import Proc as _HarnessProc
from ht import driver_status_t, imu_t

case, port = sys.argv[1], int(sys.argv[2])
url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix=f'ht-framing-{case}-')
link = os.path.join(tmp, 'ttyYOST')
stats = os.path.join(tmp, 'emu.json')
RATE = 200.0
STREAMING, DISCONNECTED = driver_status_t.STATE_STREAMING, driver_status_t.STATE_DISCONNECTED
WL = ['HAND', 'INDEX']
_procs = []


def Proc(*a, **k):  # noqa: N802 (the harness's, remembered: stopped at the end, also when a check fails)
    p = _HarnessProc(*a, **k)
    _procs.append(p)
    return p


def emulator(*extra, proto=2, dongle=0):
    args = [os.path.join(BIN, 'ht-yost-emulator'), '--link', link, '--stats-file', stats, '--seed', '3',
            '--protocol', str(proto), '--no-truth']
    args += ['--dongle', str(dongle), '--sensor', ','.join(WL[:dongle])] if dongle else ['--sensor', 'HAND']
    e = Proc(args + list(extra), env=env)
    if not wait_file(link):
        fail('emulator did not create its pty link')
    return e


def driver(*extra, dongle=0):
    sel = ['--dongle', ','.join(f'{nm}={i}' for i, nm in enumerate(WL[:dongle]))] if dongle else ['--sensor', 'HAND']
    return Proc([os.path.join(BIN, 'ht-yost-driver'), '--port', link, *sel, '--rate', str(RATE), *extra], env=env)


def statuses(name='HAND'):
    return [m for _, m in bus.get('DRIVER_STATUS_' + name)]


def imus(name='HAND'):
    return [m for _, m in bus.get('IMU_' + name)]


def wait_until(pred, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return
        time.sleep(0.05)
    fail(f'{what}: not within {timeout} s')


def stop_both(emu, drv):
    rc = drv.stop()
    check(rc == 0, 'driver exits 0 on SIGTERM' + ('' if rc == 0 else f' (exit {rc}: '
                                                 + ' | '.join(drv.output().splitlines()[-6:]) + ')'))
    end = time.monotonic() + 4.0  # the emulator rewrites its stats once a second
    s = read_json(stats)
    while s['streaming'] and time.monotonic() < end:
        time.sleep(0.1)
        s = read_json(stats)
    emu.stop()
    time.sleep(0.2)
    return read_json(stats)


def final(name='HAND'):
    """the status the driver sends once stopped"""
    st = [m for m in statuses(name) if m.state == driver_status_t.STATE_STOPPED]
    if not st:
        fail(f'{name}: no STOPPED status')
    return st[-1]


def increasing(ms):
    return all(b.device_utime > a.device_utime for a, b in zip(ms, ms[1:]))


bus = Bus(url, {'IMU_.*': imu_t, 'DRIVER_STATUS_.*': driver_status_t})
try:
    if case in ('stray', 'stray_dongle'):
        # one byte before a reply: the header decoded at it takes the reply's checksum for its length; without the
        # bound on a reply's length the framer waited for that many bytes and the transaction timed out (no --wait:
        # exit 2 "configuring: timeout"; with it: a reconnect)
        dongle = 4 if case == 'stray_dongle' else 0
        if dongle:
            WL[:] = ['HAND', 'INDEX', 'MIDDLE', 'THUMB']
        names = WL[:dongle] if dongle else ['HAND']
        cmd = '0xD0' if dongle else '0xDE'  # the 15 wireless table reads; GET_HEADER
        emu = emulator('--stray-byte', cmd, dongle=dongle)
        drv = driver(dongle=dongle)  # no --wait: a failed first configuration exits 2
        wait_until(lambda: all(any(m.state == STREAMING for m in statuses(nm)) for nm in names) or drv.p.poll()
                   is not None, 60, 'STREAMING (or the driver exited)')
        check(drv.p.poll() is None, 'the driver did not exit' + ('' if drv.p.poll() is None else ': '
                                                                 + ' | '.join(drv.output().splitlines()[-3:])))
        wait_until(lambda: all(len(imus(nm)) > 100 for nm in names), 60, 'samples of every sensor')
        s = stop_both(emu, drv)
        check(s['stray_bytes'] >= (15 if dongle else 1), f'{s["stray_bytes"]} stray bytes written before {cmd} replies')
        for nm in names:
            st = statuses(nm)
            check(all(m.state != DISCONNECTED for m in st) and final(nm).n_reconnects == 0,
                  f'{nm}: streamed without a disconnect or reconnect (states {sorted({m.state for m in st})})')
        check('timeout' not in drv.output(), 'no transaction timed out')
    elif case == 'wrap':
        # the clock is set 1.05 s before its 32-bit wrap 0.3 s into streaming (one real jump: one rejection);
        # it wraps at 1.35 s, the stream stalls at 2.0 s and the driver re-initialises it; device time must go on
        # from the unwrapped value, not fall back by 2^32 us
        emu = emulator('--clock-set', '0.3:0xFFF00000', '--stall-at', '2.0', '--stall-for', '2.5')
        drv = driver()
        wait_until(lambda: any(m.n_stalls >= 1 for m in statuses()), 40, 'a stall')
        n_at = len(imus())
        wait_until(lambda: len(imus()) > n_at + 100, 40, '100 samples after the stall')
        s = stop_both(emu, drv)
        ms = imus()
        high = [m for m in ms if m.device_utime >= 1 << 32]
        check(s['stall_windows'] >= 1 and final().n_stalls >= 1, f'stalled and re-initialised ({final().n_stalls})')
        check(len(high) > 100, f'{len(high)} samples after the wrap (device time >= 2^32 us)')
        back = [(a.device_utime, b.device_utime) for a, b in zip(ms, ms[1:]) if b.device_utime <= a.device_utime]
        check(not back, f'device time increases across the stall ({len(ms)} samples; steps back: {back[:3]})')
    elif case == 'wrap_dongle':
        # the same for a wireless sensor out of range (lid 1) after the wrap: the other goes on
        emu = emulator('--clock-set', '0.3:0xFFF00000', '--out-of-range', '1:2.0:2.0', dongle=2)
        drv = driver('--stall-timeout', '0.5', dongle=2)
        wait_until(lambda: any(m.n_stalls >= 1 for m in statuses('INDEX')), 40, 'INDEX silent')
        n_at = len(imus('INDEX'))
        wait_until(lambda: len(imus('INDEX')) > n_at + 100, 40, '100 samples of INDEX after its silence')
        stop_both(emu, drv)
        for nm in WL[:2]:
            ms = imus(nm)
            high = [m for m in ms if m.device_utime >= 1 << 32]
            check(len(high) > 100, f'{nm}: {len(high)} samples after the wrap (device time >= 2^32 us)')
            back = [(a.device_utime, b.device_utime) for a, b in zip(ms, ms[1:]) if b.device_utime <= a.device_utime]
            check(not back, f'{nm}: device time increases ({len(ms)} samples; steps back: {back[:3]})')
        check(final('INDEX').n_stalls >= 1, f'INDEX: its silence counted ({final("INDEX").n_stalls})')
    elif case in ('jump', 'jump3', 'ts63', 'jump_dongle'):
        # faults in the content of real, correctly framed packets on an otherwise clean line: each is one rejection,
        # and no resync nor dropped byte (the frame is consumed, not rescanned: nothing was misframed)
        proto = 3 if case in ('jump3', 'ts63') else 2
        dongle = 2 if case == 'jump_dongle' else 0
        names = WL[:2] if dongle else ['HAND']
        faults = ['--bad-packet-at', '1.0:ts63'] if case == 'ts63' else \
            ['--clock-set', '1.0:100000000', '--bad-packet-at', '2.0:status']
        emu = emulator(*faults, proto=proto, dongle=dongle)
        drv = driver(dongle=dongle)
        wait_until(lambda: all(len(imus(nm)) > (600 if case != 'ts63' else 400) for nm in names), 60,
                   'the faults streamed past')
        s = stop_both(emu, drv)
        check(s['bad_packets'] == 1, 'one bad packet sent')
        want = 1 if case == 'ts63' else 1 + len(names)  # the bad packet, and the first sample after each jump
        rej = sum(final(nm).n_rejected for nm in names)
        sensors = s['sensors'] if dongle else [s]
        lost = sum(e['packets_sent'] - e['packets_faulted'] for e in sensors) - sum(len(imus(nm)) for nm in names)
        print(f'sent {sum(e["packets_sent"] for e in sensors)}, faulted {sum(e["packets_faulted"] for e in sensors)}, '
              f'published {sum(len(imus(nm)) for nm in names)}, rejected {rej}, write drops {s["write_drops"]}')
        check(rej == want, f'the faults are counted as rejections: {rej} (want {want})')
        st = final(names[0])
        if s['write_drops']:  # the host did not read for 100 ms (a loaded machine): a packet cut short on the line
            print(f'SKIP the resync check: {s["write_drops"]} writes the driver did not take in 100 ms')
        else:
            check(st.n_resyncs == 0 and st.n_bytes_dropped == 0 and st.n_checksum_errors == 0,
                  f'no resync, no byte dropped (resyncs {st.n_resyncs}, bytes dropped {st.n_bytes_dropped}, '
                  f'checksum {st.n_checksum_errors})')
        # every packet delivered that is not the bad one is published, except the first after each jump
        check(lost == want - 1, f'every delivered packet published but the rejected ones ({lost} not published '
              f'besides the bad packet)')
        for nm in names:
            check(increasing(imus(nm)), f'{nm}: device time increases')
    else:
        fail(f'unknown case {case}')
finally:
    bus.close()
    for p in _procs:
        if p.p.poll() is None:
            p.p.kill()
            p.p.wait()
print(f'{case}: passed')
