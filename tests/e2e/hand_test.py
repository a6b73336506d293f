#!/usr/bin/env python3
"""End-to-end: the hand live (docs/hand.md, "The live path").

usage: hand_test.py CASE PORT   (CASE: glove, hostile, batched)
  glove    ht-launch demo --hand 2: two emulators of one simulated hand, drivers, filter, logger and
           ht-hand, calibrated on the launcher's command; the log has HAND_CALIBRATE, HAND_CALIBRATION
           (status OK), HAND_JOINTS (valid messages on a 10 ms grid, none twice) and HAND_JOINTS_TRUTH.
           Counts, not rates: the machine may be loaded. The angle error against the truth is printed.
  hostile  ht-hand on configs/paper-hand.conf with garbage, truncated, wrong-sensor and NaN messages
           on IMU_HAND, IMU_INDEX and HAND_CALIBRATE among good samples: it keeps stepping, counts them,
           and stops cleanly (exit 0) on SIGTERM.
  batched  ht-hand's batched receiver (the default on udpm://) on configs/glove16.conf, with ht-logger:
           16 sensors x 300 samples at 100 Hz real time among unknown-sensor and junk-payload messages,
           raw datagrams that are not LCM, LC03 fragments and a datagram over the receive slot. Exactly
           every message counted in, each kind where it belongs (a lost, doubled or misrouted datagram
           changes a count: a sample handed over with another channel's name is undecodable), no
           kernel drop, no stale segment; the logger has every HAND_JOINTS ht-hand published, whole
           (16 segments: larger than one short datagram of ht_udpm_tx, published with liblcm).
"""
import glob, math, os, random, re, signal, socket, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pty'))
from harness import BIN, Proc, check, fail
import lcm
from ht import hand_calibrate_t, hand_calibration_t, hand_joints_t, imu_t

case, port = sys.argv[1], int(sys.argv[2])
url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
tmp = tempfile.mkdtemp(prefix=f'ht-e2e-hand-{case}-')


def check_joints(m):
    n = m.n_segments
    if n < 1 or len(m.q_wxyz) != 4 * n or len(m.angle_rad) != 3 * n:
        return 'lengths'
    for i in range(n):
        q = m.q_wxyz[4 * i:4 * i + 4]
        if not all(math.isfinite(x) for x in q) or abs(math.sqrt(sum(x * x for x in q)) - 1) > 1e-6:
            return f'segment {i} quaternion'
        if not all(math.isfinite(x) for x in m.angle_rad[3 * i:3 * i + 3]):
            return f'segment {i} angles'
    return None


def sample(name, k, nan=False, t0=0):
    """An encoded ht_imu_t of sensor name, k steps of 10 ms after host time t0 (us)."""
    m = imu_t()
    m.utime = t0 + k * 10000
    m.device_utime = -1
    m.seq = k
    m.sensor = name
    m.gyro_rad_s = [float('nan') if nan else 0.01, 0.0, 0.0]
    m.accel_m_s2 = [0.0, 0.0, 9.81]
    m.mag_ut = [20.0, 0.0, -40.0]
    m.has_mag = True
    return m.encode()


def cmd(flex, pose):
    c = hand_calibrate_t()
    c.sender = 'hand_test'
    c.flex_s, c.pose_s = flex, pose
    return c.encode()


if case == 'glove':
    sess = os.path.join(tmp, 'session')
    seconds = 30
    p = Proc([os.path.join(BIN, 'ht-launch'), 'demo', '--hand', '2', '--seconds', str(seconds), '--session-dir', sess,
              '--viewer-port', '0'], env=env, name='ht-launch')
    try:
        rc = p.p.wait(seconds + 90)
    except Exception:
        p.stop(signal.SIGKILL)
        fail('ht-launch demo --hand 2 did not finish')
    out = p.output()
    check(rc == 0, f'ht-launch demo --hand 2 exits 0 (got {rc}; output tail: {out[-600:]!r})')
    logs = [x for x in glob.glob(os.path.join(sess, '*.lcm'))]
    check(len(logs) == 1, f'one session log ({logs})')
    counts, joints, truth, cals = {}, [], [], []
    for ev in lcm.EventLog(logs[0], 'r'):
        counts[ev.channel] = counts.get(ev.channel, 0) + 1
        if ev.channel == 'HAND_JOINTS':
            joints.append(hand_joints_t.decode(ev.data))
        elif ev.channel == 'HAND_JOINTS_TRUTH':
            truth.append((ev.timestamp, hand_joints_t.decode(ev.data)))
        elif ev.channel == 'HAND_CALIBRATION':
            cals.append(hand_calibration_t.decode(ev.data))
    hand_lines = '\n'.join(x for x in out.splitlines() if x.startswith('ht-hand') or 'hand' in x.split(':')[0])
    for ch in ('IMU_HAND', 'IMU_INDEX', 'HAND_CALIBRATE', 'HAND_CALIBRATION', 'HAND_JOINTS', 'HAND_JOINTS_TRUTH'):
        check(counts.get(ch, 0) > 0, f'the log has {ch} ({counts.get(ch, 0)} events)'
              + ('' if counts.get(ch, 0) else f'; ht-hand said:\n{hand_lines}'))
    check(len(cals) == 1 and cals[0].status == hand_calibration_t.STATUS_OK,
          f'one calibration, status OK ({[(c.status, c.message) for c in cals]})')
    check('ht-hand: info: calibrated (2 segments)' in out,
          'ht-hand said the calibration on stderr: ' + next((x for x in out.splitlines() if 'calibrat' in x and
                                                             x.startswith('ht-hand')), '(nothing)'))
    check(list(cals[0].segment) == ['hand', 'index'] and cals[0].has_axis[1] == 1,
          f'the calibration names the segments and has the index MCP axis ({cals[0].message!r})')
    bad = [(m.utime, check_joints(m)) for m in joints if check_joints(m)]
    check(not bad, f'every HAND_JOINTS is consistent ({bad[:3]})')
    check(all(m.model == 'paper' and m.heading == 'constraint' for m in joints), 'model paper, heading constraint')
    ts = [m.utime for m in joints]
    check(all(b > a for a, b in zip(ts, ts[1:])), 'HAND_JOINTS steps strictly increasing: none twice')
    check(all((b - a) % 10000 == 0 for a, b in zip(ts, ts[1:])), 'HAND_JOINTS on the 10 ms grid')
    check(ts[0] >= cals[0].utime, 'HAND_JOINTS only from the calibration on')
    # the replay: ht-hand offline over the log, twice: the same output both times, and the live calibration
    # again (up to the samples the live process may have lost on a loaded machine, which the log has)
    outs = []
    for k in (1, 2):
        o = os.path.join(tmp, f'replay{k}.lcm')
        r = subprocess.run([os.path.join(BIN, 'ht-hand'), '--config', os.path.join(sess, 'session.conf'), '--log',
                            logs[0], '--out', o], capture_output=True, text=True, timeout=300)
        check(r.returncode == 0, f'ht-hand --log exits 0 (run {k}; {r.stderr[-300:]!r})')
        outs.append(o)
    a, b = (open(o, 'rb').read() for o in outs)
    check(a == b and len(a) > 0, f'two offline replays write the same bytes ({len(a)}, {len(b)})')
    rc_ = [hand_calibration_t.decode(ev.data) for ev in lcm.EventLog(outs[0], 'r') if ev.channel == 'HAND_CALIBRATION']
    check(len(rc_) == 1 and rc_[0].status == 0, 'the replay calibrates once, status OK')
    dm = max(abs(x - y) for x, y in zip(rc_[0].mount_wxyz, cals[0].mount_wxyz))
    print(f'replay vs live calibration: same bytes {rc_[0].encode() == cals[0].encode()}, mounts within {dm:.2e}')
    check(rc_[0].utime == cals[0].utime and dm < 0.01, 'the replay reproduces the live calibration (mounts within 0.01)')
    m = re.search(r'ht-hand: info: stopping: .*?(\d+) steps \((\d+) skipped\), (\d+) HAND_JOINTS', out)
    check(m is not None, 'ht-hand printed its counters at the stop')
    print(f'ht-hand: {m.group(1)} steps, {m.group(2)} skipped, {m.group(3)} HAND_JOINTS; the log has {len(joints)}')
    # the error against the truth (printed, not asserted: on a loaded machine the emulators' streams and
    # the calibration command may start late against the simulator's time line)
    tt = [(m.utime, m) for _, m in truth]
    se, n, j = 0.0, 0, 0
    for m in joints:
        while j + 1 < len(tt) and tt[j + 1][0] <= m.utime:
            j += 1
        if tt and abs(tt[j][0] - m.utime) < 20000:
            for a in (0, 1):
                e = math.degrees(m.angle_rad[3 + a] - tt[j][1].angle_rad[3 + a])
                se += e * e
                n += 1
    if n:
        print(f'index MCP vs HAND_JOINTS_TRUTH (matched by host time within 20 ms): RMSE {math.sqrt(se / n):.2f} deg '
              f'over {n // 2} steps')
elif case == 'hostile':
    conf = os.path.join(src, 'configs', 'paper-hand.conf')
    p = Proc([os.path.join(BIN, 'ht-hand'), '--config', conf], env=env, name='ht-hand')
    lc = lcm.LCM(url)
    rnd = random.Random(5)
    t0 = int(time.time() * 1e6)

    end = time.monotonic() + 60
    while 'waiting for HAND_CALIBRATE' not in p.output():  # subscribed
        if time.monotonic() > end or p.p.poll() is not None:
            fail(f'ht-hand did not start: {p.output()[-500:]!r}')
        time.sleep(0.05)
    lc.publish('HAND_CALIBRATE', cmd(0.0, 0.5))  # a pose-only calibration once samples run
    for k in range(600):
        for name in ('HAND', 'INDEX'):
            lc.publish('IMU_' + name, sample(name, k, t0=t0))
        junk = bytes(rnd.getrandbits(8) for _ in range(rnd.randrange(0, 300)))
        kind = k % 6
        if kind == 0:
            lc.publish('IMU_HAND', junk)
        elif kind == 1:
            lc.publish('IMU_INDEX', sample('INDEX', k, t0=t0)[:20])
        elif kind == 2:
            lc.publish('HAND_CALIBRATE', junk)
        elif kind == 3:
            lc.publish('IMU_HAND', sample('INDEX', k, t0=t0))  # another sensor's sample on this channel
        elif kind == 4:
            lc.publish('HAND_CALIBRATE', cmd(float('nan'), 1.0))
        else:
            lc.publish('IMU_HAND', sample('HAND', k, nan=True, t0=t0))
        if k % 50 == 0:
            time.sleep(0.01)
        if p.p.poll() is not None:
            fail(f'ht-hand exited during the hostile stream: {p.output()[-500:]!r}')
    time.sleep(0.5)
    rc = p.stop(signal.SIGTERM, timeout=20)
    out = p.output()
    check(rc == 0, f'ht-hand exits 0 on SIGTERM after the hostile stream (got {rc})')
    m = re.search(r'stopping: (\d+) messages in, (\d+) undecodable, (\d+) of unknown sensors, (\d+) rejected, '
                  r'(\d+) out of order, \d+ ahead, (\d+) steps .*?(\d+) calibrations \((\d+) failed, (\d+) bad commands\)', out)
    check(m is not None, f'ht-hand printed its counters ({out[-400:]!r})')
    n_in, undec, unknown, rej, ooo, steps, cals, cfail, badcmd = (int(x) for x in m.groups())
    print(f'ht-hand: {n_in} in, {undec} undecodable, {rej} rejected, {ooo} out of order, {steps} steps, '
          f'{cals} calibrations, {badcmd} bad commands')
    check(undec > 0, 'garbage, truncated and wrong-sensor messages counted as undecodable')
    check(rej + ooo > 0, 'NaN samples refused (rejected, or older than the last)')
    check(badcmd > 0, 'commands with a NaN window counted')
    check(steps > 0, 'the time steps went on')
    check(cals == 1, 'the one good command calibrated the hand among the hostile ones')
elif case == 'batched':
    conf = os.path.join(src, 'configs', 'glove16.conf')
    names = re.findall(r'^sensor = (\w+)', open(conf).read(), re.M)
    check(len(names) == 16, f'glove16.conf has 16 segments ({names})')
    d = os.path.join(tmp, 'log')
    os.makedirs(d)
    lg = Proc([os.path.join(BIN, 'ht-logger'), '--dir', d, '--session-id', 's'], env=env, name='ht-logger')
    log = os.path.join(d, 's.lcm')
    p = Proc([os.path.join(BIN, 'ht-hand'), '--config', conf], env=env, name='ht-hand')
    end = time.monotonic() + 60
    while 'waiting for HAND_CALIBRATE' not in p.output() or not os.path.exists(log):
        if time.monotonic() > end or p.p.poll() is not None or lg.p.poll() is not None:
            fail(f'ht-hand or ht-logger did not start: {p.output()[-500:]!r} {lg.output()[-300:]!r}')
        time.sleep(0.05)
    check('batched I/O' in p.output(), 'ht-hand reads udpm:// with the batched receiver by default')
    lc = lcm.LCM(url)
    raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    raw.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    raw.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    dest = ('239.255.76.67', port)
    rnd = random.Random(16)
    t0 = int(time.time() * 1e6)
    K = 300
    n = {'stranger': 0, 'junk': 0, 'bad': 0, 'frag': 0, 'big': 0}
    lc.publish('HAND_CALIBRATE', cmd(0.0, 0.5))  # pose-only: the samples below are all still
    for k in range(K):
        for name in names:
            lc.publish('IMU_' + name, sample(name, k, t0=t0))
        if k % 10 == 0:
            lc.publish('IMU_STRANGER', sample('STRANGER', k, t0=t0))  # a sensor on no segment
            n['stranger'] += 1
        if k % 10 == 3:
            lc.publish('IMU_' + names[k % 16], bytes(rnd.getrandbits(8) for _ in range(rnd.randrange(1, 200))))
            n['junk'] += 1
        if k % 25 == 5:
            raw.sendto(b'NOTLCM' + bytes(rnd.getrandbits(8) for _ in range(40)), dest)  # not LCM
            raw.sendto(struct.pack('>II', 0x4c433032, k) + b'IMU_HAND', dest)  # LC02, channel without NUL
            n['bad'] += 2
        if k % 25 == 7:
            raw.sendto(struct.pack('>IIIIHH', 0x4c433033, 1000 + k, 3000, 0, 0, 3) + b'IMU_HAND\0' + b'x' * 900, dest)
            n['frag'] += 1
        if k % 100 == 9:
            raw.sendto(struct.pack('>II', 0x4c433032, 2000 + k) + b'IMU_HAND\0' + b'y' * 5000, dest)  # > 4 KiB
            n['big'] += 1
        time.sleep(0.01)
        if p.p.poll() is not None:
            fail(f'ht-hand exited: {p.output()[-500:]!r}')
    time.sleep(1.0)
    rc = p.stop(signal.SIGTERM, timeout=20)
    out = p.output()
    check(rc == 0, f'ht-hand exits 0 on SIGTERM (got {rc})')
    m = re.search(r'stopping: (\d+) messages in, (\d+) undecodable, (\d+) of unknown sensors, (\d+) rejected, '
                  r'(\d+) out of order, (\d+) ahead, (\d+) steps \((\d+) skipped\), (\d+) HAND_JOINTS, (\d+) stale segment '
                  r'outputs, (\d+) calibrations \((\d+) failed', out)
    check(m is not None, f'ht-hand printed its counters ({out[-600:]!r})')
    n_in, undec, unknown, rej, ooo, ahead, steps, skipped, pub, stale, cals, cfail = (int(x) for x in m.groups())
    b = re.search(r'batched I/O: (\d+) datagrams in (\d+) reads \((\d+) on other channels, (\d+) fragments, (\d+) bad, '
                  r'(\d+) truncated, (\d+) from other hosts dropped\), (\d+) dropped by the kernel, (\d+) left unprocessed', out)
    check(b is not None, f'ht-hand printed its receiver counters ({out[-600:]!r})')
    dgrams, reads, other, frags, bad, trunc, foreign, kdrop, unproc = (int(x) for x in b.groups())
    print(f'ht-hand: {n_in} in ({undec} undecodable, {unknown} unknown), {steps} steps, {pub} HAND_JOINTS; '
          f'receiver: {dgrams} datagrams in {reads} reads, {other} other, {frags} fragments, {bad} bad, {trunc} truncated, '
          f'{kdrop} kernel drops')
    check(kdrop == 0 and unproc == 0, f'the kernel dropped no datagram (4 MiB buffer, 100 Hz real time; {kdrop}), '
          f'none left unprocessed at the stop ({unproc})')
    want = 16 * K + n['stranger'] + n['junk'] + 1
    check(n_in == want, f'every message counted in exactly once: {n_in} == {want} (16 x {K} samples, '
          f'{n["stranger"]} unknown-sensor, {n["junk"]} junk, 1 command)')
    check(unknown == n['stranger'], f'unknown-sensor samples counted ({unknown} == {n["stranger"]})')
    check(undec == n['junk'], f'junk payloads, and only they, undecodable ({undec} == {n["junk"]}): no sample '
          'handed over under another channel')
    check(rej == 0 and ooo == 0 and ahead == 0, f'no sample refused, out of order or ahead ({rej}, {ooo}, {ahead})')
    check(bad == n['bad'] and frags == n['frag'] and trunc == n['big'],
          f'raw datagrams counted by kind: bad {bad} == {n["bad"]}, fragments {frags} == {n["frag"]}, '
          f'truncated {trunc} == {n["big"]}')
    check(dgrams == n_in + other + bad + frags + trunc, f'every datagram accounted for ({dgrams} == {n_in} in + '
          f'{other} other + {bad} + {frags} + {trunc})')
    check(cals == 1 and cfail == 0 and pub > 0 and stale == 0,
          f'calibrated once, {pub} HAND_JOINTS, no stale segment output ({stale})')
    lg.stop(signal.SIGTERM, timeout=20)
    joints, imu = [], {}
    for ev in lcm.EventLog(log, 'r'):
        if ev.channel == 'HAND_JOINTS':
            joints.append((len(ev.data), hand_joints_t.decode(ev.data)))
        elif ev.channel.startswith('IMU_'):
            imu[ev.channel] = imu.get(ev.channel, 0) + 1
    check(len(joints) == pub, f'the logger has every HAND_JOINTS ht-hand published ({len(joints)} == {pub})')
    big = min(ln for ln, _ in joints) + 8 + len('HAND_JOINTS') + 1
    check(big > 1400, f'a 16-segment HAND_JOINTS is larger than one short datagram ({big} bytes)')
    bad_j = [(jm.utime, check_joints(jm)) for _, jm in joints if jm.n_segments != 16 or check_joints(jm)]
    check(not bad_j, f'every logged HAND_JOINTS whole: 16 segments, consistent ({bad_j[:3]})')
    check(all(jm.segment[i] for _, jm in joints for i in range(16)) and list(joints[0][1].sensor) == names,
          'segments named, sensors in the config\'s order')
else:
    fail(f'unknown case {case}')
print('PASS')
