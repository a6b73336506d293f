#!/usr/bin/env python3
"""The logger's durability, against a publisher with exact seqs (seqpub).

usage: durability_test.py CASE PORT
  args      bad options are refused before any file exists (channel regex, session id, URL)
  restart   a SIGKILLed logger restarted on the same session keeps the first file and continues in the next
  sigkill   SIGKILL at seeded random moments under 1 kHz: the loss is the last flush period, nothing else
  sigterm   SIGTERM right after the last message loses nothing (the exit flush, not the periodic one)
  rotate    rotation by size and by time: every event exactly once, HT_SESSION first in every file
  counters  LOGGER_STATUS equals the truth: injected seq gaps, a full queue behind a stalled disk
  diskfull  a small tmpfs filled then freed: exact counters, the failure said at once, writing resumes
HT_TEST_SEED (default 20261215) seeds the sigkill moments; HT_TEST_TRIALS (default 5) how many.
"""
import glob, json, os, random, signal, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pty'))
from harness import BIN, Bus, Proc, check, fail, wait_file
from ht import imu_t, logger_status_t, session_t

case, port = sys.argv[1], int(sys.argv[2])
# a receive buffer that holds seconds of the publisher: on a loaded machine the logger's receive thread
# can be kept off the CPU for longer than the default 208 KiB lasts at 1 kHz, and those datagrams
# would be (counted) kernel drops, not what these tests are about
url = f'udpm://239.255.76.67:{port}?ttl=0&recv_buf_size=4194304'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix=f'ht-logger-{case}-')
LOGGER = os.path.join(BIN, 'ht-logger')


ALLOWED_OTHER = 20  # LOGGER_STATUS datagrams (1 Hz) a full socket buffer may drop in a run of a few seconds


def shim_env(stall):
    """The stalled-disk shim preloaded (under ASan: the runtime need not come first for it)."""
    e = dict(env, LD_PRELOAD=os.path.join(BIN, 'ht_stall_shim.so'), HT_STALL_FILE=stall)
    if 'ASAN_OPTIONS' in e:
        e['ASAN_OPTIONS'] += ':verify_asan_link_order=0'
    return e


def read_events(path):
    """Every whole record of a log (tolerant: stops at a cut-short last record): (events, partial_bytes)."""
    data = open(path, 'rb').read()
    off, evs = 0, []
    while off + 28 <= len(data):
        magic, num, ts, clen, dlen = struct.unpack_from('>IqqII', data, off)
        if magic != 0xEDA1DA01 or off + 28 + clen + dlen > len(data):
            break
        evs.append((data[off + 28:off + 28 + clen].decode(), data[off + 28 + clen:off + 28 + clen + dlen]))
        off += 28 + clen + dlen
    return evs, len(data) - off


def session_files(d, sid):
    def index(p):
        b = os.path.basename(p)[len(sid):]
        return 0 if b == '.lcm' else int(b[1:-4])
    return sorted(glob.glob(os.path.join(d, glob.escape(sid) + '*.lcm')), key=index), index


def logged_seqs(d, sid, expect_files=None):
    """seqs of IMU_T0 over all files of the session, checking HT_SESSION first in each and its file_index."""
    files, index = session_files(d, sid)
    if not files:
        fail(f'no log file in {d}')
    seqs, partial, sessions = [], {}, []
    for p in files:
        evs, part = read_events(p)
        partial[os.path.basename(p)] = part
        if not evs or evs[0][0] != 'HT_SESSION':
            fail(f'{p}: the first event is {evs[0][0] if evs else "missing"}, not HT_SESSION')
        s = session_t.decode(evs[0][1])
        if s.file_index != index(p) or s.session_id != sid:
            fail(f'{p}: HT_SESSION says file_index {s.file_index}, session {s.session_id}')
        sessions.append(s)
        seqs += [imu_t.decode(d_).seq for ch, d_ in evs if ch == 'IMU_T0']
    return seqs, partial, sessions, files


def read_record(path):
    out = []
    for line in open(path):
        s, u = line.split()
        out.append((int(s), int(u)))
    return out


def start_logger(d, sid, *extra, env_=None):
    p = Proc([LOGGER, '--dir', d, '--session-id', sid, '-c', 'IMU_.*', *extra], env=env_ or env, name='ht-logger')
    # the file exists once the logger reads the group (it subscribes first)
    if not wait_file(os.path.join(d, sid + '.lcm'), 10):
        fail('the logger did not create its file: ' + p.output())
    return p


def start_logger_next(d, sid, n_files, *extra):
    p = Proc([LOGGER, '--dir', d, '--session-id', sid, '-c', 'IMU_.*', *extra], env=env, name='ht-logger')
    end = time.monotonic() + 10
    while time.monotonic() < end and len(session_files(d, sid)[0]) <= n_files:
        time.sleep(0.01)
    return p


def publish(n, rate, rec, gap_every=0, wait=True):
    args = [os.path.join(BIN, 'seqpub'), url, str(rate), str(n), rec, str(gap_every)]
    if not wait:
        return subprocess.Popen(args, stdout=subprocess.PIPE, env=env)
    r = subprocess.run(args, stdout=subprocess.PIPE, env=env, check=True)
    return r.stdout.decode()


def last_status(bus):
    st = bus.get('LOGGER_STATUS')
    if not st:
        return None
    m = st[-1][1]
    return {k: getattr(m, k) for k in m.__slots__}


def sent_by(pub):
    """What the publisher really sent (a send the kernel refused is not in its record)."""
    out = pub.stdout.read().decode()
    pub.wait()
    return json.loads(out)['sent'], out


def check_invariant(bus):
    """Every LOGGER_STATUS: n_received = n_written + n_write_errors + n_lost_before_writing + n_buffered."""
    st = bus.get('LOGGER_STATUS')
    bad = [m for _, m in st if m.n_received != m.n_written + m.n_write_errors + m.n_lost_before_writing + m.n_buffered]
    check(st and not bad, f'{len(st)} LOGGER_STATUS: received = written + write errors + lost before writing + '
          f'buffered in each' + (f' (not in {len(bad)})' if bad else ''))


def wait_status(bus, pred, timeout=10):
    return bus.wait_for('LOGGER_STATUS', pred, timeout)


if case == 'args':
    d = os.path.join(tmp, 'never')
    for args, what in [(['-c', '('], 'a bad channel regex'), (['--io', 'lcm', '-c', '('], 'a bad channel regex (--io lcm)'),
                       (['--session-id', '../../x'], "a session id with '..'"),
                       (['--session-id', 'a/b'], "a session id with '/'"), (['--session-id', '.hidden'], 'a session id .hidden'),
                       (['--session-id', 'a b'], 'a session id with a space'),
                       (['--lcm-url', 'bogus://x'], 'an unknown LCM provider')]:
        r = subprocess.run([LOGGER, '--dir', d, *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=20)
        out = r.stdout.decode().strip()
        code_ok = r.returncode == 2 if 'bogus' not in args[-1] else r.returncode in (1, 2)
        check(code_ok and out and not os.path.exists(d) and not os.path.exists(os.path.join(tmp, 'x.lcm')),
              f'{what}: exit {r.returncode}, no file or directory created, says: {out.splitlines()[-1] if out else ""}')
    # and a good one still works
    p = start_logger(d, 'ok')
    check(p.stop() == 0, 'a good command line logs and exits 0')

elif case == 'restart':
    bus = Bus(url, {'LOGGER_STATUS': logger_status_t})
    d, sid = os.path.join(tmp, 'r'), 'sess'
    p1 = start_logger(d, sid)
    rec = os.path.join(tmp, 'pub.txt')
    pub = publish(4000, 1000, rec, wait=False)
    time.sleep(1.5)
    t_kill = time.time_ns() // 1000
    p1.p.kill()
    p1.p.wait()
    size_killed = os.path.getsize(os.path.join(d, sid + '.lcm'))
    first_before = read_events(os.path.join(d, sid + '.lcm'))[0]
    p2 = start_logger_next(d, sid, 1)
    t_back = time.time_ns() // 1000
    pub.wait()
    time.sleep(0.2)
    rc = p2.stop()
    out2 = p2.output()
    seqs, partial, sessions, files = logged_seqs(d, sid)
    check([os.path.basename(f) for f in files] == [sid + '.lcm', sid + '.001.lcm'],
          f'the restarted logger continued in a new file: {[os.path.basename(f) for f in files]}')
    ev0, _ = read_events(files[0])
    check(os.path.getsize(files[0]) == size_killed and ev0 == first_before,
          f'the first file is kept as the killed logger left it ({size_killed} bytes, {len(ev0)} events)')
    check(sessions[0].run_first_index == 0 and sessions[1].run_first_index == 1,
          f'HT_SESSION.run_first_index: {sessions[0].run_first_index} in the first file, '
          f'{sessions[1].run_first_index} in the continuation (a restart)')
    check('continuing session sess in a new file' in out2, 'the restarted logger says so on stderr')
    pubs = read_record(rec)
    lost = [s for s, u in pubs if s not in set(seqs)]
    check(len(seqs) == len(set(seqs)) and seqs == sorted(seqs), 'no event twice, in order over both files')
    # what is missing: the killed logger's last flush period and the time until the new one read the group
    inside = [s for s, u in pubs if s in set(lost) and not (t_kill - 600000 <= u <= t_back + 200000)]
    check(not inside, f'{len(lost)} events lost, all between the kill and the restart '
          f'({(t_back - t_kill) / 1000:.0f} ms apart)' + (f'; outside: {inside[:10]}' if inside else ''))
    check(rc == 0, f'the restarted logger exits 0 ({rc})')
    bus.close()

elif case == 'sigkill':
    seed = int(os.environ.get('HT_TEST_SEED', '20261215'))
    trials = int(os.environ.get('HT_TEST_TRIALS', '5'))
    rng = random.Random(seed)
    flush_ms, slack_ms = 100, 400
    worst = 0
    for t in range(trials):
        d, sid = os.path.join(tmp, f'k{t}'), 'k'
        p = start_logger(d, sid, '--flush-ms', str(flush_ms))
        rec = os.path.join(tmp, f'pub{t}.txt')
        pub = publish(3000, 1000, rec, wait=False)
        delay = rng.uniform(0.6, 2.4)
        time.sleep(delay)
        t_kill = time.time_ns() // 1000
        p.p.kill()
        p.p.wait()
        pub.wait()
        seqs, partial, _, _ = logged_seqs(d, sid)
        pubs = read_record(rec)
        before = [(s, u) for s, u in pubs if u < t_kill]
        n_logged = len(seqs)
        # the log is a prefix of what was published: no hole, no duplicate
        if seqs != [s for s, _ in before[:n_logged]]:
            fail(f'trial {t}: the log is not a prefix of the published seqs')
        lost = before[n_logged:]
        lost_ms = (t_kill - lost[0][1]) / 1000 if lost else 0.0
        worst = max(worst, lost_ms)
        print(f'trial {t}: kill at {delay:.2f} s: {len(before)} published before it, {n_logged} logged, '
              f'{len(lost)} lost = the last {lost_ms:.0f} ms; partial record {partial[sid + ".lcm"]} bytes')
        if lost_ms > flush_ms + slack_ms:
            fail(f'trial {t}: {lost_ms:.0f} ms lost, more than flush_ms {flush_ms} + {slack_ms} ms of scheduling slack')
    check(True, f'{trials} SIGKILLs (seed {seed}): at most {worst:.0f} ms lost (flush_ms {flush_ms})')

elif case == 'sigterm':
    bus = Bus(url, {'LOGGER_STATUS': logger_status_t})
    # where the last messages are when SIGTERM comes: in the write buffer (no periodic flush for 60 s), in the
    # socket (read every 200 ms), in the queue (the disk stalled: the writer is blocked until after the signal)
    for k, (flush, extra, stalled) in enumerate([('60000', [], False), ('100', [], False),
                                                 ('60000', ['--batch-us', '100000'], False), ('100', [], True)]):
        what = f'--flush-ms {flush} {" ".join(extra)}' + (' disk stalled' if stalled else '')
        d, sid = os.path.join(tmp, f't{k}'), f't{k}'
        stall = os.path.join(tmp, f'stall{k}')
        env2 = shim_env(stall) if stalled else None
        p = start_logger(d, sid, '--flush-ms', flush, *extra, env_=env2)
        if stalled:
            time.sleep(0.3)
            open(stall, 'w').close()
        publish(1000, 1000, os.path.join(tmp, f'pub{k}.txt'))
        p.p.send_signal(signal.SIGTERM)  # right after the last message
        if stalled:
            time.sleep(0.3)
            os.unlink(stall)
        rc = p.stop(signal.SIGTERM)
        seqs, partial, _, _ = logged_seqs(d, sid)
        check(seqs == list(range(1000)) and partial[sid + '.lcm'] == 0,
              f'{what}: SIGTERM right after the last message: {len(seqs)} of 1000 logged, exit {rc}')
        check(rc == 0, f'exit status 0 ({rc})')
        st = wait_status(bus, lambda m: m.session_id == sid and m.n_received == 1000 and m.n_buffered == 0, 5)
        if st is None:
            print([(m.n_received, m.n_written, m.n_buffered) for _, m in bus.get('LOGGER_STATUS') if m.session_id == sid])
        check(st is not None and st.n_written == 1000,
              'the final LOGGER_STATUS: 1000 received, 1000 written, none buffered')
    check_invariant(bus)
    bus.close()

elif case == 'rotate':
    bus = Bus(url, {'LOGGER_STATUS': logger_status_t})
    for opt, val, rate in (('--rotate-mb', '0.05', 2000), ('--rotate-s', '0.5', 1000)):
        d, sid = os.path.join(tmp, opt[2:]), 'rot' + opt[8:]
        p = start_logger(d, sid, opt, val)
        rec = os.path.join(tmp, f'pub{opt}.txt')
        publish(3000, rate, rec)
        time.sleep(0.2)
        rc = p.stop()
        seqs, partial, sessions, files = logged_seqs(d, sid)
        check(len(files) >= 4, f'{opt} {val}: {len(files)} files, HT_SESSION first in each with its file_index')
        check(seqs == list(range(3000)) and not any(partial.values()),
              f'{opt} {val}: every event exactly once and in order over the files ({len(seqs)})')
        if opt == '--rotate-mb':
            big = [f for f in files if os.path.getsize(f) > 0.05 * 1048576]
            check(not big, 'no file beyond the size')
        # --rotate-s keeps rotating after the last event, so an earlier 1 Hz status may name an earlier
        # file; the one published at the end (ht_logger_finish) must name the last file.
        st = wait_status(bus, lambda m: m.session_id == sid and m.n_received == 3000 and m.n_buffered == 0
                         and m.file_index == len(files) - 1, 5)
        check(st is not None and st.n_written == 3000 and rc == 0,
              f'LOGGER_STATUS at the end: 3000 written, file_index {len(files) - 1} (the last file); exit {rc}'
              + ('' if st else f'; last status seen: {last_status(bus)}'))
    check_invariant(bus)
    bus.close()

elif case == 'counters':
    bus = Bus(url, {'LOGGER_STATUS': logger_status_t})
    # injected seq gaps: the publisher skips one seq after every 100 messages
    d, sid = os.path.join(tmp, 'gaps'), 'g'
    p = start_logger(d, sid)
    out = publish(2000, 1000, os.path.join(tmp, 'gaps.txt'), gap_every=100)
    skipped = eval(out)['skipped_seqs']
    time.sleep(0.2)
    p.stop()
    # the settled status: all received and none still buffered (a status sent while the writer still
    # held 87 events read '1913 written' with all 2,000 in the log under the stress load)
    st = wait_status(bus, lambda m: m.session_id == sid and m.n_received == 2000 and m.n_buffered == 0, 5)
    seqs = logged_seqs(d, sid)[0]
    check(st is not None and st.n_seq_gaps == skipped == 19 and st.n_written == len(seqs) == 2000,
          f'{skipped} seqs skipped by the publisher: n_seq_gaps {st.n_seq_gaps if st else None}, '
          f'{st.n_written if st else None} written = {len(seqs)} in the log')
    # a full queue: the disk stalls (every pwrite waits) while 10 kHz arrive into a 1 MiB queue
    d, sid = os.path.join(tmp, 'full'), 'f'
    stall = os.path.join(tmp, 'stall')
    env2 = shim_env(stall)
    p = start_logger(d, sid, '--queue-mb', '1', env_=env2)
    time.sleep(0.3)
    open(stall, 'w').close()
    time.sleep(0.2)
    n = 30000
    pub = publish(n, 10000, os.path.join(tmp, 'full.txt'), wait=False)
    time.sleep(1.5)
    os.unlink(stall)  # the disk is back while messages still arrive
    n, pub_out = sent_by(pub)
    time.sleep(0.5)
    rc = p.stop()
    out = p.output()
    st = wait_status(bus, lambda m: m.session_id == sid and m.n_received >= n and m.n_buffered == 0, 5)
    seqs = logged_seqs(d, sid)[0]
    if st is None:
        fail(f'no final LOGGER_STATUS with {n} received: {last_status(bus)}\n{out}')
    print(f'published {n}, received {st.n_received}, written {st.n_written}, lost before writing '
          f'{st.n_lost_before_writing}, write errors {st.n_write_errors}, seq gaps {st.n_seq_gaps}, in the log {len(seqs)}')
    # the kernel counts the datagrams it drops for a full socket buffer whatever their channel: one of the
    # logger's own LOGGER_STATUS (not recorded: -c IMU_.*) may be among them, counted as received and lost
    extra = st.n_received - n
    check(0 <= extra <= ALLOWED_OTHER, f'received = published + {extra} datagrams of other channels lost in the kernel')
    check(st.n_lost_before_writing > 0, 'the queue was full: messages were dropped before the writer')
    check(st.n_written == len(seqs) and st.n_lost_before_writing == n - len(seqs) + extra and st.n_write_errors == 0,
          'n_written = events in the log, n_lost_before_writing = published - logged, exactly')
    check(seqs == sorted(set(seqs)) and seqs[-1] == read_record(os.path.join(tmp, 'full.txt'))[-1][0],
          'in order, none twice, logging went on after the stall')
    check(st.n_seq_gaps == read_record(os.path.join(tmp, 'full.txt'))[-1][0] + 1 - len(seqs),
          f'the dropped seqs are seen as gaps too ({st.n_seq_gaps})')
    check('lost before writing' in out and rc == 3, f'warned on stderr; exit status 3 (data lost): {rc}')
    check_invariant(bus)
    bus.close()

elif case == 'diskfull':
    if os.geteuid() != 0 and not os.environ.get('HT_IN_MOUNT_NS'):
        print('SKIP: needs root (a tmpfs in a private mount namespace)')
        sys.exit(0)
    if not os.environ.get('HT_IN_MOUNT_NS'):
        r = subprocess.run(['unshare', '-m', sys.executable, *sys.argv], env=dict(os.environ, HT_IN_MOUNT_NS='1'))
        sys.exit(r.returncode)
    mnt = os.path.join(tmp, 'mnt')
    os.makedirs(mnt)
    subprocess.run(['mount', '--make-rprivate', '/'], check=True)
    subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=4m', 'tmpfs', mnt], check=True)
    try:
        bus = Bus(url, {'LOGGER_STATUS': logger_status_t})
        filler = os.path.join(mnt, 'filler')
        free = os.statvfs(mnt).f_bavail * os.statvfs(mnt).f_frsize
        with open(filler, 'wb') as f:
            f.write(b'\0' * (free - 200 * 1024))  # 200 KiB left: about 1,500 events
        d, sid = os.path.join(mnt, 'log'), 'full'
        p = start_logger(d, sid)
        n, rate = 16000, 2000
        rec = os.path.join(tmp, 'pub.txt')
        t0 = time.monotonic()
        pub = publish(n, rate, rec, wait=False)
        st_fail = wait_status(bus, lambda m: m.write_error != '', 6)
        t_fail = time.monotonic() - t0
        time.sleep(max(0.0, 6.0 - (time.monotonic() - t0)))
        os.unlink(filler)  # space returns
        t_free = time.monotonic() - t0
        n, pub_out = sent_by(pub)
        time.sleep(0.3)
        rc = p.stop()
        out = p.output()
        st = wait_status(bus, lambda m: m.session_id == sid and m.n_received >= n and m.n_buffered == 0, 5)
        seqs, partial, _, files = logged_seqs(d, sid)
        if st is None:
            fail(f'no final LOGGER_STATUS with {n} received: {last_status(bus)}\n{out}')
        print(f'published {n}, received {st.n_received}, on disk {len(seqs)}, written {st.n_written}, '
              f'write errors {st.n_write_errors}, lost before writing {st.n_lost_before_writing}, '
              f'bytes_written {st.bytes_written} vs files {sum(os.path.getsize(f) for f in files)}')
        check(st_fail is not None and t_fail < t_free,
              f'LOGGER_STATUS said so at {t_fail:.1f} s, before the space returned ({t_free:.1f} s): '
              f'"{st_fail.write_error if st_fail else ""}"')
        check('writing the log fails' in out and 'bytes free' in out and 'writing the log resumed' in out,
              'stderr: the failure at once with the free space, and the resumption')
        check(st.n_written == len(seqs) and st.bytes_written == sum(os.path.getsize(f) for f in files),
              'n_written = events on disk, bytes_written = the files\' size')
        extra = st.n_received - n  # other channels' datagrams dropped by the kernel (see counters)
        check(0 <= extra <= ALLOWED_OTHER and st.n_write_errors > 0 and
              st.n_write_errors + st.n_lost_before_writing == n - len(seqs) + extra,
              f'the loss is exact: {st.n_write_errors} write errors + {st.n_lost_before_writing} lost before writing '
              f'= published - on disk (+ {extra} of other channels)')
        check(not any(partial.values()) and seqs == sorted(set(seqs)), 'only whole records, in order, none twice')
        check(seqs[-1] == read_record(rec)[-1][0], 'writing resumed when the space returned (the last event is in the log)')
        check(rc == 3, f'exit status 3: data was lost ({rc})')
        check_invariant(bus)
        bus.close()
    finally:
        subprocess.run(['umount', '-l', mnt])

else:
    fail(f'unknown case {case}')
