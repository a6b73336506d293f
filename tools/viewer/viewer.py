#!/usr/bin/env python3
"""ht-viewer: the glove in 3D in a browser, live from LCM or replaying a log.

usage: ht-viewer [--port 8642] [--host 127.0.0.1] [--lcm-url URL] [--stale-s 1.0] [--config SESSION.conf]
                 [--allow-origin ORIGIN ...] [--log FILE [--speed S] [--loop] [--max-gap-s 5]]

Serves http://HOST:PORT/ (the page, three.js from the local npm install) and a
WebSocket at /ws that streams the state ~30 times a second: per sensor the
primary ORIENT_* quaternion and flags, FILTER_DIAG_* (stillness, alpha, mu),
DRIVER_STATUS_* (rate, state), HAND_POSE, the age of each sensor's last
estimate (stale past --stale-s) and the messages it could not use (counted,
by channel). With HAND_JOINTS (ht-hand) the page draws the hand's skeleton
and lists the joint angles; HAND_JOINTS_TRUTH (the emulated glove) is the
faint second skeleton. The segments' lengths (HAND_JOINTS has none) come from
--config, else the log's session config (HT_SESSION), else the shipped
configs/*.conf of the same [hand] model, else 0.04 m. GET /state returns the
same JSON; GET /sent the time and quaternions of the states sent in the last
~10 s (for the tests).

The WebSocket and the HTTP server answer only the viewer's own origin
(http://127.0.0.1:PORT, http://localhost:PORT, http://HOST:PORT, and with a
wildcard HOST any IP address it is reached on): another web page open in the
same browser cannot read the stream. --allow-origin adds others ('*': any).
"""
import argparse, asyncio, ipaddress, json, math, mimetypes, os, socket, subprocess, sys, threading, time, urllib.parse

import lcm
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/: htlog
import htlog  # noqa: E402
from ht import driver_status_t, filter_diag_t, hand_joints_t, hand_pose_t, orient_t, session_t

HERE = os.path.dirname(os.path.abspath(__file__))
STATIC = os.path.join(HERE, 'static')
THREE_DIR = os.path.join(HERE, 'node_modules', 'three', 'build')
THREE = os.path.join(THREE_DIR, 'three.module.js')
STATE_NAMES = {0: 'starting', 1: 'configuring', 2: 'streaming', 3: 'disconnected', 4: 'stalled', 5: 'stopped', 6: 'error'}
CHANNELS = 'ORIENT_.*|FILTER_DIAG_.*|DRIVER_STATUS_.*|HAND_POSE|HAND_JOINTS|HAND_JOINTS_TRUTH|HT_SESSION'
MAX_SENSORS = 64      # a flood of made-up sensor names cannot grow the state without bound
MAX_SEGMENTS = 64     # a hand model larger than this is not drawn (counted bad)
MAX_NAME = 64         # segment, sensor, model names longer than this: a bad message
DEFAULT_LENGTH_M = 0.04  # a segment's length when no config names it (the config's own default, docs/hand.md)
HAND_LATE_WINDOW_US = 5_000_000  # a HAND_JOINTS this much older than the one shown is a new session, not a late one
CONFIGS = os.path.normpath(os.path.join(HERE, '..', '..', 'configs'))
JOINT_NAMES = {0: 'free', 1: 'hinge', 2: '2dof', 3: '3dof'}
JOINT_DOF = {0: 0, 1: 1, 2: 2, 3: 3}
DEG = 57.29577951308232
REORDER_WINDOW = 1000  # an ORIENT this many seqs behind the last shown is a restarted filter, not a late one


class BadMessage(Exception):
    pass


def finite(*v):
    return all(isinstance(x, (int, float)) and math.isfinite(x) for x in v)


def config_hand(text):
    """The hand model's name and segment lengths of a session config's text (the launcher's format:
    [hand] model =, [segment NAME] length_m =; '#' comments). Returns (model or None, {segment: m});
    a length that is not a positive number is left out (the launcher would refuse the config)."""
    model, lengths, section = None, {}, None
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        if line.startswith('[') and line.endswith(']'):
            section = line[1:-1].split()
            continue
        key, sep, val = line.partition('=')
        if not sep or not section:
            continue
        key, val = key.strip(), val.strip()
        if section == ['hand'] and key == 'model':
            model = val
        elif len(section) == 2 and section[0] == 'segment':
            lengths.setdefault(section[1], DEFAULT_LENGTH_M)
            if key == 'length_m':
                try:
                    v = float(val)
                except ValueError:
                    continue
                if math.isfinite(v) and v > 0:
                    lengths[section[1]] = v
    return model, lengths


def shipped_models(folder=CONFIGS):
    """{model name: (config file name, {segment: length_m})} from the shipped configs/*.conf (the first
    file, by name, of each model)."""
    out = {}
    try:
        names = sorted(f for f in os.listdir(folder) if f.endswith('.conf'))
    except OSError:
        return out
    for f in names:
        try:
            with open(os.path.join(folder, f), encoding='utf-8', errors='replace') as fh:
                model, lengths = config_hand(fh.read())
        except OSError:
            continue
        if model and lengths and model not in out:
            out[model] = (f'configs/{f}', lengths)
    return out


def check_hand(m):
    """HAND_JOINTS as the page draws it, or BadMessage: the flat arrays' lengths, one root, parents in
    range without a cycle, known joint types, unit quaternions, finite numbers, bounded names."""
    n = m.n_segments
    if not 1 <= n <= MAX_SEGMENTS:
        raise BadMessage(f'n_segments {n} not in 1..{MAX_SEGMENTS}')
    if m.n_q != 4 * n or len(m.q_wxyz) != 4 * n:
        raise BadMessage(f'n_q {m.n_q} != 4 n_segments ({4 * n})')
    if m.n_angles != 3 * n or len(m.angle_rad) != 3 * n:
        raise BadMessage(f'n_angles {m.n_angles} != 3 n_segments ({3 * n})')
    for what in ('segment', 'sensor', 'parent', 'joint', 'residual_rad', 'heading_offset_rad', 'flags'):
        if len(getattr(m, what)) != n:
            raise BadMessage(f'{what}: {len(getattr(m, what))} entries for {n} segments')
    for v in [m.model, m.heading] + list(m.segment) + list(m.sensor):
        if not isinstance(v, str) or len(v) > MAX_NAME:
            raise BadMessage(f'a name longer than {MAX_NAME} characters')
    if len(set(m.segment)) != n:
        raise BadMessage('a segment name used twice')
    roots = [i for i in range(n) if m.parent[i] == -1]
    if len(roots) != 1:
        raise BadMessage(f'{len(roots)} root segments (parent -1), not one')
    for i in range(n):
        p = m.parent[i]
        if p != -1 and not 0 <= p < n or p == i:
            raise BadMessage(f'segment {i}: parent {p} out of range')
        if m.joint[i] not in JOINT_NAMES:
            raise BadMessage(f'segment {i}: unknown joint type {m.joint[i]}')
    for i in range(n):  # every chain reaches the root within n steps, or there is a cycle
        j, k = i, 0
        while m.parent[j] != -1:
            j, k = m.parent[j], k + 1
            if k > n:
                raise BadMessage(f'segment {i}: its parents form a cycle')
    q = list(m.q_wxyz)
    if not finite(*q, *m.angle_rad, *m.residual_rad, *m.heading_offset_rad):
        raise BadMessage('a quaternion, angle or residual not finite')
    for i in range(n):
        qn = math.sqrt(sum(x * x for x in q[4 * i:4 * i + 4]))
        if abs(qn - 1.0) > 1e-3:
            raise BadMessage(f'segment {i}: orientation not a unit quaternion (norm {qn:.4g})')


class State:
    def __init__(self, stale_s=1.0, config=None, shipped=None):
        self.lock = threading.Lock()
        self.sensors = {}
        self.last_rx = {}  # sensor -> time.monotonic() of its last estimate shown
        self.pose = None
        self.source = 'live'
        self.replay = None  # replay progress (--log)
        self.stale_s = stale_s
        self.t0 = time.time()
        self.received = 0    # messages handed to the viewer on its channels
        self.bad = 0         # of those, not usable: undecodable, wrong type, non-finite values (skipped)
        self.bad_by_channel = {}
        self.last_bad = ''
        self.late = 0        # estimates older than the one shown (out of order): skipped
        self.receiver = {'running': False, 'errors': 0, 'restarts': 0, 'last_error': ''}
        self.child = None
        self.hands = {}      # 'HAND_JOINTS' / 'HAND_JOINTS_TRUTH' -> the last message shown (dict)
        self.hand_n = {}     # channel -> messages shown
        # the segments' lengths: --config (path, text), the log's HT_SESSION config, the shipped configs
        self.config = None
        if config is not None:
            with open(config, encoding='utf-8', errors='replace') as fh:
                self.config = (config, config_hand(fh.read()))
        self.session_config = None  # (session id, (model, lengths)) of the last HT_SESSION
        self.shipped = shipped_models() if shipped is None else shipped

    def sensor(self, name):
        if name not in self.sensors and len(self.sensors) >= MAX_SENSORS:
            raise BadMessage(f'more than {MAX_SENSORS} sensors')
        return self.sensors.setdefault(name, {'q': [1, 0, 0, 0], 'flags': 0, 'mode': '', 'seq': -1, 'n': 0,
                                              'rate_hz': 0.0, 'driver': 'unknown', 'static': False,
                                              'alpha': None, 'mu': None, 'mag_disturbed': False})

    def reset_order(self):
        """A new pass over a log: its seqs start again."""
        with self.lock:
            for s in self.sensors.values():
                s['seq'] = -1
                s.pop('diag_seq', None)
            for h in self.hands.values():
                h['utime'] = None

    def handle(self, channel, data):
        """One message from LCM or a log. Never raises: what cannot be used is counted and skipped."""
        try:
            with self.lock:
                self.received += 1
                self._handle(channel, data)
        except Exception as e:  # noqa: BLE001 - whatever a hostile datagram makes a decoder raise
            with self.lock:
                self.bad += 1
                ch = channel if isinstance(channel, str) else repr(channel)
                ch = ch[:64]
                if ch in self.bad_by_channel or len(self.bad_by_channel) < MAX_SENSORS:
                    self.bad_by_channel[ch] = self.bad_by_channel.get(ch, 0) + 1
                self.last_bad = f'{ch}: {type(e).__name__}: {str(e)[:120]}'

    def _handle(self, channel, data):
        if channel.startswith('ORIENT_'):
            o = orient_t.decode(data)
            if channel != 'ORIENT_' + o.sensor.upper():
                return  # a secondary mode (ORIENT_<SENSOR>_<MODE>): the view follows the primary one
            q = list(o.q_wxyz)
            n2 = sum(x * x for x in q) if finite(*q) else float('nan')
            if not (0.5 < n2 < 2.0):
                raise BadMessage(f'quaternion {q} is not a unit quaternion')
            s = self.sensor(o.sensor)
            if s['seq'] - REORDER_WINDOW < o.seq <= s['seq']:
                self.late += 1  # an older estimate after a newer one (a multicast log need not be in order)
                return
            s.update(q=q, flags=o.flags, mode=o.mode, seq=o.seq, n=s['n'] + 1,
                     mag_disturbed=bool(o.flags & orient_t.FLAG_MAG_DISTURBED), static=bool(o.flags & orient_t.FLAG_STATIC))
            self.last_rx[o.sensor] = time.monotonic()
        elif channel.startswith('FILTER_DIAG_'):
            d = filter_diag_t.decode(data)
            if channel == 'FILTER_DIAG_' + d.sensor.upper():
                if not finite(d.alpha, d.mu):
                    raise BadMessage('alpha/mu not finite')
                s = self.sensor(d.sensor)
                if s.get('diag_seq', -1) - REORDER_WINDOW < d.seq <= s.get('diag_seq', -1):
                    self.late += 1
                    return
                s.update(alpha=d.alpha, mu=d.mu, diag_seq=d.seq)
        elif channel.startswith('DRIVER_STATUS_'):
            d = driver_status_t.decode(data)
            if not finite(d.measured_rate_hz):
                raise BadMessage('measured_rate_hz not finite')
            self.sensor(d.sensor).update(rate_hz=d.measured_rate_hz, driver=STATE_NAMES.get(d.state, str(d.state)),
                                         serial=d.serial_number, errors=d.n_checksum_errors + d.n_rejected,
                                         reconnects=d.n_reconnects)
        elif channel == 'HAND_POSE':
            p = hand_pose_t.decode(data)
            if not finite(p.flexion_rad):
                raise BadMessage('flexion not finite')
            self.pose = {'flexion_deg': p.flexion_rad * 57.29577951308232, 'valid': bool(p.valid)}
        elif channel in ('HAND_JOINTS', 'HAND_JOINTS_TRUTH'):
            m = hand_joints_t.decode(data)
            check_hand(m)
            last = self.hands.get(channel)
            if last and last['utime'] is not None and last['utime'] - HAND_LATE_WINDOW_US < m.utime <= last['utime']:
                self.late += 1  # an older step after a newer one (a multicast log need not be in order)
                return
            n = m.n_segments
            self.hands[channel] = {
                'utime': m.utime, 'model': m.model, 'heading': m.heading,
                'segments': [{'name': m.segment[i], 'sensor': m.sensor[i], 'parent': m.parent[i],
                              'joint': JOINT_NAMES[m.joint[i]], 'q': list(m.q_wxyz[4 * i:4 * i + 4]),
                              'angles_deg': [a * DEG for a in m.angle_rad[3 * i:3 * i + JOINT_DOF[m.joint[i]]]],
                              'residual_deg': m.residual_rad[i] * DEG, 'flags': m.flags[i],
                              'valid': bool(m.flags[i] & hand_joints_t.FLAG_VALID),
                              'low_quality': bool(m.flags[i] & hand_joints_t.FLAG_LOW_QUALITY),
                              'heading_weak': bool(m.flags[i] & hand_joints_t.FLAG_HEADING_WEAK)} for i in range(n)]}
            self.hand_n[channel] = self.hand_n.get(channel, 0) + 1
            self.hands[channel]['rx'] = time.monotonic()
        elif channel == 'HT_SESSION':
            m = session_t.decode(data)
            model, lengths = config_hand(m.config)
            if lengths:
                self.session_config = (m.session_id[:MAX_NAME], (model, lengths))

    def lengths(self, hand):
        """Each segment's length (m) and where the lengths came from."""
        names = [s['name'] for s in hand['segments']]
        cands = []
        if self.config:
            cands.append((f'--config {os.path.basename(self.config[0])}', self.config[1][1]))
        if self.session_config:
            cands.append((f'the session config (HT_SESSION {self.session_config[0]})', self.session_config[1][1]))
        if hand['model'] in self.shipped:
            f, lens = self.shipped[hand['model']]
            cands.append((f'{f} (model {hand["model"]})', lens))
        for src, lens in cands:
            if any(x in lens for x in names):  # a config of another hand names none of these segments
                return [lens.get(x, DEFAULT_LENGTH_M) for x in names], src
        return [DEFAULT_LENGTH_M] * len(names), f'the default {DEFAULT_LENGTH_M} m (no config names these segments)'

    def snapshot(self):
        with self.lock:
            now = time.monotonic()
            sensors = json.loads(json.dumps(self.sensors))
            for name, s in sensors.items():
                t = self.last_rx.get(name)
                s['age_s'] = None if t is None else round(now - t, 3)
                s['stale'] = t is None or now - t > self.stale_s
            hands = {}
            for ch, h in self.hands.items():
                h = json.loads(json.dumps(h))
                h['lengths_m'], h['lengths_from'] = self.lengths(h)
                h['n'] = self.hand_n.get(ch, 0)
                rx = h.pop('rx', None)
                h['age_s'] = None if rx is None else round(now - rx, 3)
                h['stale'] = rx is None or now - rx > self.stale_s
                hands['truth' if ch == 'HAND_JOINTS_TRUTH' else 'hand'] = h
            return {'t': time.time() - self.t0, 'source': self.source, 'sensors': sensors, 'pose': self.pose,
                    'hand': hands.get('hand'), 'hand_truth': hands.get('truth'), 'stale_s': self.stale_s, 'received': self.received, 'bad': self.bad,
                    'bad_by_channel': dict(self.bad_by_channel), 'last_bad': self.last_bad, 'late': self.late,
                    'receiver': dict(self.receiver), 'replay': dict(self.replay) if self.replay else None}

    def export(self):
        """The receiver child's state for the viewer process (one JSON line)."""
        with self.lock:
            return {'sensors': self.sensors, 'last_rx': self.last_rx, 'pose': self.pose, 'hands': self.hands,
                    'hand_n': self.hand_n, 'session_config': self.session_config, 'received': self.received,
                    'bad': self.bad, 'bad_by_channel': self.bad_by_channel, 'last_bad': self.last_bad,
                    'late': self.late, 'receiver': self.receiver}

    def merge(self, child, base):
        """Takes the receiver child's state; base: the counters of the children that died before it."""
        with self.lock:
            for name, s in child['sensors'].items():
                if name in self.sensors or len(self.sensors) < MAX_SENSORS:
                    s['n'] += base.get('n', {}).get(name, 0)  # estimates shown, over every receiver
                    self.sensors[name] = s
            self.last_rx.update(child['last_rx'])
            if child['pose'] is not None:
                self.pose = child['pose']
            self.hands.update(child['hands'])
            for ch, n in child['hand_n'].items():
                self.hand_n[ch] = base.get('hand_n', {}).get(ch, 0) + n
            if child['session_config']:
                self.session_config = child['session_config']
            for k in ('received', 'bad', 'late'):
                setattr(self, k, base.get(k, 0) + child[k])
            for ch, n in child['bad_by_channel'].items():
                self.bad_by_channel[ch] = base.get('bad_by_channel', {}).get(ch, 0) + n
            if child['last_bad']:
                self.last_bad = child['last_bad']
            self.receiver['running'] = child['receiver']['running']
            if child['receiver']['last_error']:
                self.receiver['last_error'] = child['receiver']['last_error']
            self.receiver['errors'] = base.get('errors', 0) + child['receiver']['errors']

    def receiver_error(self, what):
        with self.lock:
            self.receiver['errors'] += 1
            self.receiver['last_error'] = what[:200]
        print(f'ht-viewer: warning: {what}', file=sys.stderr, flush=True)


def receive_child(url, stale_s):
    """The receiver process (ht-viewer --receiver-child): liblcm's receive path and the decoding, with
    the state on stdout 30 times a second. A process, not a thread, because a datagram can crash
    liblcm itself (1.3-1.5: an LC02 datagram whose channel has no NUL makes it hand the handler a
    payload of -1 bytes; the Python binding then dies of SIGSEGV): the viewer restarts it."""
    state = State(stale_s)
    stop = threading.Event()
    th = threading.Thread(target=live_loop, args=(state, url, stop), daemon=True)
    th.start()
    try:
        while th.is_alive():
            time.sleep(1 / 30)
            sys.stdout.write(json.dumps(state.export()) + '\n')
            sys.stdout.flush()
    except (BrokenPipeError, KeyboardInterrupt):
        pass
    stop.set()


def live_loop(state, url, stop):
    """The LCM receive loop: survives anything Python can catch (a failed set-up is retried, a failed
    read counted)."""
    while not stop.is_set():
        try:
            lc = lcm.LCM(url) if url else lcm.LCM()
            lc.subscribe(CHANNELS, state.handle)
        except Exception as e:  # noqa: BLE001
            state.receiver_error(f'cannot listen on {url or "the default LCM URL"}: {e}; retrying in 1 s')
            stop.wait(1.0)
            continue
        with state.lock:
            state.receiver['running'] = True
        while not stop.is_set():
            try:
                lc.handle_timeout(100)
            except Exception as e:  # noqa: BLE001 - e.g. a channel name that is not UTF-8
                state.receiver_error(f'LCM receive: {type(e).__name__}: {e}')
                with state.lock:
                    state.bad += 1
                    state.last_bad = f'(receive) {type(e).__name__}: {str(e)[:120]}'
        with state.lock:
            state.receiver['running'] = False


def live(state, url, stale_s, stop):
    """Runs the receiver child and restarts it when it dies (backoff 0.2 s doubling to 5 s); what the
    dead ones counted is kept, the restarts and their cause are counted."""
    import signal as sig
    base = {}
    backoff = 0.2
    me = os.path.abspath(__file__)
    while not stop.is_set():
        t_start = time.monotonic()
        child = subprocess.Popen([sys.executable, me, '--receiver-child', '--lcm-url', url, '--stale-s', str(stale_s)],
                                 stdout=subprocess.PIPE, text=True)
        with state.lock:
            state.child = child
        last = None
        for line in child.stdout:
            try:
                last = json.loads(line)
            except ValueError:
                continue
            state.merge(last, base)
        rc = child.wait()
        if stop.is_set():
            return
        if last:
            for k in ('received', 'bad', 'late'):
                base[k] = base.get(k, 0) + last[k]
            base['errors'] = base.get('errors', 0) + last['receiver']['errors']
            bn = base.setdefault('n', {})
            for name, sn in last['sensors'].items():
                bn[name] = bn.get(name, 0) + sn['n']
            bb = base.setdefault('bad_by_channel', {})
            for ch, n in last['bad_by_channel'].items():
                bb[ch] = bb.get(ch, 0) + n
            bh = base.setdefault('hand_n', {})
            for ch, n in last['hand_n'].items():
                bh[ch] = bh.get(ch, 0) + n
        why = f'signal {sig.Signals(-rc).name}' if rc < 0 else f'exit code {rc}'
        if time.monotonic() - t_start > 10:
            backoff = 0.2
        with state.lock:
            state.receiver['running'] = False
            state.receiver['restarts'] = state.receiver.get('restarts', 0) + 1
            state.receiver['last_error'] = f'the LCM receiver died ({why}; a datagram liblcm cannot take?): restarted'
        print(f'ht-viewer: warning: the LCM receiver died ({why}); restarting in {backoff:.1f} s', file=sys.stderr, flush=True)
        stop.wait(backoff)
        backoff = min(backoff * 2, 5.0)


def replay(state, path, speed, loop, stop, max_gap_s=5.0):
    """Plays a log at its recorded pace. The log need not be in time order (a multicast log is not:
    an estimate can be logged before its sample): late events are played at once (and the view keeps
    the newest estimate per sensor, by seq); a jump of the time stamps by more than max_gap_s either
    way is not waited for (counted in replay.jumps)."""
    prog = {'events': 0, 'passes': 0, 'jumps': 0, 'late_events': 0, 'done': False, 'error': '', 'damage': ''}
    with state.lock:
        state.replay = prog
    while not stop.is_set():
        ref_ts = ref_wall = hi = None
        try:
            log = htlog.Log(path)
            for ts, channel, data in log.raw():
                if stop.is_set():
                    return
                if hi is None or abs(ts - hi) > max_gap_s * 1e6:
                    if hi is not None:
                        with state.lock:
                            prog['jumps'] += 1
                    ref_ts, ref_wall, hi = ts, time.monotonic(), ts
                elif ts > hi:
                    hi = ts
                    wait = ref_wall + (hi - ref_ts) * 1e-6 / speed - time.monotonic()
                    if wait > 0:
                        stop.wait(wait)
                else:
                    with state.lock:
                        prog['late_events'] += ts < hi
                state.handle(channel, data)
                with state.lock:
                    prog['events'] += 1
            damage = log.damage_text()
            if damage and not prog['damage']:  # a damaged log: what could be read was played; said once
                with state.lock:
                    prog['damage'] = damage[:200]
                print(f'ht-viewer: warning: {path}: damaged log: {damage}', file=sys.stderr, flush=True)
        except Exception as e:  # noqa: BLE001 - the log cannot be read: say so, keep what was shown
            with state.lock:
                prog['error'] = f'{type(e).__name__}: {e}'[:200]
            print(f'ht-viewer: warning: {path}: {e}', file=sys.stderr, flush=True)
        with state.lock:
            prog['passes'] += 1
        if not loop or prog['error']:
            break
        state.reset_order()
    with state.lock:
        prog['done'] = True


def own_hosts(host, allow):
    hosts = {'127.0.0.1', 'localhost', '[::1]'}
    if host not in ('', '0.0.0.0', '::'):
        hosts.add(f'[{host}]' if ':' in host else host.lower())
    for h in (socket.gethostname(), socket.getfqdn()):
        if h:
            hosts.add(h.lower())
    for o in allow:
        if o != '*':
            h = urllib.parse.urlsplit(o).hostname
            if h:
                hosts.add(f'[{h}]' if ':' in h else h)
    return hosts


def is_ip_literal(h):
    try:
        ipaddress.ip_address(h.strip('[]'))
        return True
    except ValueError:
        return False


def split_hostport(hp):
    """'host:port' or '[v6]:port' -> (host, port or None), lower-cased host."""
    hp = hp.strip().lower()
    if hp.startswith('['):
        h, _, rest = hp.partition(']')
        return h + ']', rest[1:] if rest.startswith(':') else None
    h, sep, p = hp.rpartition(':')
    return (h, p) if sep else (hp, None)


class Access:
    """Which Host headers and Origins the server answers (DNS rebinding, cross-site WebSocket reads)."""

    def __init__(self, host, port, allow):
        self.port = str(port)
        self.any_origin = '*' in allow
        self.wildcard = host in ('', '0.0.0.0', '::')
        self.hosts = own_hosts(host, allow)
        self.origins = {f'http://{h}:{port}' for h in self.hosts} | {o.rstrip('/').lower() for o in allow if o != '*'}
        self.refused = 0

    def host_ok(self, host_header):
        if host_header is None:
            return True  # HTTP/1.0 clients; browsers always send Host
        h, _ = split_hostport(host_header)
        return self.any_origin or h in self.hosts or (self.wildcard and is_ip_literal(h))

    def origin_ok(self, origin, host_header):
        if origin is None:
            return True  # not a browser (browsers always send Origin on a WebSocket)
        o = origin.rstrip('/').lower()
        if self.any_origin or o in self.origins:
            return True
        # reached on an address of a wildcard listener: that address is its own origin (an IP literal
        # cannot be rebound to another site)
        if self.wildcard and host_header and o == f'http://{host_header.strip().lower()}':
            h, _ = split_hostport(host_header)
            return is_ip_literal(h)
        return False


async def serve(state, host, port, access):
    import websockets
    from websockets.http11 import Response
    from websockets.datastructures import Headers

    clients = {}  # ws -> flow state
    import collections
    sent = collections.deque(maxlen=300)  # (t, {sensor: q}) of the states sent, ~10 s: GET /sent (the tests)

    def response(status, reason, ctype, body, *extra):
        # websockets closes the connection after an HTTP response (it is no HTTP/1.1 server): say so, or a
        # keep-alive client (Node's fetch, a browser) sends its next request on a connection the server is
        # closing and gets a reset ("fetch failed": browser_viewer, seen under load)
        return Response(status, reason, Headers([('Content-Type', ctype), ('Content-Length', str(len(body))),
                                                 ('Connection', 'close'), *extra]), body)

    def refuse(why):
        access.refused += 1
        print(f'ht-viewer: refused a request: {why}', file=sys.stderr, flush=True)
        return response(403, 'Forbidden', 'text/plain', (why + '\n').encode())

    def http(connection, request):
        path = request.path.split('?')[0]
        host_h = request.headers.get('Host')
        if not access.host_ok(host_h):
            return refuse(f'Host {host_h!r} is not this viewer (start it with --allow-origin to add one)')
        if path == '/ws':
            origin = request.headers.get('Origin')
            if not access.origin_ok(origin, host_h):
                return refuse(f'WebSocket from origin {origin!r} refused: only the viewer\'s own page may read '
                              f'the stream (--allow-origin {origin} to allow it)')
            return None  # upgrade to WebSocket
        if path == '/state':
            snap = state.snapshot()
            snap['refused_requests'] = access.refused
            body, ctype = json.dumps(snap).encode(), 'application/json'
        elif path == '/sent':
            body, ctype = json.dumps([{'t': t, 'q': q, **h} for t, q, h in sent]).encode(), 'application/json'
        else:
            if path == '/':
                path = '/index.html'
            base = THREE_DIR if path.startswith('/three.') else STATIC  # three.js from the local npm install
            f = os.path.normpath(os.path.join(base, path.lstrip('/')))
            if not f.startswith(base + os.sep) or not os.path.isfile(f):
                return response(404, 'Not Found', 'text/plain', b'not found\n')
            body = open(f, 'rb').read()
            ctype = mimetypes.guess_type(f)[0] or 'application/octet-stream'
            if f.endswith('.js'):
                ctype = 'text/javascript'
        return response(200, 'OK', ctype, body, ('Cache-Control', 'no-store'))

    # flow control: a client has at most one state in flight; the page answers each with "ack" and gets
    # the newest state then, so a slow page (a busy machine) skips states instead of queueing them and
    # showing an ever older pose. A client that does not answer gets one state a second.
    async def handler(ws):
        clients[ws] = {'inflight': False, 'sent': 0.0}
        try:
            async for _ in ws:
                clients[ws]['inflight'] = False
        finally:
            clients.pop(ws, None)

    async def broadcast():
        while True:
            await asyncio.sleep(1 / 30)
            now = time.monotonic()
            ready = [ws for ws, c in list(clients.items()) if not c['inflight'] or now - c['sent'] > 1.0]
            if ready:
                snap = state.snapshot()
                snap['refused_requests'] = access.refused
                msg = json.dumps(snap)
                sent.append((snap['t'], {name: s['q'] for name, s in snap['sensors'].items()},
                             {k: {'utime': h['utime'], 'names': [x['name'] for x in h['segments']],
                                  'q': [x['q'] for x in h['segments']], 'lengths_m': h['lengths_m'],
                                  'angles_deg': [x['angles_deg'] for x in h['segments']]}
                              for k, h in (('hand', snap['hand']), ('hand_truth', snap['hand_truth'])) if h}))
                for ws in ready:
                    c = clients.get(ws)
                    if c is None:
                        continue
                    c['inflight'], c['sent'] = True, now
                    try:
                        await ws.send(msg)
                    except Exception:
                        clients.pop(ws, None)

    # SIGTERM and SIGINT stop the loop from inside it (an exception thrown into whatever the loop was
    # doing could leave a connection to its close timeout); each connection's closing handshake is then
    # given 1 s, so the viewer exits within seconds even with a page that stopped answering
    import signal
    stopping = asyncio.Event()
    loop = asyncio.get_running_loop()
    for s in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(s, stopping.set)
    async with websockets.serve(handler, host, port, process_request=http, close_timeout=1):
        print(f'ht-viewer: open http://{host}:{port}/', flush=True)
        sender = asyncio.ensure_future(broadcast())
        await stopping.wait()
        sender.cancel()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--port', type=int, default=8642)
    ap.add_argument('--host', default='127.0.0.1')
    ap.add_argument('--lcm-url', default=os.environ.get('LCM_DEFAULT_URL', ''))
    ap.add_argument('--log', help='replay this LCM log instead of listening')
    ap.add_argument('--speed', type=float, default=1.0)
    ap.add_argument('--loop', action='store_true')
    ap.add_argument('--max-gap-s', type=float, default=5.0,
                    help='replay: a jump of the log\'s time stamps larger than this is not waited for (default 5)')
    ap.add_argument('--stale-s', type=float, default=1.0,
                    help='a sensor with no estimate for this long is shown as stale (default 1.0)')
    ap.add_argument('--config', metavar='SESSION.conf',
                    help='the session config: the hand\'s segment lengths for the skeleton ([segment NAME] length_m)')
    ap.add_argument('--receiver-child', action='store_true', help=argparse.SUPPRESS)
    ap.add_argument('--allow-origin', action='append', default=[], metavar='ORIGIN',
                    help='also let pages of ORIGIN (e.g. http://lab-pc:8642) read the stream; "*": any page')
    a = ap.parse_args()
    if a.receiver_child:
        return receive_child(a.lcm_url, a.stale_s)
    if not os.path.isfile(THREE):
        sys.exit(f'ht-viewer: error: {THREE} missing: run scripts/deps.sh --with-viewer (npm install in tools/viewer)')
    if a.log and not os.path.isfile(a.log):
        sys.exit(f'ht-viewer: error: {a.log}: no such file')
    if not (0 < a.port < 65536) or a.speed <= 0 or a.stale_s <= 0 or a.max_gap_s <= 0:
        print('ht-viewer: error: --port must be 1..65535 and --speed, --stale-s, --max-gap-s > 0', file=sys.stderr)
        sys.exit(2)
    try:
        state = State(a.stale_s, a.config)
    except OSError as e:
        sys.exit(f'ht-viewer: error: --config {a.config}: {e.strerror}')
    stop = threading.Event()
    if a.log:
        state.source = os.path.basename(a.log)
        th = threading.Thread(target=replay, args=(state, a.log, a.speed, a.loop, stop, a.max_gap_s), daemon=True)
    else:
        th = threading.Thread(target=live, args=(state, a.lcm_url, a.stale_s, stop), daemon=True)
    th.start()
    try:
        asyncio.run(serve(state, a.host, a.port, Access(a.host, a.port, a.allow_origin)))
    except KeyboardInterrupt:
        pass
    except OSError as e:
        sys.exit(f'ht-viewer: error: cannot listen on {a.host}:{a.port}: {e.strerror}')
    finally:
        stop.set()
        if state.child is not None and state.child.poll() is None:
            state.child.terminate()
            try:
                state.child.wait(3)
            except subprocess.TimeoutExpired:
                print('ht-viewer: warning: the LCM receiver did not stop in 3 s of SIGTERM: killed', file=sys.stderr)
                state.child.kill()
                state.child.wait()


if __name__ == '__main__':
    import signal
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    main()
