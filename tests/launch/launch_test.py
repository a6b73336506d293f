#!/usr/bin/env python3
"""ht-launch as a user meets it: check on good and bad files, bad options, supervision.

usage: launch_test.py CASE BIN_DIR
  check       ht-launch check: exit codes and every message, good and bad files
  options     ht-launch's exit codes for bad options
  lcm_url     every program that takes --lcm-url: a URL that can never work is exit 2 with a message
  backoff     a child that keeps dying: restart times 0.25 s doubling to 10 s, then given up (exit 1)
  usage_exit  a child that exits 2 at its first start: not restarted, the session stops, exit 1;
              a child's program missing: check exits 1 and names it
  healthy     a child that ran 30 s before it died starts its backoff over at 0.25 s
  logger      the logger dies once: restarted, "the session log continues in a new file", exit 0
  stop_order  Ctrl-C: drivers first, then emulators, viewer, filter, the logger last; exit 0

The supervision cases run the real ht-launch, copied into a folder next to stand-ins for its
children (fake_child.sh, which log their start and stop times): no LCM, no network.
"""
import os, re, shutil, signal, subprocess, sys, tempfile, time

case, BIN = sys.argv[1], sys.argv[2]
HERE = os.path.dirname(os.path.abspath(__file__))
tmp = tempfile.mkdtemp(prefix=f'ht-launch-{case}-')
failures = []


def check(cond, msg):
    print(('ok: ' if cond else 'FAIL: ') + msg)
    if not cond:
        failures.append(msg)


def run(args, env=None, timeout=30):
    try:
        p = subprocess.run(args, capture_output=True, text=True, env=env, timeout=timeout)
        return p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as e:
        return 'timeout', e.stdout or '', e.stderr or ''


def write(name, text, mode='w'):
    path = os.path.join(tmp, name)
    with open(path, mode) as f:
        f.write(text)
    return path


def launch(*args, env=None, timeout=30):
    return run([os.path.join(BIN, 'ht-launch'), *args], env=env, timeout=timeout)


GOOD_SENSOR = '[sensor HAND]\nport = emulator\n'

if case == 'check':
    env = {k: v for k, v in os.environ.items() if k != 'LCM_DEFAULT_URL'}
    good = write('good.conf', '# a lab session\n[session]\nlog_dir = out/x\nmodes = robust, gmv\n'
                 'lcm_url = udpm://239.255.76.67:7980?ttl=1\nrotate_mb = 512\n'
                 '[sensor HAND]\nport = auto\nserial = 1234ABCD\nrate_hz = 200\nbaud = 9600\n'
                 '[sensor INDEX]\nport = emulator\nemulator_seed = 3\n')
    rc, out, err = launch('check', good, env=env)
    check(rc == 0 and 'good.conf: valid; 2 sensor(s)' in err, f'a good file: exit 0 and "valid" (got {rc}: {err[:300]})')
    check('--modes robust,gmv ' in err, 'the filter is planned with the modes as it parses them (no spaces)')
    check('--baud 9600 ' in err, 'the driver is planned at the configured baud')
    # the hand model's process gets the session's hand_io as its --io (auto: none, ht-hand chooses)
    paper = open(os.path.join(HERE, '..', '..', 'configs', 'paper-hand.conf')).read()
    for io, want in (('lcm', ' --io lcm'), ('auto', None)):
        rc, out, err = launch('check', write(f'hand-{io}.conf', paper.replace('[session]\n', f'[session]\nhand_io = {io}\n', 1)),
                              env=env)
        plan = [l for l in err.splitlines() if 'ht-hand' in l and '--config' in l]
        check(rc == 0 and len(plan) == 1 and ((want in plan[0]) if want else '--io' not in plan[0]),
              f'hand_io = {io}: ht-hand planned {"with" + want if want else "without --io"} (got {rc}: {plan or err[:300]})')
    data = write('data.csv', 'not looked at by check\n')
    rc, out, err = launch('check', write('emu.conf', f'[sensor A]\nport = emulator\nemulator_source = fiumargdb:{data}\n'),
                          env=env)
    check(rc == 0, f'an emulator source file that exists: valid (got {rc}: {err[:300]})')

    # one file with every kind of mistake: each is reported, with file, line, section and key
    long_dir = 'd' * 600
    bad_text = ('[session]\n'                                   # 1
                'lcm_url = garbage://x\n'                       # 2
                'modes = robust,robust\n'                       # 3
                f'log_dir = {long_dir}\n'                       # 4
                'flush_ms = 50\n'                               # 5
                'flush_ms = 60\n'                               # 6
                '[session]\n'                                   # 7
                'rotate_s = 0.01\n'                             # 8
                '[sensor A]\n'                                  # 9
                'port = emulator\n'                             # 10
                'baud = 1200\n'                                 # 11
                'emulator_source = fiumargdb:/nonexistent/rec.csv\n'  # 12
                '[sensor B]\n'                                  # 13
                'port = /dev/ttyACM0\n'                         # 14
                'emulator_seed = 4\n'                           # 15
                'speed = 3\n')                                  # 16
    bad = write('bad.conf', bad_text)
    want = ['bad.conf:2: [session] lcm_url: unknown LCM provider \'garbage\'',
            'bad.conf:3: [session] modes: filter mode \'robust\' listed twice',
            'bad.conf:4: [session] log_dir: too long (600 characters, at most 511)',
            'bad.conf:6: [session] flush_ms: given twice (first on line 5)',
            'bad.conf:7: section [session] given twice (first on line 1)',
            'bad.conf:8: [session] rotate_s: invalid value \'0.01\'',
            'bad.conf:11: [sensor A] baud: invalid value \'1200\' (9600, 19200',
            'bad.conf:12: [sensor A] emulator_source: cannot read \'/nonexistent/rec.csv\': No such file or directory',
            'bad.conf:15: [sensor B] emulator_seed: only applies with port = emulator',
            'bad.conf:16: [sensor B]: unknown key \'speed\'']
    rc, out, err = launch('check', bad, env=env)
    check(rc == 2, f'a bad file: exit 2 (got {rc})')
    for w in want:
        check(w in err, f'check says "{w}"')
    check('bad.conf: 10 errors: nothing started' in err, 'check counts the 10 errors')
    check('would run' not in err, 'no plan for a bad file')
    fixed = write('fixed.conf', '[sensor A]\nport = emulator\nemulator_source = fiumargdb:/nonexistent/rec.csv\n')
    rc, out, err = launch('check', fixed, env=env)
    check(rc == 2 and 'fixed.conf:3: [sensor A] emulator_source: cannot read \'/nonexistent/rec.csv\': No such file'
          in err, f'a missing emulator source file: exit 2 and file:line (got {rc}: {err[:300]})')

    for name, text, msg in [
        ('port.conf', '[session]\nlcm_url = udpm://239.255.76.67:99999\n' + GOOD_SENSOR,
         'port.conf:2: [session] lcm_url: bad port \'99999\''),
        ('ttl.conf', '[session]\nlcm_url = udpm://239.255.76.67:7980?ttl=300\n' + GOOD_SENSOR,
         'ttl.conf:2: [session] lcm_url: ttl must be 0..255'),
        ('memq.conf', '[session]\nlcm_url = memq://\n' + GOOD_SENSOR,
         'memq.conf:2: [session] lcm_url: \'memq://\' reaches one process only'),
        ('longurl.conf', '[session]\nlcm_url = udpm://239.255.76.67:7980?ttl=0' + '&ttl=0' * 50 + '\n' + GOOD_SENSOR,
         'longurl.conf:2: [session] lcm_url: too long (331 characters, at most 255)'),
        ('empty.conf', '[session]\nmodes = robust,,gmv\n' + GOOD_SENSOR,
         'empty.conf:2: [session] modes: empty mode in the list'),
        ('nul.conf', '[sensor A]\nport = emulator\nrate_hz = 50\0garbage\nbaud = 2\n',
         'nul.conf:3: NUL byte at column 13'),
        ('big.conf', '#' * 20000 + '\n', 'big.conf: larger than 16383 bytes'),
    ]:
        rc, out, err = launch('check', write(name, text), env=env)
        check(rc == 2 and msg in err, f'{name}: exit 2 and "{msg}" (got {rc}: {err[:300]})')
    rc, out, err = launch('check', write('nul2.conf', '[sensor A]\nport = emulator\nrate_hz = 50\0garbage\nbaud = 2\n'),
                          env=env)
    check('nul2.conf:4: [sensor A] baud: invalid value \'2\'' in err, 'parsing goes on after a NUL byte')
    rc, out, err = launch('check', tmp, env=env)
    check(rc == 2 and f'{tmp}: is a directory, not a config file' in err, f'a directory as CONFIG (got {rc}: {err[:200]})')
    rc, out, err = launch('check', os.path.join(tmp, 'missing.conf'), env=env)
    check(rc == 2 and 'missing.conf: No such file or directory' in err, f'a missing CONFIG (got {rc}: {err[:200]})')
    # no lcm_url: the children get $LCM_DEFAULT_URL, so that is checked too
    nourl = write('nourl.conf', GOOD_SENSOR)
    rc, out, err = launch('check', nourl, env=dict(env, LCM_DEFAULT_URL='bogus://x'))
    check(rc == 2 and '$LCM_DEFAULT_URL (no lcm_url in the config): unknown LCM provider \'bogus\'' in err,
          f'a bad $LCM_DEFAULT_URL without lcm_url: exit 2 (got {rc}: {err[:300]})')
    rc, out, err = launch('check', nourl, env=dict(env, LCM_DEFAULT_URL='udpm://239.255.76.67:7981?ttl=0'))
    check(rc == 0, f'a good $LCM_DEFAULT_URL: valid (got {rc})')
    # a hand model: ht-hand planned with the effective config, the model listed; the glove's emulators on one time line
    rc, out, err = launch('check', os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'configs',
                                                'paper-hand.conf'), env=dict(env, LCM_DEFAULT_URL='udpm://239.255.76.67:7981?ttl=0'))
    check(rc == 0 and re.search(r'hand +\S*/ht-hand --config \S*/session.conf', err) is not None,
          f'a config with segments plans ht-hand (got {rc}: {err[-600:]})')
    check("hand model 'paper' (heading constraint), 2 segment(s)" in err and 'segment index' in err,
          'check lists the hand model')
    glove = write('glove.conf', '[sensor HAND]\nport = emulator\nemulator_source = hand2\n'
                  '[sensor INDEX]\nport = emulator\nemulator_source = hand2\nemulator_seed = 1\n'
                  '[segment hand]\nsensor = HAND\njoint = free\n'
                  '[segment index]\nparent = hand\nsensor = INDEX\njoint = 2dof\n')
    rc, out, err = launch('check', glove, env=dict(env, LCM_DEFAULT_URL='udpm://239.255.76.67:7981?ttl=0'))
    check(rc == 0 and '--source hand2:HAND ' in err and '--source hand2:INDEX ' in err and err.count('--epoch-us ') == 2,
          f'the glove\'s emulators: each its segment, both with --epoch-us (got {rc}: {err[-600:]})')
    nohand = write('nohand.conf', GOOD_SENSOR)
    rc, out, err = launch('check', nohand, env=dict(env, LCM_DEFAULT_URL='udpm://239.255.76.67:7981?ttl=0'))
    check(rc == 0 and 'ht-hand' not in err and 'hand model' not in err, 'no segments: no ht-hand, as before')

elif case == 'options':
    cfg = write('a.conf', GOOD_SENSOR)
    for args, want_rc, want in [
        ([], 2, 'usage: ht-launch'),
        (['--help'], 0, 'usage: ht-launch'),
        (['check', '--help'], 0, 'usage: ht-launch'),
        (['frobnicate'], 2, "unknown command 'frobnicate'"),
        (['run'], 2, 'run: CONFIG file expected'),
        (['check'], 2, 'check: CONFIG file expected'),
        (['check', cfg, cfg], 2, 'one CONFIG file only'),
        (['check', cfg, '--seconds', '3'], 2, '--seconds applies to demo only'),
        (['run', cfg, '--modes', 'gmv'], 2, '--modes applies to demo only'),
        (['check', cfg, '--frobnicate'], 2, 'usage: ht-launch'),
        (['demo', '--seconds', 'abc'], 2, "'abc' is not a number"),
        (['demo', '--seconds', '0'], 2, '--seconds must be > 0'),
        (['demo', '--rate', '5000'], 2, '--rate in 1..1000'),
        (['demo', 'extra'], 2, "demo: unexpected argument 'extra'"),
        (['demo', '--modes', 'robust,,gmv'], 2, '(demo):3: [session] modes: empty mode'),
        (['demo', '--modes', 'robust,robust'], 2, "(demo):3: [session] modes: filter mode 'robust' listed twice"),
        (['demo', '--viewer-port', '99999'], 2, '[session] viewer_port: invalid value'),
        (['demo', '--hand', '3'], 2, 'demo: --hand is 2 (the paper\'s sensors) or 16 (the glove)'),
        (['check', cfg, '--hand', '16'], 2, '--hand applies to demo only'),
        (['demo', '--flex-s', '8'], 2, '--flex-s applies to calibrate only'),
        (['calibrate', '--flex-s', '1'], 2, 'calibrate: --flex-s 0 or 2..60 s'),
        (['calibrate', '--pose-s', '20'], 2, 'calibrate: --flex-s 0 or 2..60 s, --pose-s 0.2..10 s'),
        (['calibrate', 'extra'], 2, 'calibrate: takes --flex-s and --pose-s only'),
    ]:
        rc, out, err = launch(*args, timeout=20)
        check(rc == want_rc and want in out + err, f'ht-launch {" ".join(args)}: exit {want_rc} and "{want}" '
              f'(got {rc}: {(out + err)[:200]})')

elif case == 'lcm_url':
    env = {k: v for k, v in os.environ.items() if k != 'LCM_DEFAULT_URL'}
    link = os.path.join(tmp, 'tty')
    progs = {'ht-yost-driver': ['--port', '/dev/null'], 'ht-filter': [], 'ht-logger': ['--dir', tmp],
             'ht-yost-emulator': ['--link', link, '--duration', '1']}
    for url, why in [('bogus://x', "unknown LCM provider 'bogus'"),
                     ('udpm://239.255.76.67:99999', "bad port '99999'"),
                     ('udpm://239.255.76.67:7982?ttl=300', 'ttl must be 0..255'),
                     ('udpm://10.0.0.1:7982', 'not a multicast address'),
                     ('nonsense', 'not an LCM URL')]:
        for prog, extra in progs.items():
            rc, out, err = run([os.path.join(BIN, prog), '--lcm-url', url, *extra], env=env, timeout=20)
            check(rc == 2 and f'--lcm-url: ' in err and why in err,
                  f'{prog} --lcm-url {url}: exit 2 and "{why}" (got {rc}: {err.strip()[-200:]})')
        rc, out, err = run([os.path.join(BIN, 'ht-logger'), '--dir', tmp], env=dict(env, LCM_DEFAULT_URL=url), timeout=20)
        check(rc == 2 and '$LCM_DEFAULT_URL: ' in err and why in err,
              f'ht-logger with LCM_DEFAULT_URL={url}: exit 2 (got {rc}: {err.strip()[-200:]})')
    rc, out, err = run([os.path.join(BIN, 'ht-filter'), '--out-url', 'bogus://x'], env=env, timeout=20)
    check(rc == 2 and "--out-url: unknown LCM provider 'bogus'" in err, f'ht-filter --out-url bogus://x: exit 2 (got {rc})')
    # the driver's baud rates are the table the launcher checks against
    for baud in ('1200', '100000', '9600.5'):
        rc, out, err = run([os.path.join(BIN, 'ht-yost-driver'), '--baud', baud, '--port', '/dev/null'], env=env, timeout=20)
        check(rc == 2 and '9600, 19200, 38400, 57600, 115200, 230400, 460800 or 921600' in err,
              f'ht-yost-driver --baud {baud}: exit 2 with the rates it can set (got {rc}: {err.strip()[-200:]})')

else:
    # supervision, with stand-ins for the children
    bindir = os.path.join(tmp, 'bin')
    os.mkdir(bindir)
    shutil.copy2(os.path.join(BIN, 'ht-launch'), bindir)
    for name in ('ht-logger', 'ht-filter', 'ht-yost-driver', 'ht-yost-emulator', 'ht-viewer'):
        shutil.copy2(os.path.join(HERE, 'fake_child.sh'), os.path.join(bindir, name))
    flog = os.path.join(tmp, 'children.log')
    open(flog, 'w').close()

    def start(rules, config):
        env = dict(os.environ, HT_FAKE_LOG=flog, HT_FAKE_RULES=rules)
        env.pop('LCM_DEFAULT_URL', None)
        cfg = write('s.conf', config)
        return subprocess.Popen([os.path.join(bindir, 'ht-launch'), 'run', cfg, '--session-dir', os.path.join(tmp, 's')],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def events():
        out = []
        with open(flog) as f:
            for line in f:
                t, what, name, pid = line.split()
                out.append((float(t), what, name, int(pid)))
        return out

    def wait_until(pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if pred():
                return True
            time.sleep(0.05)
        return False

    def finish(p, timeout):
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            try:
                out, err = p.communicate(timeout=10)
            except subprocess.TimeoutExpired:  # a child left behind still holds the pipes: say so, do not hang
                out, err = '', '(ht-launch killed; a process it started still holds its stdout/stderr)'
            return 'timeout', out, err
        return p.returncode, out, err

    two = ('[session]\nviewer_port = 8642\n[sensor HAND]\nport = emulator\n[sensor INDEX]\nport = emulator\n')
    if case == 'backoff':
        p = start('ht-filter=exit:1', '[session]\nviewer_port = 0\n' + GOOD_SENSOR)
        rc, out, err = finish(p, 120)
        print(err)
        starts = [t for t, what, name, _ in events() if what == 'start' and name == 'ht-filter']
        gaps = [b - a for a, b in zip(starts, starts[1:])]
        print('filter starts: ' + ', '.join(f'{t - starts[0]:.3f}' for t in starts))
        print('gaps between starts (s): ' + ', '.join(f'{g:.3f}' for g in gaps))
        backoff = [0.25, 0.5, 1, 2, 4, 8, 10]
        check(len(starts) == 8, f'8 starts (the first and 7 restarts) before giving up (got {len(starts)})')
        for i, (g, b) in enumerate(zip(gaps, backoff)):
            check(g >= b, f'restart {i + 1} came {g:.3f} s after the previous start, not before the backoff {b} s')
        check(len(gaps) >= 6 and gaps[5] > 1.5 * gaps[3], 'the backoff grows geometrically (gap 6 > 1.5 x gap 4)')
        check(len(gaps) == 7 and gaps[6] < 16, 'the backoff stops doubling at 10 s (the 7th gap is not 16 s)')
        for i, b in enumerate(backoff):
            check(f'restarting in {int(b * 1000)} ms (restart {i + 1};' in err, f'the launcher said "restarting in '
                  f'{int(b * 1000)} ms (restart {i + 1}"')
        check(re.search(r'filter \(pid \d+\) exit status 1 after [\d.]+ s: it died 8 times in a row within 30 s of its '
                        r'start; giving up', err) is not None, 'the launcher says it gave up on the filter, and why')
        check('summary: filter restarted 7 times (last death: exit status 1)' in err, 'the summary counts 7 restarts')
        check('a fake failure (exit 1)' in err, "the child's own message is on the launcher's stderr")
        check(rc == 1, f'ht-launch exits 1: the session stopped because a child could not run (got {rc})')
        stops = [name for _, what, name, _ in events() if what == 'stop']
        check(stops == ['ht-yost-driver-HAND', 'ht-yost-emulator-HAND', 'ht-logger'],
              f'the others were stopped in order: {stops}')
    elif case == 'healthy':
        # dies after 1 s twice (within 30 s of its start: backoff 0.25 then 0.5 s; 1 s, not at once, so that
        # "healthy" measured in the wrong unit, 30 ms, cannot pass), then runs 31 s and dies: healthy, so
        # 0.25 s again, then dies at once: 0.5 s
        p = start('ht-filter=runs:1,1,31,0:1', '[session]\nviewer_port = 0\n' + GOOD_SENSOR)
        ok = wait_until(lambda: sum(1 for e in events() if e[1] == 'start' and e[2] == 'ht-filter') == 5, 90)
        check(ok, 'the filter was started 5 times')
        time.sleep(0.3)
        p.send_signal(signal.SIGINT)
        rc, out, err = finish(p, 60)
        print(err)
        delays = [int(x) for x in re.findall(r'filter \(pid \d+\) exit status 1 after [\d.]+ s; restarting in (\d+) ms', err)]
        check(delays == [250, 500, 250, 500], f'backoff 250, 500, then 250 after 31 s of running, then 500: {delays}')
        check(rc == 0, f'ht-launch exits 0 after Ctrl-C (got {rc})')
    elif case == 'usage_exit':
        p = start('ht-filter=exit:2', '[session]\nviewer_port = 0\n' + GOOD_SENSOR)
        rc, out, err = finish(p, 60)
        print(err)
        starts = [name for _, what, name, _ in events() if what == 'start' and name == 'ht-filter']
        check(rc == 1, f'ht-launch exits 1 (got {rc})')
        check(len(starts) == 1, f'the filter was started once, not restarted (started {len(starts)} times)')
        check('ht-filter: error: a fake failure (exit 2)' in err, "the child's message is on the launcher's stderr")
        check(re.search(r'filter \(pid \d+\) exit status 2 after [\d.]+ s \(a bad option or configuration.*not restarting',
                        err) is not None, 'the launcher says why it does not restart it')
        check('the session stopped because a child could not run' in err, 'and that the session stopped for it')
        # a child's program missing altogether: check and run say so before anything starts
        os.remove(os.path.join(bindir, 'ht-viewer'))
        rc, out, err = run([os.path.join(bindir, 'ht-launch'), 'check', write('v.conf', two)], timeout=20)
        check(rc == 1 and re.search(r'viewer: cannot run \S+/ht-viewer: No such file or directory', err) is not None,
              f'a missing program: check exits 1 and names it (got {rc}: {err.strip()[-200:]})')
    elif case == 'logger':
        p = start('ht-logger=once:1', '[session]\nviewer_port = 0\n' + GOOD_SENSOR)
        ok = wait_until(lambda: sum(1 for e in events() if e[1] == 'start' and e[2] == 'ht-logger') == 2, 30)
        check(ok, 'the logger was restarted')
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        rc, out, err = finish(p, 60)
        print(err)
        check(rc == 0, f'ht-launch exits 0 after Ctrl-C, restarts or not (got {rc})')
        check(re.search(r'logger \(pid \d+\) exit status 1 after [\d.]+ s; restarting in 250 ms \(restart 1;', err)
              is not None, 'the restart line names the child, its exit status, the backoff and the count')
        check('the logger restarts: the session log continues in a new file in ' in err, 'it says the log goes on in a new file')
        check('summary: logger restarted 1 time (last death: exit status 1); the session log continues in a new file'
              in err, 'the summary says so too')
    elif case == 'stop_order':
        p = start('', two)
        names = {'ht-logger', 'ht-filter', 'ht-viewer', 'ht-yost-driver-HAND', 'ht-yost-driver-INDEX',
                 'ht-yost-emulator-HAND', 'ht-yost-emulator-INDEX'}
        ok = wait_until(lambda: {e[2] for e in events() if e[1] == 'start'} == names, 30)
        check(ok, 'all 7 children started')
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        rc, out, err = finish(p, 60)
        print(err)
        check(rc == 0, f'ht-launch exits 0 after Ctrl-C (got {rc})')
        stops = [(t, name) for t, what, name, _ in events() if what == 'stop']
        order = [name for _, name in stops]
        want = ['ht-yost-driver-HAND', 'ht-yost-driver-INDEX', 'ht-yost-emulator-HAND', 'ht-yost-emulator-INDEX',
                'ht-viewer', 'ht-filter', 'ht-logger']
        check(order == want, f'the children stopped in the order drivers, emulators, viewer, filter, logger: {order}')
        check(all(b[0] >= a[0] for a, b in zip(stops, stops[1:])), 'their own stop time stamps are in that order')
        said = re.findall(r'stopped (\S+) \(pid \d+\): exit status 0', err)
        check(said == ['driver-HAND', 'driver-INDEX', 'emulator-HAND', 'emulator-INDEX', 'viewer', 'filter', 'logger'],
              f'the launcher says so in that order: {said}')
        check('summary: no child was restarted' in err, 'the summary says nothing was restarted')
    else:
        sys.exit(f'unknown case {case}')

if failures:
    print(f'{len(failures)} failure(s)')
    sys.exit(1)
shutil.rmtree(tmp, ignore_errors=True)
print('all ok')
