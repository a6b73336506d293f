#!/usr/bin/env python3
"""End-to-end: emulators -> drivers -> filter -> logger as separate processes over real LCM.

usage: pipeline_test.py CASE PORT   (CASE: demo, restart, logplayer, slow_start)

slow_start: the logger and the filter take 2 s to start (wrappers that sleep, then exec them; ht-launch
copied beside them, as it runs its children from its own directory): the drivers must wait for them
(--ready-file), so the log still holds every sample the emulators sent, from seq 0, each with its
estimate. Before the launcher waited, a loaded machine lost the session's first samples this way.
Also: a logger that dies at its first start (the drivers wait for its restart), and Ctrl-C during
the wait (no driver started).
"""
import glob, os, re, signal, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'pty'))
from harness import BIN, Bus, Proc, check, fail, read_json
import lcm
from ht import driver_status_t, imu_t, orient_t, session_t

case, port = sys.argv[1], int(sys.argv[2])
url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
tmp = tempfile.mkdtemp(prefix=f'ht-e2e-{case}-')
sess = os.path.join(tmp, 'session')


def launch(seconds, *extra):
    return Proc([os.path.join(BIN, 'ht-launch'), 'demo', '--seconds', str(seconds), '--session-dir', sess,
                 '--modes', 'robust,gmv', '--viewer-port', '0', *extra], env=env, name='ht-launch')


def read_log(path):
    counts, first = {}, None
    imu, orient = {}, {}
    for ev in lcm.EventLog(path, 'r'):
        if first is None:
            first = ev.channel
        counts[ev.channel] = counts.get(ev.channel, 0) + 1
        if ev.channel.startswith('IMU_'):
            m = imu_t.decode(ev.data)
            imu.setdefault(m.sensor, []).append(m.seq)
        elif ev.channel.startswith('ORIENT_'):
            o = orient_t.decode(ev.data)
            orient.setdefault((o.sensor, o.mode), []).append((ev.timestamp, o.seq, tuple(o.q_wxyz)))
    return counts, first, imu, orient


def log_path():
    logs = [p for p in glob.glob(os.path.join(sess, '*.lcm')) if not p.endswith('.replay.lcm')]
    if len(logs) != 1:
        fail(f'expected one log in {sess}, found {logs}')
    return logs[0]


if case == 'demo':
    p = launch(8)
    rc = p.p.wait(60)
    check(rc == 0, f'ht-launch demo exits 0 (got {rc})')
    log = log_path()
    counts, first, imu, orient = read_log(log)
    check(first == 'HT_SESSION', 'the log starts with the HT_SESSION metadata')
    for ch in ['IMU_HAND', 'IMU_INDEX', 'ORIENT_HAND', 'ORIENT_INDEX', 'ORIENT_HAND_GMV', 'ORIENT_INDEX_GMV',
               'FILTER_DIAG_HAND', 'DRIVER_STATUS_HAND', 'DRIVER_STATUS_INDEX', 'TRUTH_HAND', 'TRUTH_INDEX',
               'HAND_POSE', 'LOGGER_STATUS']:
        check(counts.get(ch, 0) > 0, f'the log has {ch} ({counts.get(ch, 0)} events)')
    for s in ('HAND', 'INDEX'):
        emu = read_json(os.path.join(sess, f'emulator-{s}.json'))
        n = len(imu[s])
        last = None  # the driver's own final counts, to tell a loss on the wire from one on the bus
        for ev in lcm.EventLog(log, 'r'):
            if ev.channel == f'DRIVER_STATUS_{s}':
                d = driver_status_t.decode(ev.data)
                last = d if last is None or d.utime >= last.utime else last
        why = '' if last is None else (f' (driver: published {last.n_samples}, rejected {last.n_rejected}, checksum '
                                       f'{last.n_checksum_errors}, repeated {last.n_repeated}; emulator: write drops '
                                       f'{emu.get("write_drops")}, repeated {emu.get("repeated")})')
        check(n == emu['packets_sent'], f'{s}: {n} IMU samples logged = {emu["packets_sent"]} sent by the emulator'
              + ('' if n == emu['packets_sent'] else why))
        # the log of a multicast bus is not in any causal order: sets of seq, not sequences
        check(sorted(imu[s]) == list(range(n)), f'{s}: seq 0..{n - 1}, each once')
        for mode in ('robust', 'gmv'):
            seqs = sorted(q for _, q, _ in orient[(s, mode)])
            check(seqs == list(range(n)), f'{s}/{mode}: one estimate per sample ({len(seqs)})')
    meta = None
    for ev in lcm.EventLog(log, 'r'):
        if ev.channel == 'HT_SESSION':
            meta = session_t.decode(ev.data)
    check(meta and sorted(meta.sensors) == ['HAND', 'INDEX'] and all(x > 0 for x in meta.serial_numbers),
          f'session metadata names the sensors and their serial numbers: {meta.sensors if meta else None}')
    check('port = emulator' in meta.config and meta.version, 'session metadata holds the config and the version')
    # one sensor of each generation (HAND 2.x, INDEX 3.x): each driver detected its own
    st = {}
    for ev in lcm.EventLog(log, 'r'):
        if ev.channel.startswith('DRIVER_STATUS_'):
            m = driver_status_t.decode(ev.data)
            st[m.sensor] = m.protocol if m.protocol else st.get(m.sensor, 0)
    check(st == {'HAND': 2, 'INDEX': 3}, f'the drivers report the generations they detected: {st}')
    check('protocol = 3' in meta.config, 'the session metadata holds the generation configured per sensor')
    got = dict(zip(meta.sensors, meta.protocols))
    check(got == {'HAND': 2, 'INDEX': 3}, f'and the generation each driver detected (HT_SESSION.protocols): {got}')
    out = subprocess.run([sys.executable, os.path.join(src, 'tools', 'session_report.py'), log, '--out', tmp,
                          '--max-rmse-deg', '6', '--mode', 'robust'], capture_output=True, text=True, env=env)
    print(out.stdout)
    check(out.returncode == 0, 'robust mode error vs the emulator truth below 6 deg RMSE')
    # the plot tool makes every figure from this log
    out = subprocess.run([sys.executable, os.path.join(src, 'tools', 'plot_log.py'), log, '--out', os.path.join(tmp, 'plots')],
                         capture_output=True, text=True)
    pngs = sorted(os.path.basename(l) for l in out.stdout.split())
    check(out.returncode == 0 and pngs == ['diagnostics_HAND.png', 'diagnostics_INDEX.png', 'error_HAND.png',
          'error_INDEX.png', 'quaternions_HAND.png', 'quaternions_INDEX.png']
          and all(os.path.getsize(os.path.join(tmp, 'plots', p)) > 10000 for p in pngs), f'plot tool wrote {pngs}')
    # replay into this build: bit-identical
    r = subprocess.run([os.path.join(BIN, 'ht-filter-offline'), '--compare', '--mode', 'robust,gmv', '--no-progress',
                        '-l', os.path.join(tmp, 'replay.lcm'), log], capture_output=True, text=True)
    print(r.stdout)
    rows = re.findall(r'^\| (\w+) \| ([\w-]+) \| (\d+) \| (\d+) \| [^|]+ \| [^|]+ \| (\d+) \| (\d+) \|$', r.stdout, re.M)
    check(r.returncode == 0 and len(rows) == 4, 'replay compared 2 sensors x 2 modes')
    n_rec = sum(len(v) for v in orient.values())
    summary = re.search(r'^compare: (\d+) recorded estimates: (\d+) compared \((\d+) bit-identical\)', r.stdout, re.M)
    check(summary and int(summary.group(1)) == n_rec and summary.group(2) == summary.group(1) == summary.group(3),
          f'replay: every one of the {n_rec} recorded estimates compared, all bit-identical')
    for sensor, mode, n, same, no_input, no_rec in rows:
        check(int(n) == len(imu[sensor]) and n == same and no_input == no_rec == '0',
              f'replay {sensor}/{mode}: {same} of {n} bit-identical, {no_input} recorded with no input, '
              f'{no_rec} inputs with no recorded estimate')
elif case == 'slow_start':
    import shutil

    def session(name, wrappers, seconds):
        """ht-launch demo copied beside wrappers {exe: shell lines run before exec'ing it}; the rest linked."""
        bindir, sdir = os.path.join(tmp, name, 'bin'), os.path.join(tmp, name, 'session')
        os.makedirs(bindir)
        for f in os.listdir(BIN):
            if f in wrappers:
                w = os.path.join(bindir, f)
                with open(w, 'w') as fh:
                    fh.write(f'#!/bin/sh\n{wrappers[f]}\nexec "{os.path.join(BIN, f)}" "$@"\n')
                os.chmod(w, 0o755)
            elif f == 'ht-launch':
                shutil.copy2(os.path.join(BIN, f), os.path.join(bindir, f))
            else:
                os.symlink(os.path.join(BIN, f), os.path.join(bindir, f))
        return Proc([os.path.join(bindir, 'ht-launch'), 'demo', '--seconds', str(seconds), '--session-dir', sdir,
                     '--modes', 'robust', '--viewer-port', '0'], env=env, name=f'ht-launch-{name}'), sdir

    def every_sample_logged(sdir, what):
        logs = [q for q in glob.glob(os.path.join(sdir, '*.lcm'))]
        counts, first, imu, orient = read_log(sorted(logs)[0])
        for s in ('HAND', 'INDEX'):
            emu = read_json(os.path.join(sdir, f'emulator-{s}.json'))
            got = sorted(imu.get(s, []))
            check(got == list(range(emu['packets_sent'])) and emu['packets_sent'] > 200,
                  f'{what}: {s}: every sample the emulator sent is in the log, from seq 0 ({len(got)} of '
                  f'{emu["packets_sent"]}; first {got[:3]})')
            seqs = sorted(q for _, q, _ in orient.get((s, 'robust'), []))
            check(seqs == got, f'{what}: {s}: and each has its estimate ({len(seqs)}; first {seqs[:3]})')

    # the logger and the filter each take 2 s to start
    t0 = time.monotonic()
    p, sdir = session('slow', {'ht-logger': 'sleep 2', 'ht-filter': 'sleep 2'}, 6)
    rc = p.p.wait(90)
    check(rc == 0, f'ht-launch demo with a slow logger and filter exits 0 (got {rc}; {time.monotonic() - t0:.1f} s)')
    st = read_json(os.path.join(sdir, 'launcher.json'))
    ready = {c['name']: c.get('ready_ms') for c in st['children']}
    check(all(ready.get(n) is not None and ready[n] >= 1500 for n in ('logger', 'filter')),
          f'the launcher waited for the logger and the filter to be subscribed (ready after ms: {ready})')
    check(not glob.glob(os.path.join(sdir, '.ready-*')), 'and removed their ready files at the end')
    every_sample_logged(sdir, 'slow start')
    # the logger dies at its first start, and its restart is slow: the drivers wait for the restarted one
    mark = os.path.join(tmp, 'died-once')
    p, sdir = session('dies', {'ht-logger': f'if [ ! -e {mark} ]; then touch {mark}; exit 1; fi; sleep 1.5'}, 6)
    rc = p.p.wait(90)
    out = p.output()
    check(rc == 0 and 'restart' in out, f'a logger that dies at its first start: restarted, exit 0 (got {rc})')
    every_sample_logged(sdir, 'logger restarted before the drivers')
    # Ctrl-C while the launcher waits: no driver is started at all
    p, sdir = session('stopped', {'ht-logger': 'sleep 30'}, 20)
    time.sleep(2.0)
    p.p.send_signal(signal.SIGINT)
    rc = p.p.wait(30)
    out = p.output()
    check(rc == 0 and 'started driver-' not in out and 'started logger' in out,
          f'Ctrl-C while waiting for the receivers: exit 0, no driver started (got {rc})')
elif case == 'restart':
    p = launch(12)
    st_path = os.path.join(sess, 'launcher.json')
    end = time.time() + 10
    while time.time() < end and not os.path.exists(st_path):
        time.sleep(0.1)
    time.sleep(3.0)
    st = read_json(st_path)
    pid = next(c['pid'] for c in st['children'] if c['name'] == 'filter')
    os.kill(pid, signal.SIGKILL)
    t_kill = time.time()
    print(f'killed the filter (pid {pid}) with SIGKILL')
    time.sleep(3.0)
    st = read_json(st_path)
    f = next(c for c in st['children'] if c['name'] == 'filter')
    check(f['restarts'] == 1 and f['pid'] != pid, f'the launcher restarted the filter (pid {f["pid"]}, restarts {f["restarts"]})')
    rc = p.p.wait(60)
    check(rc == 0, 'ht-launch exits 0')
    counts, first, imu, orient = read_log(log_path())
    after = [t for t, _, _ in orient[('HAND', 'robust')] if t * 1e-6 > t_kill + 1.0]
    check(len(after) > 300, f'estimates flow again after the restart ({len(after)} ORIENT_HAND after kill + 1 s)')
    check('restarting' in p.output(), 'the launcher said it restarted the filter')
elif case == 'logplayer':
    # record a short demo, then replay its IMU channels through lcm-logplayer into a live filter:
    # it must answer every sample, once, exactly as this build's filter does offline on the same
    # samples in the same order (the reference does not depend on what the recording filter saw).
    p = launch(5)
    check(p.p.wait(60) == 0, 'recorded a session')
    log = log_path()
    counts, first, imu, orient = read_log(log)
    ref_log = os.path.join(tmp, 'offline.lcm')
    r = subprocess.run([os.path.join(BIN, 'ht-filter-offline'), '--no-progress', '-q', '--no-diag', '-m', 'robust',
                        '-l', ref_log, log], capture_output=True, text=True)
    check(r.returncode == 0, f'ht-filter-offline made the reference estimates {r.stderr.strip()}')
    ref = {}
    for ev in lcm.EventLog(ref_log, 'r'):
        o = orient_t.decode(ev.data)
        ref[(o.sensor, o.seq)] = tuple(o.q_wxyz)
    n_imu = sum(len(v) for v in imu.values())
    check(len(ref) == n_imu, f'one reference estimate per logged sample ({len(ref)})')
    # socket buffers that hold the whole replay (~1,000 samples, ~4,000 datagrams on the bus): no loss
    # however late a receiver runs
    url2 = f'udpm://239.255.76.67:{port + 50}?ttl=0&recv_buf_size=4194304'
    env2 = dict(os.environ, LCM_DEFAULT_URL=url2)
    bus = Bus(url2, {'ORIENT_.*': orient_t})
    filt = Proc([os.path.join(BIN, 'ht-filter'), '--modes', 'robust'], env=env2)
    # the first sample must find the filter listening: wait for its start-up line (after its socket joined)
    end = time.monotonic() + 60
    while time.monotonic() < end and 'modes robust' not in filt.output() and filt.p.poll() is None:
        time.sleep(0.05)
    check('modes robust' in filt.output(), 'the live filter is listening')
    play = subprocess.run(['/usr/bin/lcm-logplayer', '-s', '2', '-e', 'IMU_.*', '-l', url2, log],
                          capture_output=True, text=True, timeout=120)
    check(play.returncode == 0, 'lcm-logplayer replayed the log')
    # wait for the answers by count, not by time: until all are in, or nothing new for 10 s
    last, t_last = -1, time.monotonic()
    while True:
        n = len(bus.get('ORIENT_HAND')) + len(bus.get('ORIENT_INDEX'))
        if n >= n_imu or time.monotonic() - t_last > 10:
            break
        if n != last:
            last, t_last = n, time.monotonic()
        time.sleep(0.05)
    filt.stop()
    bus.close()
    got = [o for _, o in bus.get('ORIENT_HAND') + bus.get('ORIENT_INDEX')]
    keys = sorted((o.sensor, o.seq) for o in got)
    check(len(got) == n_imu, f'the live filter answered {len(got)} of the {n_imu} replayed samples')
    check(keys == sorted(ref), 'every sample answered exactly once (sensor, seq)')
    same = sum(1 for o in got if ref.get((o.sensor, o.seq)) == tuple(o.q_wxyz))
    check(same == n_imu, f'{same} of {n_imu} estimates equal to this build\'s offline filter on the same samples')
else:
    fail(f'unknown case {case}')
print(f'{case}: passed')
