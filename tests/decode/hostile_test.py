#!/usr/bin/env python3
"""Issue 12: hostile LCM messages against the real processes over real multicast.

usage: hostile_test.py CASE PORT
  filter-batched, filter-lcm  hostile IMU_HAND datagrams (the issue's, negative and huge string
                              lengths, truncated, wrong fingerprint, junk after a valid fingerprint,
                              a string without its NUL) to a running ht-filter: it survives, counts
                              each one (its "undecodable" count), and filters the next good sample
  logger-batched, logger-lcm  the same and more (ORIENT_, DRIVER_STATUS_, HT_SESSION with a huge
                              count) to ht-logger: it survives, logs every event byte for byte,
                              counts the undecodable ones it follows
  offline                     the same events inside a log: ht-filter-offline (as ./ht replay runs
                              it) survives, says how many it skipped, filters the rest
  table-flood                 ht-filter --sensor HAND: 70 other names and 64 samples of one 70-character
                              name, then HAND is still filtered; counters exact
  table-expire                ht-filter without configured sensors: 64 names fill the table, HAND is
                              refused, the silent slots expire, then HAND is filtered; a name that
                              comes back gets a fresh filter and says so
"""
import os, random, re, signal, socket, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pty'))
from harness import BIN, Bus, Proc, check, fail
import lcm
from ht import imu_t, orient_t, driver_status_t, session_t

case, port = sys.argv[1], int(sys.argv[2])
GROUP = '239.255.76.67'
url = f'udpm://{GROUP}:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix=f'ht-decode-{case}-')

sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
seqno = 0


def send(channel, payload):
    """One LCM short datagram (LC02, seqno, channel, NUL, payload), as any host may send it."""
    global seqno
    sock.sendto(struct.pack('>II', 0x4C433032, seqno) + channel.encode() + b'\0' + payload, (GROUP, port))
    seqno += 1
    time.sleep(0.002)


def imu(sensor, seq):
    m = imu_t()
    m.utime = int(time.time() * 1e6)
    m.device_utime = -1
    m.seq = seq
    m.sensor = sensor
    m.accel_m_s2 = [0.0, 0.0, 9.81]
    m.mag_ut = [20.0, 0.0, -40.0]
    m.has_mag = True
    m.onboard_quat_wxyz = [1.0, 0.0, 0.0, 0.0]
    return m.encode()


def hostile_imu():
    """(name, payload) of every hostile variant of an IMU_HAND message; each fails to decode."""
    good = imu('HAND', 0)
    fp = good[:8]
    at = 8 + 24  # the sensor string's length
    rnd = random.Random(12)
    junk = bytes(rnd.randrange(256) for _ in range(120))
    no_nul = bytearray(good)
    no_nul[at + 4 + 4] = ord('X')  # 'HAND' then 'X' where the NUL is
    return [
        ('issue 12: fingerprint + 200 x 0xff', fp + b'\xff' * 200),
        ('negative string length', good[:at] + struct.pack('>i', -2**31) + good[at + 4:]),
        ('string length -1', good[:at] + struct.pack('>i', -1) + good[at + 4:]),
        ('huge string length', good[:at] + struct.pack('>i', 2**31 - 1) + good[at + 4:]),
        ('zero string length', good[:at] + struct.pack('>i', 0) + good[at + 4:]),
        ('truncated', good[:len(good) // 2]),
        ('wrong fingerprint', bytes([good[0] ^ 0x55]) + good[1:]),
        ('valid fingerprint, junk', fp + junk),
        ('string without its NUL', bytes(no_nul)),
    ]


def stop_output(p):
    rc = p.stop(signal.SIGTERM, 10)
    out = p.output()
    check(rc == 0, f'{p.name} survived and exits 0 after SIGTERM (got {rc}); last lines:\n' + '\n'.join(out.splitlines()[-5:]))
    return out


def counter(out, pattern, what):
    m = re.search(pattern, out)
    if not m:
        fail(f'no "{what}" in the output:\n{out[-3000:]}')
    return int(m.group(1))


def wait_orient(bus, sensor, min_seq, timeout=20):
    return bus.wait_for('ORIENT_' + sensor, lambda o: o.seq >= min_seq, timeout)


def feed_good(sensor, first, n):
    for i in range(first, first + n):
        send('IMU_' + sensor, imu(sensor, i))


def wait_filter_up(bus, sensor, first_seq, timeout=30):
    """Feeds samples of sensor (seq first_seq, first_seq + 1, ...) until the filter answers one: it is
    subscribed then (a fixed sleep was not enough on a loaded machine: what it sent before was lost)."""
    end = time.monotonic() + timeout
    seq = first_seq
    while time.monotonic() < end:
        feed_good(sensor, seq, 1)
        seq += 1
        if bus.wait_for('ORIENT_' + sensor, lambda o: o.seq >= first_seq, 0.2):
            return True
    fail(f'ht-filter did not answer IMU_{sensor} within {timeout} s')


if case.startswith('filter-'):
    io = case.split('-')[1]
    bus = Bus(url, {'ORIENT_HAND': orient_t})
    p = Proc([os.path.join(BIN, 'ht-filter'), '--io', 'batched' if io == 'batched' else 'lcm', '--lcm-url', url],
             env=env, name='ht-filter')
    time.sleep(0.5)
    # the filter is up and filtering
    for tries in range(50):
        feed_good('HAND', tries, 1)
        if bus.wait_for('ORIENT_HAND', lambda o: True, 0.2):
            break
    check(wait_orient(bus, 'HAND', 0, 5) is not None, 'ht-filter publishes ORIENT_HAND for good samples')
    bad = hostile_imu()
    for k, (name, payload) in enumerate(bad):
        send('IMU_HAND', payload)
        time.sleep(0.1)
        check(p.p.poll() is None, f'ht-filter alive after "{name}"')
        feed_good('HAND', 1000 + k, 1)  # the next good message is filtered
        check(wait_orient(bus, 'HAND', 1000 + k, 10) is not None, f'ORIENT_HAND for the good sample after "{name}"')
    out = stop_output(p)
    n = counter(out, r'(\d+) undecodable', 'undecodable')
    check(n == len(bad), f'ht-filter counted {n} undecodable messages (sent {len(bad)})')
    check('does not decode as ht_imu_t' in out, 'ht-filter warned about them')
    bus.close()

elif case.startswith('logger-'):
    io = case.split('-')[1]
    d = os.path.join(tmp, 'log')
    os.makedirs(d)
    p = Proc([os.path.join(BIN, 'ht-logger'), '--dir', d, '--session-id', 's', '--io', io, '--lcm-url', url],
             env=env, name='ht-logger')
    log = os.path.join(d, 's.lcm')
    end = time.monotonic() + 30  # the logger subscribes, then creates its file: then it is listening
    while not os.path.exists(log) and time.monotonic() < end and p.p.poll() is None:
        time.sleep(0.02)
    check(os.path.exists(log), 'ht-logger started (its file exists)')
    sent = []
    bad = hostile_imu()
    for name, payload in bad:
        for ch in ('IMU_HAND', 'ORIENT_HAND', 'DRIVER_STATUS_HAND'):
            send(ch, payload)
            sent.append((ch, payload))
    # other types, each hostile: a driver status with a negative string length, a session
    # with a huge and a negative sensor count, and a channel nobody decodes
    ds = driver_status_t()
    ds.sensor, ds.port, ds.firmware, ds.hardware, ds.last_error = 'HAND', '/dev/x', 'f', 'h', ''
    g = ds.encode()
    hostile_ds = g[:16] + struct.pack('>i', -5) + g[20:]
    s = session_t()
    s.session_id, s.version, s.config, s.n_sensors, s.sensors, s.serial_numbers = 'i', 'v', 'c', 1, ['HAND'], [1]
    s.protocols = [2]
    g = s.encode()
    at = 8 + 8 + 6 + 6 + 6
    extra = [('DRIVER_STATUS_HAND', hostile_ds),
             ('HT_SESSION', g[:at] + struct.pack('>i', 2**31 - 1) + g[at + 4:]),
             ('HT_SESSION', g[:at] + struct.pack('>i', -1) + g[at + 4:]),
             ('SOMETHING_ELSE', b'\xff' * 200)]
    for ch, payload in extra:
        send(ch, payload)
        sent.append((ch, payload))
    check(p.p.poll() is None, 'ht-logger alive after every hostile message')
    good = [('IMU_HAND', imu('HAND', i)) for i in range(5)]
    for ch, payload in good:
        send(ch, payload)
    time.sleep(1.0)
    out = stop_output(p)
    logged = [(ev.channel, ev.data) for ev in lcm.EventLog(log, 'r') if ev.channel not in ('HT_SESSION', 'LOGGER_STATUS')
              or ev.data in [x[1] for x in extra]]
    want = sent + good
    check(logged == want, f'every event is in the log byte for byte, good ones after the hostile '
                          f'({len(logged)} logged, {len(want)} sent)')
    decoded = len(bad) * 3 + 1  # IMU_, ORIENT_, DRIVER_STATUS_ are decoded to follow seq / sensors
    n = counter(out, r'(\d+) undecodable \(logged\)', 'undecodable (logged)')
    check(n == decoded, f'ht-logger counted {n} undecodable events (sent {decoded} on the channels it decodes)')
    rec = counter(out, r'(\d+) events received', 'events received')
    wr = counter(out, r'received, (\d+) written', 'written')
    check(rec == wr, f'received = written ({rec})')
    check('IMU_HAND: an event that does not decode as ht.imu_t' in out,
          'ht-logger warned about them (once a second at most)')

elif case == 'offline':
    log = os.path.join(tmp, 'hostile.lcm')
    w = lcm.EventLog(log, 'w', overwrite=True)
    t0 = int(time.time() * 1e6)
    bad = hostile_imu()
    n_good = 0
    for i in range(400):
        m = imu_t.decode(imu('HAND', i))
        m.utime = t0 + i * 5000
        w.write_event(m.utime, 'IMU_HAND', m.encode())
        n_good += 1
        if i % 40 == 20:
            name, payload = bad[(i // 40) % len(bad)]
            w.write_event(m.utime + 1, 'IMU_HAND', payload)
            w.write_event(m.utime + 2, 'ORIENT_HAND', payload)
    w.close()
    n_bad = 10
    out_log = os.path.join(tmp, 'hostile.replay.lcm')
    r = subprocess.run([os.path.join(BIN, 'ht-filter-offline'), '--compare', '-l', out_log, '--mode', 'robust',
                        '--no-progress', log], capture_output=True, text=True, timeout=120)
    check(r.returncode >= 0, f'ht-filter-offline --compare survives the hostile events (rc {r.returncode}): {r.stderr[-500:]}')
    check(r.returncode == 0, f'ht-filter-offline exits 0 (got {r.returncode})')
    m = re.search(r'(\d+) IMU_\* events did not decode as ht.imu_t and were skipped', r.stderr)
    check(m is not None and int(m.group(1)) == n_bad, f'it says how many IMU_* events it skipped ({m and m.group(1)}, wrote {n_bad})')
    m = re.search(r'(\d+) ORIENT_\* events did not decode as ht.orient_t and were not compared', r.stderr)
    check(m is not None and int(m.group(1)) == n_bad, f'and how many ORIENT_* events it could not compare ({m and m.group(1)})')
    n_orient = sum(1 for ev in lcm.EventLog(out_log, 'r') if ev.channel == 'ORIENT_HAND')
    check(n_orient == n_good, f'every good sample filtered ({n_orient} of {n_good})')

elif case in ('table-flood', 'table-expire'):
    bus = Bus(url, {'ORIENT_HAND': orient_t, 'ORIENT_BACK00': orient_t})
    args = [os.path.join(BIN, 'ht-filter'), '--lcm-url', url, '-v']
    args += ['--sensor', 'HAND', '--expire-s', '600'] if case == 'table-flood' else ['--expire-s', '3']
    p = Proc(args, env=env, name='ht-filter')
    # subscribed? (probe seqs far above the ones checked below, so that no check is met by a probe)
    wait_filter_up(bus, 'HAND' if case == 'table-flood' else 'BACK00', 1000)
    long_name = 'L' * 70
    if case == 'table-flood':
        for i in range(64):
            send('IMU_L', imu(long_name, i))
        for i in range(70):
            send(f'IMU_F{i:02d}', imu(f'F{i:02d}', 0))
        feed_good('HAND', 2000, 20)
        check(wait_orient(bus, 'HAND', 2019, 20) is not None, 'HAND still filtered after 70 other names and 64 long-name samples')
        out = stop_output(p)
        check(counter(out, r'(\d+) with a refused name', 'refused name') == 64, 'the 64 long-name samples refused, none truncated')
        check(out.count('longer than 63 characters') == 1, 'the long name warned about once')
        check(counter(out, r'(\d+) for a full sensor table', 'full table') == 70 - 63,
              'table full for exactly the 7 names beyond the 63 free slots (one kept for HAND)')
        check(counter(out, r'stopping: (\d+) sensors', 'sensors') == 64, '64 sensors in the table')
        check(counter(out, r'(\d+) slots expired', 'expired') == 0, 'nothing expired (--expire-s 600)')
    else:
        for i in range(64):
            send(f'IMU_BACK{i:02d}', imu(f'BACK{i:02d}', 0))
        feed_good('HAND', 0, 5)
        time.sleep(1.0)
        check(not bus.get('ORIENT_HAND'), 'HAND refused while 64 other sensors fill the table (no slot kept for it)')
        # the 64 fall silent; HAND keeps trying, once a second
        hand = None
        for i in range(5, 60):
            feed_good('HAND', i, 1)
            hand = bus.wait_for('ORIENT_HAND', lambda o: True, 1.0)
            if hand:
                break
        check(hand is not None, 'HAND filtered once the silent slots expired')
        send('IMU_BACK00', imu('BACK00', 1))
        check(bus.wait_for('ORIENT_BACK00', lambda o: o.seq == 1, 10) is not None, 'BACK00 filtered again when it comes back')
        out = stop_output(p)
        n = counter(out, r'(\d+) slots expired', 'expired')
        check(n == 64, f'64 slots expired ({n})')
        check('sensor BACK00 is back after' in out and 'a fresh filter' in out, 'BACK00 says it starts a fresh filter')
        full = counter(out, r'(\d+) for a full sensor table', 'full table')
        check(full >= 5, f'HAND samples refused for the full table counted ({full})')
    bus.close()
else:
    fail(f'unknown case {case}')
print('PASS')
