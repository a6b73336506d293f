#!/usr/bin/env python3
"""ht-viewer against hostile and broken input, over real multicast and from logs.

usage: viewer_robust_test.py CASE UDP_PORT HTTP_PORT    (HT_BIN, PYTHONPATH set by ctest)
  junk    every shape of bad datagram, then good ones: the bad ones counted, the receiver alive,
          the pose moving; the stream stopped: each sensor reported stale (over /state and the
          WebSocket); the JSON stays strict JSON (no NaN from a hostile quaternion)
  origin  the WebSocket answers the viewer's own origins only (and --allow-origin); a foreign
          Host header (DNS rebinding) is refused too
  replay  --log of a log that is not in time order (late estimates, a time stamp an hour ahead,
          an undecodable event): played to the end at the log's pace, the newest estimate shown
"""
import asyncio, json, math, os, socket, struct, subprocess, sys, tempfile, time, urllib.request, urllib.error
import http.client

import lcm
from ht import hand_pose_t, orient_t, driver_status_t

BIN = os.environ['HT_BIN']
case, udp_port, http_port = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
URL = f'udpm://239.255.76.67:{udp_port}?ttl=0'
GROUP = ('239.255.76.67', udp_port)
failures = []


def check(ok, what):
    print(('ok: ' if ok else 'FAIL: ') + what, flush=True)
    if not ok:
        failures.append(what)


def strict_json(b):
    def no_const(c):
        raise ValueError(f'{c} is not JSON')
    return json.loads(b, parse_constant=no_const)


def state(port=http_port, host=None):
    req = urllib.request.Request(f'http://127.0.0.1:{port}/state', headers={'Host': host} if host else {})
    with urllib.request.urlopen(req, timeout=5) as r:
        return strict_json(r.read())


def start_viewer(*args, port=http_port):
    p = subprocess.Popen([f'{BIN}/ht-viewer', '--port', str(port), '--lcm-url', URL, *args],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    for _ in range(300):
        try:
            st = state(port)
            if '--log' in args or st['receiver']['running']:  # live: subscribed
                return p
            time.sleep(0.1)
        except Exception:
            if p.poll() is not None:
                break
            time.sleep(0.1)
    print(p.stderr.read() if p.poll() is not None else '(still starting)')
    sys.exit('FAIL: the viewer did not start')


def stop_viewer(v):
    """SIGTERM, then the viewer must exit 0 within 20 s (a loaded machine); else it is killed, so that no
    viewer is left on the port for the next test, and that is a failure. Returns its stderr."""
    t0 = time.monotonic()
    v.terminate()
    try:
        err = v.communicate(timeout=20)[1]
    except subprocess.TimeoutExpired:
        v.kill()
        err = v.communicate()[1]
        check(False, f'the viewer exits within 20 s of SIGTERM (killed after {time.monotonic() - t0:.1f} s)')
        return err
    check(v.returncode == 0, f'the viewer exits 0 on SIGTERM (rc {v.returncode}, {time.monotonic() - t0:.1f} s): {err[-500:]}')
    return err


def wait_for(pred, timeout, port=http_port):
    t_end = time.monotonic() + timeout
    st = state(port)
    while not pred(st) and time.monotonic() < t_end:
        time.sleep(0.05)
        st = state(port)
    return st


def orient(sensor, seq, angle, q=None):
    m = orient_t()
    m.utime, m.device_utime, m.seq, m.sensor, m.mode = int(time.time() * 1e6), -1, seq, sensor, 'robust'
    m.q_wxyz = q if q is not None else [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]
    m.flags = orient_t.FLAG_VALID
    return m.encode()


def angle_deg(a, b):
    return 2 * math.degrees(math.acos(min(1.0, abs(sum(x * y for x, y in zip(a, b))))))


def lc02(channel, payload, seqno=0):
    return b'LC02' + struct.pack('>I', seqno) + channel + b'\0' + payload


def ws_get(origin, port=http_port, ack=True, n=1):
    """Opens the WebSocket with this Origin; returns the first n states, or raises."""
    from websockets.asyncio.client import connect

    async def go():
        hdr = {'Origin': origin} if origin else {}
        async with connect(f'ws://127.0.0.1:{port}/ws', additional_headers=hdr, open_timeout=10) as ws:
            out = []
            for _ in range(n):
                out.append(strict_json(await asyncio.wait_for(ws.recv(), 10)))
                if ack:
                    await ws.send('ack')
            return out
    return asyncio.run(go())


def case_junk():
    v = start_viewer('--stale-s', '1.0')
    lc = lcm.LCM(URL)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    try:
        for k in range(20):
            lc.publish('ORIENT_HAND', orient('HAND', k, 0.01 * k))
            lc.publish('ORIENT_INDEX', orient('INDEX', k, 0.0))
            time.sleep(0.005)
        st = wait_for(lambda s: s['sensors'].get('HAND', {}).get('seq') == 19, 10)
        check(st['sensors'].get('HAND', {}).get('seq') == 19, f"good messages arrive (HAND seq {st['sensors'].get('HAND', {}).get('seq')})")
        # shapes liblcm itself may drop (not LCM, truncated headers, bad channels, bogus fragments):
        # the viewer must survive them whatever liblcm does
        odd = [b'', b'L', b'LC0', b'LC02', b'LC02\0\0\0\1', b'LC02\0\0\0\1ORIENT_HAND',  # no NUL
               os.urandom(200), b'\xff' * 1400, b'LC03' + os.urandom(40),
               b'LC03' + struct.pack('>IIIHH', 7, 100000, 0, 0, 3) + b'ORIENT_HAND\0' + os.urandom(50),
               lc02(b'ORIENT_\xff\xfe', os.urandom(9)), lc02(b'ORIENT_' + b'X' * 300, os.urandom(9)),
               lc02(b'', os.urandom(9))]
        def survive(datagrams, seq):
            """Sends them, then a good message, repeated until a running receiver has it."""
            for d in datagrams:
                tx.sendto(d, GROUP)
                time.sleep(0.02)
            t_end = time.monotonic() + 60
            while time.monotonic() < t_end:
                lc.publish('ORIENT_HAND', orient('HAND', seq, 0.01 * seq))
                time.sleep(0.2)
                st = state()
                if st['receiver']['running'] and st['sensors']['HAND']['seq'] == seq:
                    break
            return st
        # liblcm 1.3-1.5 reads the channel of an LC02 datagram with strlen() past the datagram's end
        # when it has no NUL (a bare 8-byte header too), into older datagrams in its ring buffer; when
        # that finds a subscribed name it hands on a payload of a negative size and the process dies
        # of SIGSEGV. Whether it does depends on what the ring held: the viewer restarts its receiver.
        crashers = [odd.pop(5), odd.pop(4)]
        st = survive(odd, 20)
        check(st['receiver']['running'] and st['sensors']['HAND']['seq'] == 20 and st['receiver']['restarts'] == 0,
              f"the receiver survives {len(odd)} malformed datagrams ({st['receiver']})")
        st = survive(crashers, 21)
        r = st['receiver']['restarts']
        check(st['receiver']['running'] and st['sensors']['HAND']['seq'] == 21 and r <= len(crashers),
              f"LC02 datagrams without a NUL in the channel: the receiver runs, restarted {r} times ({st['receiver']})")
        st = survive(odd, 22)
        check(st['receiver']['running'] and st['sensors']['HAND']['seq'] == 22 and st['receiver']['restarts'] == r,
              f"and survives the others again ({st['receiver']})")
        bad0 = st['bad']
        # well-formed LCM datagrams on subscribed channels whose payload is not the type: every one
        # reaches the viewer's handler and must be counted as bad and skipped
        hostile = [lc02(b'ORIENT_ZZZ', os.urandom(9)),   # the datagram: 9 junk bytes
                   lc02(b'ORIENT_HAND', b''),
                   lc02(b'ORIENT_HAND', orient('HAND', 999, 0)[:-3]),            # truncated
                   lc02(b'ORIENT_HAND', b'\0' * 8 + orient('HAND', 999, 0)[8:]),  # bad fingerprint
                   lc02(b'ORIENT_HAND', orient('HAND', 999, 0, q=[float('nan'), 0, 0, 0])),
                   lc02(b'ORIENT_HAND', orient('HAND', 999, 0, q=[0.0, 0, 0, 0])),
                   lc02(b'ORIENT_HAND', orient('HAND', 999, 0, q=[float('inf'), 0, 0, 1])),
                   lc02(b'FILTER_DIAG_HAND', os.urandom(40)), lc02(b'DRIVER_STATUS_HAND', os.urandom(40)),
                   lc02(b'HAND_POSE', os.urandom(3)), lc02(b'ORIENT_HAND', os.urandom(1300))]
        for d in hostile:
            tx.sendto(d, GROUP)
        st = wait_for(lambda s: s['bad'] - bad0 >= len(hostile), 10)
        time.sleep(0.3)  # and no more than those
        st = state()
        check(st['bad'] - bad0 == len(hostile),
              f"{len(hostile)} undecodable messages on subscribed channels counted ({st['bad'] - bad0} bad counted, "
              f"{len(odd)} other malformed datagrams sent; last: {st['last_bad']!r})")
        check(st['bad_by_channel'].get('ORIENT_ZZZ') == 1, f"counted by channel: {st['bad_by_channel']}")
        check(st['receiver']['running'], f"the receiver thread runs ({st['receiver']})")
        q_before = st['sensors']['HAND']['q']
        for k in range(23, 120):
            lc.publish('ORIENT_HAND', orient('HAND', k, 0.01 * k))
            time.sleep(0.002)
        st = wait_for(lambda s: s['sensors']['HAND']['seq'] == 119, 10)
        moved = angle_deg(q_before, st['sensors']['HAND']['q'])
        check(st['sensors']['HAND']['seq'] == 119 and moved > 50,
              f"after the junk the pose moves again (seq {st['sensors']['HAND']['seq']}, {moved:.1f} deg)")
        check(not st['sensors']['HAND']['stale'], f"HAND is live (age {st['sensors']['HAND']['age_s']} s)")
        check(st['sensors']['INDEX']['n'] == 20, f"INDEX counted its 20 estimates only ({st['sensors']['INDEX']['n']}, seq {st['sensors']['INDEX']['seq']})")
        # the stream stops: stale past --stale-s
        time.sleep(1.6)
        st = state()
        h = st['sensors']['HAND']
        check(h['stale'] and h['age_s'] >= 1.5, f"stream stopped: HAND reported stale (age {h['age_s']} s)")
        w = ws_get(f'http://127.0.0.1:{http_port}')[0]
        check(w['sensors']['HAND']['stale'] and w['sensors']['INDEX']['stale'] and w['bad'] == st['bad'],
              f"the WebSocket says the same (HAND age {w['sensors']['HAND']['age_s']} s, bad {w['bad']})")
        lc.publish('ORIENT_HAND', orient('HAND', 120, 1.3))
        st = wait_for(lambda s: s['sensors']['HAND']['seq'] == 120, 10)
        check(not st['sensors']['HAND']['stale'], 'fresh again when the stream resumes')
        # a secondary mode (ORIENT_<SENSOR>_<MODE>) does not move the pose, even one ahead of the primary
        # (the primary's datagram of that seq lost or late): the primary is shown, and its next estimate
        lc.publish('ORIENT_HAND_GMV', orient('HAND', 121, 2.5))
        lc.publish('ORIENT_INDEX', orient('INDEX', 20, 0.0))  # a marker: sent after it, on the same socket
        st = wait_for(lambda s: s['sensors']['INDEX']['seq'] == 20, 10)
        h = st['sensors']['HAND']
        shown = angle_deg(h['q'], orient_t.decode(orient('HAND', 120, 1.3)).q_wxyz)
        check(st['sensors']['INDEX']['seq'] == 20 and h['seq'] == 120 and shown < 0.5,
              f"ORIENT_HAND_GMV does not replace ORIENT_HAND's pose (seq {h['seq']}, {shown:.1f} deg from the primary)")
        lc.publish('ORIENT_HAND', orient('HAND', 121, 0.7))
        st = wait_for(lambda s: s['sensors']['HAND']['seq'] == 121, 10)
        shown = angle_deg(st['sensors']['HAND']['q'], orient_t.decode(orient('HAND', 121, 0.7)).q_wxyz)
        check(st['sensors']['HAND']['seq'] == 121 and shown < 0.5,
              f"the primary's estimate of that seq is shown ({shown:.1f} deg from it)")
        # HAND_POSE: the flexion the page lists is in degrees (the message carries radians)
        hp = hand_pose_t()
        hp.mode, hp.q_hand_wxyz, hp.q_index_wxyz, hp.q_index_rel_hand_wxyz = 'robust', [1, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]
        hp.flexion_rad, hp.valid = 0.5, True
        lc.publish('HAND_POSE', hp.encode())
        st = wait_for(lambda s: (s.get('pose') or {}).get('flexion_deg') is not None, 10)
        fx = (st.get('pose') or {}).get('flexion_deg')
        check(fx is not None and abs(fx - math.degrees(0.5)) < 1e-9,
              f"HAND_POSE flexion 0.5 rad shown as {fx} deg (want {math.degrees(0.5):.4f})")
        check(v.poll() is None, 'the viewer is still running')
    finally:
        stop_viewer(v)


def case_origin():
    v = start_viewer()
    try:
        for o in (f'http://127.0.0.1:{http_port}', f'http://localhost:{http_port}', None):
            try:
                check(len(ws_get(o)) == 1, f'WebSocket with Origin {o} accepted')
            except Exception as e:
                check(False, f'WebSocket with Origin {o} accepted ({e})')
        for o in ('http://evil.example', f'http://127.0.0.1:{http_port + 1}', 'null', f'http://localhost.evil.example:{http_port}'):
            try:
                ws_get(o)
                check(False, f'WebSocket with Origin {o} refused (it was accepted)')
            except Exception as e:
                check('403' in str(e), f'WebSocket with Origin {o} refused ({e})')
        try:
            state(host=f'evil.example:{http_port}')
            check(False, 'a foreign Host header (DNS rebinding) is refused (it was answered)')
        except urllib.error.HTTPError as e:
            check(e.code == 403, f'a foreign Host header (DNS rebinding) is refused ({e.code})')
        check(state()['refused_requests'] == 5, f"refusals counted ({state()['refused_requests']})")
        # without acks the server sends one state a second; with acks as fast as they are taken
        t0 = time.monotonic(); ws_get(None, ack=True, n=15); fast = time.monotonic() - t0
        t0 = time.monotonic(); ws_get(None, ack=False, n=3); slow = time.monotonic() - t0
        check(fast < 5 and slow > 1.5, f'flow control: 15 acknowledged states in {fast:.2f} s, 3 unacknowledged in {slow:.2f} s')
        # the static files are served from the viewer's folder and nothing outside it
        def http_status(path):
            c = http.client.HTTPConnection('127.0.0.1', http_port, timeout=10)
            try:
                c.request('GET', path)  # sent as it is: no client-side normalisation of '..'
                r = c.getresponse()
                r.read()
                return r.status
            finally:
                c.close()
        # a keep-alive client (one HTTPConnection, as Node's fetch and browsers pool them) gets every
        # answer: the server closes after each response and must say so (without "Connection: close"
        # every second request on the connection failed: RemoteDisconnected; "fetch failed" in browser_viewer)
        c = http.client.HTTPConnection('127.0.0.1', http_port, timeout=10)
        answers = []
        for _ in range(4):
            try:
                c.request('GET', '/state')
                r = c.getresponse()
                r.read()
                answers.append(r.status)
            except Exception as e:  # noqa: BLE001 - what the client met is the result
                answers.append(type(e).__name__)
        c.close()
        check(answers == [200] * 4, f'4 requests on one keep-alive connection all answered: {answers}')
        got = {p: http_status(p) for p in ('/', '/../viewer.py', '/static/../../viewer.py', '/../../../../../../etc/passwd')}
        check(got['/'] == 200 and all(s == 404 for p, s in got.items() if p != '/'),
              f'the page is served, no file outside the static folder is: {got}')
    finally:
        stop_viewer(v)
    v = start_viewer('--allow-origin', 'http://lab-pc.example:9000', port=http_port + 1)
    try:
        check(len(ws_get('http://lab-pc.example:9000', port=http_port + 1)) == 1, '--allow-origin adds an origin')
        try:
            ws_get('http://evil.example', port=http_port + 1)
            check(False, 'and only that one')
        except Exception as e:
            check('403' in str(e), 'and only that one')
    finally:
        stop_viewer(v)


def case_replay():
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, 'unordered.lcm')
    log = lcm.EventLog(path, 'w')
    t0 = 1_700_000_000_000_000
    n, events, swapped = 200, [], 0
    for k in range(n):  # 100 Hz for 2 s: the HAND turns 0.01 rad per estimate
        events.append((t0 + k * 10_000, 'ORIENT_HAND', orient('HAND', k, 0.01 * k)))
    for k in range(5, n - 5, 20):  # an estimate logged before the one before it (time stamps as logged)
        events[k], events[k + 1] = events[k + 1], events[k]
        swapped += 1
    ds = driver_status_t(); ds.sensor, ds.port, ds.firmware, ds.hardware, ds.last_error = 'HAND', '/dev/x', '', '', ''
    ds.state, ds.measured_rate_hz = 2, 100.0
    events.insert(100, (t0 + 3600 * 1_000_000, 'DRIVER_STATUS_HAND', ds.encode()))  # a clock an hour ahead
    events.insert(50, (t0 + 500_000, 'ORIENT_HAND', os.urandom(9)))  # undecodable
    for ts, ch, data in events:
        log.write_event(ts, ch, data)
    log.close()
    v = start_viewer('--log', path)
    try:
        t_start = time.monotonic()
        st = state()
        check(st['source'] == 'unordered.lcm', f"serves a replay of the log ({st['source']})")
        mid = wait_for(lambda s: s['sensors'].get('HAND', {}).get('seq', -1) >= 60, 10)
        seq_mid, t_mid = mid['sensors']['HAND']['seq'], time.monotonic() - t_start
        st = wait_for(lambda s: s['replay']['done'], 20)
        took = time.monotonic() - t_start
        h = st['sensors'].get('HAND', {})
        check(st['replay']['done'], f"played to the end in {took:.1f} s (a 2 s log with a time stamp an hour ahead): "
                                    f"{st['replay']}")
        check(seq_mid < n - 1 and 1.0 < took < 10, f'at the log\'s pace (seq {seq_mid} at {t_mid:.1f} s, end at {took:.1f} s)')
        check(st['replay']['jumps'] == 2, f"the hour's jump out and back not waited for ({st['replay']['jumps']} jumps)")
        check(h.get('seq') == n - 1 and angle_deg(h['q'], [math.cos(0.995), 0, 0, math.sin(0.995)]) < 1e-6,
              f"the newest estimate is shown at the end (seq {h.get('seq')})")
        check(st['late'] == swapped and h['n'] == n - swapped,
              f"{swapped} late estimates skipped, not shown over newer ones (late {st['late']}, shown {h.get('n')})")
        check(st['bad'] == 1 and h.get('rate_hz') == 100.0, f"the undecodable event counted ({st['bad']}), the rest played")
        check(v.poll() is None, 'the viewer keeps serving after the end')
    finally:
        stop_viewer(v)
    # a damaged log: cut in the middle of a record
    data = open(path, 'rb').read()
    cut = os.path.join(tmp, 'cut.lcm')
    open(cut, 'wb').write(data[:len(data) // 2 + 7])
    v = start_viewer('--log', cut, '--speed', '20')
    try:
        st = wait_for(lambda s: s['replay']['done'], 20)
        check(st['replay']['done'] and st['sensors'].get('HAND', {}).get('seq', -1) > 50 and v.poll() is None,
              f"a truncated log: played up to the cut, the viewer keeps serving ({st['replay']})")
    finally:
        stop_viewer(v)
    # damage in the middle (liblcm's reader ends at the first bad header, and raises on a channel that is
    # not UTF-8): a header whose channel length is 5000, an event on a non-UTF-8 channel, then the rest
    half = os.path.join(tmp, 'half.lcm')
    w = lcm.EventLog(half, 'w', overwrite=True)
    for ts, ch, d in events[:len(events) // 2]:
        w.write_event(ts, ch, d)
    w.close()
    rest = os.path.join(tmp, 'rest.lcm')
    w = lcm.EventLog(rest, 'w', overwrite=True)
    for ts, ch, d in events[len(events) // 2:]:
        w.write_event(ts, ch, d)
    w.close()
    fake = struct.pack('>IqqII', 0xEDA1DA01, 0, t0, 5000, 10) + b'x' * 20
    bad_ch = b'ORIENT_\xff\xfe'
    odd = struct.pack('>IqqII', 0xEDA1DA01, 0, t0, len(bad_ch), 4) + bad_ch + b'abcd'
    dmg = os.path.join(tmp, 'damaged.lcm')
    open(dmg, 'wb').write(open(half, 'rb').read() + fake + odd + open(rest, 'rb').read())
    v = start_viewer('--log', dmg, '--speed', '20')
    try:
        st = wait_for(lambda s: s['replay']['done'], 20)
        check(st['replay']['done'] and st['sensors'].get('HAND', {}).get('seq', -1) == n - 1 and not st['replay']['error']
              and 'damaged place' in st['replay'].get('damage', '') and 'not UTF-8' in st['replay'].get('damage', '')
              and v.poll() is None,
              f"a log damaged in the middle: played past the damage to the end, the damage reported ({st['replay']})")
    finally:
        stop_viewer(v)


{'junk': case_junk, 'origin': case_origin, 'replay': case_replay}[case]()
print('FAIL' if failures else 'PASS', f'{case}: {len(failures)} failures')
sys.exit(1 if failures else 0)
