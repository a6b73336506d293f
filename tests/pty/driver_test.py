#!/usr/bin/env python3
"""The real driver process against the emulator on a pty, over real LCM.

usage: driver_test.py CASE PORT [PROTOCOL]     (CASE: clean, faults, replug, stall, notyost, replay, axes,
filterrate, keyflip (3.x), badheader (2.x); PROTOCOL: 2 (default) or 3, the emulator's; the driver detects it: --protocol auto)
HT_BIN = the build's bin directory; PYTHONPATH holds the generated ht types.
"""
import csv, math, os, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import BIN, Bus, Proc, check, fail, read_json, wait_file
from ht import driver_status_t, ground_truth_t, imu_t

case, port = sys.argv[1], int(sys.argv[2])
proto = int(sys.argv[3]) if len(sys.argv) > 3 else 2
SERIAL = 0x12345678 if proto == 2 else 0x1100000012345678  # the emulator's default (3.x: family USB on top)
url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix=f'ht-{case}-')
link = os.path.join(tmp, 'ttyYOST')
stats = os.path.join(tmp, 'emu.json')
sent_csv = os.path.join(tmp, 'sent.csv')
RATE = 200.0


def emulator(*extra):
    e = Proc([os.path.join(BIN, 'ht-yost-emulator'), '--link', link, '--sensor', 'HAND', '--stats-file', stats,
              '--sent-csv', sent_csv, '--seed', '3', '--protocol', str(proto), *extra], env=env)
    if not wait_file(link):
        fail('emulator did not create its pty link')
    return e


def driver(*extra, rate=RATE):
    return Proc([os.path.join(BIN, 'ht-yost-driver'), '--port', link, '--sensor', 'HAND', '--rate', str(rate),
                 *extra], env=env)


def load_sent():
    rows = {}
    with open(sent_csv) as f:
        for r in csv.reader(f):
            rows[int(r[1])] = (int(r[2]), [float(x) for x in r[3:]])
    return rows


def compare_values(imus, sent):
    """Every published sample equals what the emulator sent (float precision)."""
    worst = 0.0
    for m in imus:
        ts = m.device_utime & 0xFFFFFFFF
        if ts not in sent:
            fail(f'published sample with device time {ts} was never sent (corrupted time stamp?)')
        faulted, v = sent[ts]
        got = list(m.gyro_rad_s) + list(m.accel_m_s2) + list(m.mag_ut) + list(m.onboard_quat_wxyz) + [m.confidence]
        for a, b in zip(got, v):
            worst = max(worst, abs(a - b) / max(1.0, abs(b)))
    return worst


def stream_for(seconds, *emu_args, rate=RATE, min_published=0):
    """The emulator (with emu_args) and the driver for SECONDS (and on until MIN_PUBLISHED samples
    were published, at most 30 s more: a starved emulator streams less in SECONDS), the driver
    stopped by SIGTERM (it must exit 0); returns the emulator's stats."""
    n0 = len(bus.get('IMU_HAND'))
    emu = emulator(*emu_args)
    drv = driver(rate=rate)
    wait_streaming()
    time.sleep(seconds)
    end = time.monotonic() + 30
    while len(bus.get('IMU_HAND')) - n0 < min_published and time.monotonic() < end:
        time.sleep(0.1)
    rc = drv.stop()
    check(rc == 0, 'driver exits 0 on SIGTERM' + ('' if rc == 0 else f' (exit {rc}; its last lines:\n'
                                                 + '\n'.join(drv.output().splitlines()[-8:]) + ')'))
    time.sleep(0.3)
    s = read_json(stats)
    end = time.monotonic() + 3.0  # the emulator rewrites its stats file once a second
    while s['streaming'] and time.monotonic() < end:
        time.sleep(0.1)
        s = read_json(stats)
    emu.stop()
    return s


def wait_streaming(timeout=20):
    """until the driver just started says STREAMING (its start-up, the generation probe included, takes
    longer under load: the streaming time is counted from here); statuses of earlier runs do not count"""
    n0 = len(bus.get('DRIVER_STATUS_HAND'))
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if any(m.state == driver_status_t.STATE_STREAMING for _, m in bus.get('DRIVER_STATUS_HAND')[n0:]):
            return
        time.sleep(0.02)
    fail(f'the driver did not start streaming within {timeout} s')


def status_last(bus):
    st = bus.get('DRIVER_STATUS_HAND')
    return st[-1][1] if st else None


bus = Bus(url, {'IMU_.*': imu_t, 'DRIVER_STATUS_.*': driver_status_t, 'TRUTH_.*': ground_truth_t})
try:
    if case == 'clean':
        s = stream_for(3.0, min_published=401)  # a starved emulator sends fewer than 600 in 3 s
        imus = [m for _, m in bus.get('IMU_HAND')]
        check(s['streaming'] == 0, 'the driver stopped the stream on exit')
        check(s['commits'] == 0, 'the driver never wrote the sensor flash (0 commits)')
        # nothing is injected here: a packet counted faulted is one the emulator could not write (the driver
        # did not read the pty for 100 ms: a loaded host); every packet delivered must be published
        check(len(imus) == s['packets_sent'] - s['packets_faulted'] and len(imus) > 400,
              f'every sample arrives: {len(imus)} published of {s["packets_sent"]} sent '
              f'({s["packets_faulted"]} not delivered: the host did not read for 100 ms)')
        check(all(b.seq == a.seq + 1 for a, b in zip(imus, imus[1:])), 'seq increases by one')
        check(all(b.device_utime > a.device_utime for a, b in zip(imus, imus[1:])), 'device time increases')
        err = compare_values(imus, load_sent())
        check(err < 1e-6, f'values equal the emulator\'s within float precision (worst rel. {err:.2e})')
        truth = bus.get('TRUTH_HAND')
        check(len(truth) == s['packets_sent'], f'emulator truth published for every sample ({len(truth)})')
        dev_by_seq = {g.seq: g.device_utime for _, g in truth}
        check(all(dev_by_seq.get(m.seq) == (m.device_utime & 0xFFFFFFFF) for m in imus),
              'TRUTH seq k describes the k-th packet (its device time is that of the sample of seq k)')
        rates = [m.measured_rate_hz for _, m in bus.get('DRIVER_STATUS_HAND') if m.state == 2 and m.measured_rate_hz > 0]
        # the rate the sensor was set to: from the device time stamps (the sensor's clock), exact; the
        # driver's measured_rate_hz counts samples per status period on the host clock, so under load
        # (the driver kept off the CPU, then catching up) one period can read 68 Hz at 200: the median
        # (the median step: an emulator kept off the CPU for over 100 ms skips ahead, as a sensor whose host
        # fell behind, and its mean rate then read 185 Hz at 200 under load; the step it streams at is exact)
        dev = sorted(m.device_utime for m in imus)
        steps = sorted(b - a for a, b in zip(dev, dev[1:]))
        dev_rate = 1e6 / steps[len(steps) // 2] if steps and steps[len(steps) // 2] > 0 else 0
        check(abs(dev_rate - RATE) / RATE < 0.02, f'streaming rate from the device time stamps (median step) '
              f'{dev_rate:.1f} Hz ~ {RATE}')
        # the mean over the periods: a driver kept off the CPU reads fewer in one period and catches up in
        # the next (the median of two periods read 238 Hz at 200 under load)
        mean = sum(rates) / len(rates) if rates else 0
        check(rates and abs(mean - RATE) / RATE < 0.25, f'the driver\'s measured rate, mean of {len(rates)} status periods, '
              f'{mean:.1f} Hz ~ {RATE} ({", ".join(f"{r:.1f}" for r in rates)})')
        st = status_last(bus)
        check(st.state == driver_status_t.STATE_STOPPED, 'last status: STOPPED')
        check(st.serial_number == SERIAL and st.firmware == ('25Apr2016A00' if proto == 2 else
              'handtrack emulator 3.x (tss3 protocol of yostlabs 2026.8.26)'), 'serial and firmware read')
        check(st.protocol == proto, f'the generation detected and reported: protocol {st.protocol}')
        check(st.n_checksum_errors == 0 and st.n_resyncs == 0 and st.n_rejected == 0, 'no fault counted')
        g = imus[-1].accel_m_s2
        check(abs(math.sqrt(sum(x * x for x in g)) - 9.81) < 1.0, 'accel in m/s^2')
    elif case == 'faults':
        s = stream_for(4.0, '--flip-bits', '0.0005', '--drop-bytes', '0.0005', '--garbage-at', '1.0', '--garbage-n', '97')
        imus = [m for _, m in bus.get('IMU_HAND')]
        clean = s['packets_sent'] - s['packets_faulted']
        print(f'sent {s["packets_sent"]}, faulted {s["packets_faulted"]} (time stamp only {s["ts_only_faults"]}), '
              f'published {len(imus)}')
        check(s['packets_faulted'] > 3 and s['garbage_bytes'] == 97, 'faults were injected')
        # a packet damaged only in its time stamp passes the checksum (it covers data only): it may be published
        # with its data intact; everything else damaged must be dropped
        check(clean - 2 <= len(imus) <= clean + s['ts_only_faults'],
              f'published = clean packets (+ time-stamp-only faults), at most 2 lost to resync: {len(imus)} vs {clean}')
        err = compare_values([m for m in imus if (m.device_utime & 0xFFFFFFFF) in load_sent()], load_sent())
        check(err < 1e-6, f'no corrupted value published (worst rel. {err:.2e})')
        st = status_last(bus)
        check(st.n_checksum_errors + st.n_rejected > 0, f'faults counted: checksum {st.n_checksum_errors}, '
              f'rejected {st.n_rejected}, resyncs {st.n_resyncs}, bytes dropped {st.n_bytes_dropped}')
        check(st.n_resyncs >= 1 and st.n_bytes_dropped >= 97, 'garbage skipped by resync')
    elif case == 'replug':
        emu = emulator('--disconnect-at', '1.5', '--disconnect-for', '1.5')
        drv = driver()
        t_disc = None
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.state == driver_status_t.STATE_DISCONNECTED, 6)
        check(m is not None, 'driver reports DISCONNECTED')
        # on the driver's own clock (the utime it stamps): when this test's receiver got them is not what the
        # driver noticed (a starved receiver made 1.025 s of it once)
        imu_t_last = bus.get('IMU_HAND')[-1][1].utime
        t_disc = [m.utime for _, m in bus.get('DRIVER_STATUS_HAND') if m.state == driver_status_t.STATE_DISCONNECTED][0]
        check((t_disc - imu_t_last) * 1e-6 < 1.0,
              f'unplug noticed within 1 s ({(t_disc - imu_t_last) * 1e-6:.3f} s after the last sample, driver clock)')
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.n_reconnects == 1 and m.state == 2, 8)
        check(m is not None, 'reconnected after replug (n_reconnects = 1, STREAMING)')
        n_before = len(bus.get('IMU_HAND'))
        time.sleep(1.0)
        check(len(bus.get('IMU_HAND')) > n_before + 100, 'samples flow again after replug')
        check(drv.stop() == 0, 'driver exits 0')
        emu.stop()
    elif case == 'stall':
        # bits flipped on the line too: the link counters of the stream before the stall must survive the
        # re-initialisation (3.x wiped them: review s10, finding 2)
        emu = emulator('--stall-at', '1.0', '--stall-for', '2.5', '--flip-bits', '0.001')
        drv = driver()
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.n_stalls >= 1, 6)
        check(m is not None, 'stall detected (n_stalls >= 1)')
        # a status of the stream after the stall (n_stalls counted): one from before it proved nothing
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.n_stalls >= 1 and m.state == 2 and
                         m.measured_rate_hz > RATE * 0.8, 15)
        check(m is not None, 'streaming again at rate after the stall')
        st = status_last(bus)
        check(drv.stop() == 0, 'driver exits 0')
        emu.stop()
        print(f'stalls counted: {st.n_stalls}')
        sts = [m for _, m in bus.get('DRIVER_STATUS_HAND')]
        first_stall = next(i for i, m in enumerate(sts) if m.n_stalls >= 1)
        before = sts[first_stall].n_checksum_errors
        check(before > 0, f'line damage counted before the stall: n_checksum_errors {before}')
        for f in ('n_checksum_errors', 'n_resyncs', 'n_bytes_dropped'):
            back = [(a, b) for a, b in zip(sts, sts[1:]) if getattr(b, f) < getattr(a, f)]
            check(not back, f'{f} never decreases over {len(sts)} statuses' + ('' if not back else
                  ': ' + ', '.join(f'{getattr(a, f)} ({a.state}, {a.n_stalls} stalls) -> {getattr(b, f)} '
                                   f'({b.state}, {b.n_stalls} stalls)' for a, b in back[:4])))
    elif case == 'keyflip':
        # 3.x: one bit flipped in a key of the first settings reply (serial_number -> rerial_number): damage on
        # the line, dropped, counted and read again; not "refused by the sensor", which stopped the
        # configuration (exit 2 without --wait) before the checksum was looked at (review s10, finding 1)
        if proto != 3:
            fail('keyflip is a 3.x case (binary settings replies)')
        emu = emulator('--flip-reply-key', '1')
        drv = driver()  # no --wait: a first configuration that fails exits 2
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.state == driver_status_t.STATE_STREAMING, 30)
        check(m is not None, 'the driver streams after a damaged settings reply' +
              ('' if m is not None else f' (exit {drv.p.poll()}; its output:\n' + drv.output()[-1200:] + ')'))
        check(m.serial_number == SERIAL, f'the serial number read again, intact: {m.serial_number:#x}')
        n0 = len(bus.get('IMU_HAND'))
        end = time.monotonic() + 30
        while len(bus.get('IMU_HAND')) < n0 + 50 and time.monotonic() < end:
            time.sleep(0.05)
        check(len(bus.get('IMU_HAND')) >= n0 + 50, 'samples flow')
        check(drv.stop() == 0, 'driver exits 0')
        time.sleep(1.2)  # the emulator's stats, rewritten once a second
        s = read_json(stats)
        emu.stop()
        st = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.state == driver_status_t.STATE_STOPPED, 5) or status_last(bus)
        check(s['damaged_replies'] == 1, f'the emulator damaged {s["damaged_replies"]} reply')
        # the stream itself is clean: the one damaged reply is the only fault, counted once
        check(st.n_checksum_errors == 1 and st.n_rejected == 0 and st.n_reconnects == 0,
              f'the damaged reply counted: n_checksum_errors {st.n_checksum_errors} (1), n_rejected {st.n_rejected}, '
              f'n_reconnects {st.n_reconnects}')
        check('refused' not in drv.output(), 'nothing said about a refusal by the sensor')
        check(st.last_error == '', f'no error left once the read was made good: "{st.last_error}"')
    elif case == 'badheader':
        # after a replug the sensor reads back another header than the one the driver set (0xDD/0xDE): the error
        # the driver reports names the header; it said "disconnected" (or the open error of the unplug) for
        # good, as the failure set no message and connect() never cleared the last one (review s10, finding 6)
        if proto != 2:
            fail('badheader is a 2.x case (0xDD / 0xDE)')
        emu = emulator('--disconnect-at', '1.5', '--disconnect-for', '1.5', '--bad-get-header', 'after-replug')
        drv = driver()
        wait_streaming()
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.state == driver_status_t.STATE_DISCONNECTED and
                         'disconnected' in m.last_error, 15)
        check(m is not None, 'the unplug reported: ' + (m.last_error if m else '(no DISCONNECTED status)'))
        m = bus.wait_for('DRIVER_STATUS_HAND', lambda m: 'header 0x' in m.last_error, 20)  # (the path holds 'header')
        last = status_last(bus)
        check(m is not None, 'after the replug, last_error names the header: "' + (m or last).last_error + '"')
        check('0x0000000F' in m.last_error and '0x0000004F' in m.last_error,
              'it says what was read back (0x0F) and what was set (0x4F)')
        check(m.state == driver_status_t.STATE_DISCONNECTED and m.n_reconnects == 0,
              'not streaming (state DISCONNECTED, no reconnect counted)')
        check(drv.stop() == 0, 'driver exits 0')
        emu.stop()
        check('did not take the header' in drv.output(), 'and it is said on stderr')
    elif case == 'replay':
        # FIUMARGDB (recorded with this sensor family, in its left-handed axes) replayed at its real rate:
        # the driver's output equals the dataset's values in handtrack's right-handed frame
        data = os.path.join(os.environ.get('HT_DATA_DIR', ''), 'fiumargdb', 'rec11.csv')
        if not os.path.isfile(data):
            print(f'SKIP: {data} not found (../shared/data absent)')
            sys.exit(77)  # ctest: SKIP_RETURN_CODE
        import numpy as np
        d = np.genfromtxt(data, delimiter=',', names=True, autostrip=True)
        want = np.column_stack([-d['gyro_x'], -d['gyro_y'], d['gyro_z'], d['acc_x'] * 9.80665, d['acc_y'] * 9.80665,
                                -d['acc_z'] * 9.80665, d['mag_x'] * 100, d['mag_y'] * 100, -d['mag_z'] * 100,
                                d['ss_qw'], -d['ss_qx'], -d['ss_qy'], d['ss_qz'], d['stillness']])
        emu = emulator('--source', f'fiumargdb:{data}')
        drv = driver()
        wait_streaming()
        # 3 s of the recording (a fixed sleep gave fewer under load: the driver's start takes longer then)
        end = time.monotonic() + 60
        while len(bus.get('IMU_HAND')) < 360 and time.monotonic() < end and drv.p.poll() is None:
            time.sleep(0.05)
        check(drv.stop() == 0, 'driver exits 0')
        emu.stop()
        imus = [m for _, m in bus.get('IMU_HAND')]
        check(len(imus) > 240, f'{len(imus)} samples replayed')
        worst = 0.0
        for m in imus:
            got = list(m.gyro_rad_s) + list(m.accel_m_s2) + list(m.mag_ut) + list(m.onboard_quat_wxyz) + [m.confidence]
            worst = max(worst, max(abs(a - b) / max(1.0, abs(b)) for a, b in zip(got, want[m.seq])))
        check(worst < 1e-6, f'every sample equals the recording in the right-handed frame (worst rel. {worst:.1e})')
        st = status_last(bus)
        check(st.n_rejected == 0 and st.n_checksum_errors == 0,
              f'the recorded stream passes every plausibility check: {st.n_rejected} rejected')
        dt = (imus[-1].device_utime - imus[0].device_utime) / (len(imus) - 1)
        check(abs(dt - 1e6 / 120) < 300, f'replayed at the recording\'s 120 Hz (mean step {dt:.0f} us)')
    elif case == 'notyost':
        # a pty on which nothing answers: not a Yost sensor
        master, slave = os.openpty()
        os.symlink(os.ttyname(slave), link)
        t0 = time.monotonic()
        drv = driver()
        rc = drv.p.wait(20)
        out = drv.output()
        check(rc == 2, f'exit 2 for a port that is not a Yost sensor (got {rc}, {time.monotonic() - t0:.1f} s)')
        check('not a Yost 3-Space sensor' in out, 'clear message: ' + out.strip().splitlines()[-1])
        drv = driver()
        drv2 = Proc([os.path.join(BIN, 'ht-yost-driver'), '--port', os.path.join(tmp, 'missing'), '--sensor', 'X'], env=env)
        check(drv2.p.wait(10) == 2 and 'No such file' in drv2.output(), 'exit 2 for a missing port')
        drv.stop()
        drv3 = Proc([os.path.join(BIN, 'ht-yost-driver'), '--rate', 'fast'], env=env)
        check(drv3.p.wait(10) == 2 and '--rate' in drv3.output(), 'exit 2 and a message for a wrong option')
    elif case == 'axes':
        # a sensor whose committed axis directions (0x8F) are not the default: the driver publishes
        # the same values as for the default (same seed = the same motion, sample for sample)
        for axis in (0x00, 0x01, 0x13, 0x2D, 0x3C):  # default; X right Y fwd Z up; ROS FLU; ZYX -X -Z; ZXY -X -Y -Z
            n0 = len(bus.get('IMU_HAND'))
            s = stream_for(1.5, '--axis-dir', hex(axis), min_published=151)
            imus = [m for _, m in bus.get('IMU_HAND')[n0:]]
            check(len(imus) == s['packets_sent'] and len(imus) > 150,
                  f'axis directions 0x{axis:02X}: every sample published ({len(imus)} of {s["packets_sent"]})')
            err = compare_values(imus, load_sent())
            check(err < 1e-6, f'0x{axis:02X}: values equal the motion in the right-handed frame (worst rel. {err:.2e})')
            st = status_last(bus)
            check(st.n_rejected == 0 and s['commits'] == 0, f'0x{axis:02X}: nothing rejected, flash never written')
        # (each run against the motion the emulator sent, by time stamp: the emulator's filter loop follows
        # the host clock, so two runs do not stream the same samples and cannot be compared seq by seq)
        # an invalid byte from the sensor: refused with a message (the emulator cannot be told one; the
        # driver's check is the unit test's ht_yost_axis_valid), and a bad option of the emulator: exit 2
        bad = Proc([os.path.join(BIN, 'ht-yost-emulator'), '--link', link, '--axis-dir', '0x06'], env=env)
        check(bad.p.wait(10) == 2 and '--axis-dir' in bad.output(), 'emulator: --axis-dir 0x06 refused (exit 2)')
    elif case == 'filterrate':
        # 500 Hz streamed from a sensor whose filter runs at 250 Hz: every second packet repeats the last
        # sample (its time stamp is that of the most recent sample): published once, no fault counted
        s = stream_for(3.0, '--filter-hz', '250', rate=500.0, min_published=301)
        imus = [m for _, m in bus.get('IMU_HAND')]
        new = s['packets_sent'] - s['repeated']
        print(f'sent {s["packets_sent"]} packets, {s["repeated"]} of them repeats; published {len(imus)}')
        check(s['repeated'] > 0.4 * s['packets_sent'], 'the emulator repeated samples between filter updates')
        # (a packet the emulator could not write, the host not reading for 100 ms under load, is not received)
        lost = s.get('write_drops', 0)
        check(new - lost <= len(imus) <= new and len(imus) > 300,
              f'every new sample published once ({len(imus)} of {new}; {lost} writes the host did not take)')
        check(all(b.device_utime > a.device_utime for a, b in zip(imus, imus[1:])), 'device time increases')
        err = compare_values(imus, load_sent())
        check(err < 1e-6, f'values equal the emulator\'s (worst rel. {err:.2e})')
        # the status the driver sends when it has stopped (after reading what was still on the wire)
        st = bus.wait_for('DRIVER_STATUS_HAND', lambda m: m.state == driver_status_t.STATE_STOPPED, 5) or status_last(bus)
        check(st.n_rejected == 0 and st.n_checksum_errors == 0 and st.n_resyncs == 0,
              f'repeats are no fault: {st.n_rejected} rejected')
        check(st.n_repeated == s['repeated'], f'repeats counted as n_repeated: {st.n_repeated} = {s["repeated"]} sent')
    else:
        fail(f'unknown case {case}')
finally:
    bus.close()
print(f'{case}: passed')
