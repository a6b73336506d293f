#!/usr/bin/env python3
"""Yost's own 3.x API as the judge: the UNMODIFIED `ThreespaceSensor` of PyPI yostlabs (installed at
test time into the build tree, never committed) against `ht-yost-emulator --protocol 3` on a pty.

usage: yostlabs_api_test.py PORT PYDEPS_DIR [--seconds-1k S]
HT_BIN = the build's bin directory; PYTHONPATH holds the generated ht types. Exit 77 (SKIP) when
PyPI is unreachable.

Checked: the connect sequence succeeds (the API's own checks: settings reads, header write and
read-back, valid_commands); identity and settings read back as the emulator stores them; the
gets of the data model agree with the last streamed sample; streaming gyro+accel+mag+quaternion+
u64 time stamp through the API's ThreespaceStreamingManager at 100 Hz and at 1000 Hz: every packet
the emulator sent in a session is decoded by the API once (fewer only by what the emulator itself
counts as dropped writes: the pty was full), with the values the emulator sent (its --sent-csv,
in handtrack's frame, converted back by the documented rule) and the quaternion of its truth
(TRUTH_HAND over LCM, matched by device time); device time steps by the configured interval.
"""
import csv, math, os, statistics, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), 'pty'))
import yostlabs_pkg  # noqa: E402
from harness import BIN, Bus, Proc, check, fail, read_json, wait_file  # noqa: E402

port, pydeps = int(sys.argv[1]), sys.argv[2]
seconds_1k = float(sys.argv[sys.argv.index('--seconds-1k') + 1]) if '--seconds-1k' in sys.argv else 10.0

ok, msg = yostlabs_pkg.install(pydeps)
if not ok:
    print(f'SKIP: {msg}')
    sys.exit(77)
print(f'ok: {msg}')
from yostlabs.tss3.api import ThreespaceSensor, StreamableCommands  # noqa: E402
from yostlabs.tss3.utils.streaming import ThreespaceStreamingManager, ThreespaceStreamingStatus  # noqa: E402
from ht import ground_truth_t  # noqa: E402

url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix='ht-yostlabs-')
link = os.path.join(tmp, 'ttyYOST3')
stats = os.path.join(tmp, 'emu.json')
sent_csv = os.path.join(tmp, 'sent.csv')
SERIAL = 0x1100ABCD00012345
G = 9.80665


def sent_rows():
    with open(sent_csv) as f:
        return [(int(r[1]), [float(x) for x in r[3:]]) for r in csv.reader(f)]


def natural(v):
    """the emulator's sent row (handtrack's right-handed SI frame) back in the sensor's natural
    left-handed axes and units (gyro rad/s, accel g, mag gauss, q xyzw), the inverse of the
    documented rule: vectors (x, y, -z), rates (-x, -y, z), quaternion [w, -x, -y, z]"""
    g, a, m, q = v[0:3], v[3:6], v[6:9], v[9:13]
    return ([-g[0], -g[1], g[2]], [a[0] / G, a[1] / G, -a[2] / G], [m[0] / 100, m[1] / 100, -m[2] / 100],
            [-q[1], -q[2], q[3], q[0]])


def close(a, b, rel=2e-6):
    return all(abs(x - y) <= rel * max(1.0, abs(y)) for x, y in zip(a, b))


bus = Bus(url, {'TRUTH_HAND': ground_truth_t})
emu = Proc([os.path.join(BIN, 'ht-yost-emulator'), '--protocol', '3', '--link', link, '--sensor', 'HAND',
            '--serial', hex(SERIAL), '--stats-file', stats, '--sent-csv', sent_csv, '--seed', '5'], env=env)
sensor = None
try:
    if not wait_file(link, 10):
        fail('the emulator did not create its pty link')
    # --- connect: the API's own sequence and checks
    sensor = ThreespaceSensor(link)
    check(sensor.serial_number == SERIAL, f'serial number read by the API: {sensor.serial_number:#x}')
    check(sensor.sensor_family == 'USB', f'family from the serial number: {sensor.sensor_family}')
    check(sensor.firmware_version.startswith('handtrack emulator 3.x'), f'firmware: {sensor.firmware_version!r}')
    check(sensor.valid_gyros == [0] and sensor.valid_accels == [0] and sensor.valid_mags == [0],
          'valid_gyros/accels/mags = [0]')
    # the first command makes the API write header | 0x2C and read it back
    r = sensor.getTimestamp()
    check(r.header.echo == 94 and r.header.length == 8, f'getTimestamp answered with its header: {r.header}')
    hdr = sensor.read_settings('header')['header']
    check(hdr & 0x2C == 0x2C, f'header after the API set its bits: {hdr:#x}')
    sensor.write_settings(header_timestamp=1)  # an alias: the API reads `header` back after it
    check(sensor.header_info.bitfield == hdr | 0x02, f'header_timestamp alias set bit 1: {sensor.header_info.bitfield:#x}')
    r = sensor.getTimestamp()
    check(r.header.timestamp is not None and abs(r.header.timestamp - (r.data & 0xFFFFFFFF)) < 10000,
          f'header time stamp = the low 32 bits of getTimestamp ({r.header.timestamp}, {r.data})')
    s = sensor.read_settings('version_hardware', 'axis_order', 'streamable_commands', 'stream_interval', 'debug_mode')
    check(s['axis_order'] == 'xyz' and s['debug_mode'] == 0, f'settings read back: {s}')
    check(all(str(c) in s['streamable_commands'].split(',') for c in (0, 38, 39, 40, 94)),
          'streamable_commands lists the slots this test streams')
    sensor.write_settings(timestamp=0)
    t = sensor.getTimestamp().data
    check(t < 2_000_000, f'timestamp written 0 restarts the clock: {t} us')
    err, n_ok = sensor.write_settings(axis_order='xyz', filter_mode=1, stream_duration=0.0, stream_delay=0.0)
    check(err == 0 and n_ok == 4, 'settings written (err 0, 4 successes)')

    # --- streaming through the API's streaming manager, at 100 Hz and 1000 Hz
    mgr = ThreespaceStreamingManager(sensor)
    cmds = [StreamableCommands.GetPrimaryCorrectedGyroRate, StreamableCommands.GetPrimaryCorrectedAccelVec,
            StreamableCommands.GetPrimaryCorrectedMagVec, StreamableCommands.GetTaredOrientation,
            StreamableCommands.GetTimestamp]
    owner = object()
    for c in cmds:
        mgr.register_command(owner, c, immediate_update=False)
    got = []

    def on_data(status, _user):
        if status == ThreespaceStreamingStatus.Data:
            res = mgr.get_last_response()
            got.append((res.header, [mgr.get_value(c) for c in cmds]))

    truth_seen = {}
    for hz, seconds in [(100, 3.0), (1000, seconds_1k)]:
        got.clear()
        n_before = len(sent_rows())
        mgr.register_callback(on_data, hz=hz)
        mgr.enable()
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            mgr.update()
        mgr.disable()  # stopStreaming: the API parses what was in flight until the echo-86 reply
        while (p := sensor.getOldestStreamingPacket()) is not None:  # left by the stop
            got.append((p.header, p.data))
        mgr.unregister_callback(on_data)
        rows = sent_rows()[n_before:]
        print(f'{hz} Hz for {seconds:.0f} s: the emulator sent {len(rows)}, the API decoded {len(got)}')
        check(len(rows) > 0.2 * hz * seconds, f'{hz} Hz: the emulator streamed ({len(rows)} packets)')
        sent = {ts: v for ts, v in rows}
        check(len(sent) == len(rows), f'{hz} Hz: device time stamps are unique')
        seen, bad = set(), []
        for h, d in got:
            if len(d) != 5 or any(x is None for x in d) or [len(x) for x in d[:4]] != [3, 3, 3, 4]:
                bad.append(f'not decoded: {d}')
                continue
            ts = d[4]
            if ts not in sent:
                bad.append(f'time stamp {ts} never sent')
                continue
            if ts in seen:
                bad.append(f'time stamp {ts} twice')
            seen.add(ts)
            g, a, m, q = natural(sent[ts])
            if not (close(d[0], g) and close(d[1], a) and close(d[2], m) and close(d[3], q)):
                bad.append(f'values at {ts}: API {d[:4]}, sent {g, a, m, q}')
            if h.echo != 84 or h.length != 60:
                bad.append(f'header {h}')
        check(not bad, f'{hz} Hz: every packet decoded with the values the emulator sent ({len(got)} packets)'
              + (f'; first problems: {bad[:3]}' if bad else ''))
        # every packet of the session arrived, except what the emulator could not write (pty full)
        drops = int(read_json(stats).get('write_drops', 0)) if os.path.exists(stats) else 0
        missing = len(rows) - len(seen)
        check(missing <= 2 * drops, f'{hz} Hz: {missing} sent packets not decoded (the emulator dropped {drops} writes)')
        steps = [b - a for a, b in zip(sorted(seen), sorted(seen)[1:])]
        med = statistics.median(steps)
        check(med == 1_000_000 // hz, f'{hz} Hz: device time advances by {med} us per packet')
        truth_seen[hz] = sorted(seen)
    # the quaternion against the emulator's truth (TRUTH_HAND, by device time)
    time.sleep(0.5)
    truth = {m.device_utime: m for _, m in bus.get('TRUTH_HAND')}
    rows = dict(sent_rows())
    matched = worst = 0
    for hz, tss in truth_seen.items():
        for ts in tss:
            m = truth.get(ts)
            if m is None:
                continue
            matched += 1
            w, x, y, z = m.q_wxyz
            qn = [-x, -y, z, w]  # truth (right-handed, wxyz) in the natural frame, xyzw
            g, a, mg, q = natural(rows[ts])
            dot = abs(sum(u * v for u, v in zip(qn, q)))
            worst = max(worst, 1 - min(1.0, dot))
    total = sum(len(v) for v in truth_seen.values())
    check(matched >= 0.5 * total, f'truth messages for {matched} of {total} decoded packets (LCM over UDP)')
    check(worst < 1e-6, f'every decoded quaternion is the truth orientation (worst 1 - |dot| = {worst:.2e})')
    # gets answer the model's latest sample (the last streamed one)
    last = natural(rows[max(rows)])
    qg = sensor.getTaredOrientation().data
    gg = sensor.getPrimaryCorrectedGyroRate().data
    ag = sensor.getCorrectedAccelVec(0).data
    mg = sensor.getRawMagVec(0).data
    check(close(qg, last[3]) and close(gg, last[0]) and close(ag, last[1]) and close(mg, last[2]),
          'the gets return the last streamed sample (quaternion, gyro, accel by id, raw mag by id)')
    sensor.tareWithCurrentOrientation()
    qt = sensor.getTaredOrientation().data
    check(close(qt, [0, 0, 0, 1], 1e-6), f'tared orientation right after a tare is the identity: {qt}')
    qu = sensor.getUntaredOrientation().data
    check(close(qu, last[3]), 'the untared orientation is unchanged by the tare')
finally:
    if sensor is not None:
        try:
            sensor.cleanup()
        except Exception as e:  # noqa: BLE001
            print(f'note: cleanup: {e}')
    rc = emu.stop()
    bus.close()
check(rc == 0, 'the emulator exits 0 on SIGTERM')
st = read_json(stats)
check(st['commits'] == 0, 'the API never committed')
print('yostlabs_api: passed')
