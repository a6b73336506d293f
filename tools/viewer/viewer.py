#!/usr/bin/env python3
"""ht-viewer: the glove in 3D in a browser, live from LCM or replaying a log.

usage: ht-viewer [--port 8642] [--host 127.0.0.1] [--lcm-url URL] [--log FILE [--speed S] [--loop]]

Serves http://HOST:PORT/ (the page, three.js from the local npm install) and a
WebSocket at /ws that streams the state ~30 times a second: per sensor the
primary ORIENT_* quaternion and flags, FILTER_DIAG_* (stillness, alpha, mu),
DRIVER_STATUS_* (rate, state), and HAND_POSE. GET /state returns the same JSON.
"""
import argparse, asyncio, json, mimetypes, os, sys, threading, time

import lcm
from ht import driver_status_t, filter_diag_t, hand_pose_t, orient_t

HERE = os.path.dirname(os.path.abspath(__file__))
STATIC = os.path.join(HERE, 'static')
THREE_DIR = os.path.join(HERE, 'node_modules', 'three', 'build')
THREE = os.path.join(THREE_DIR, 'three.module.js')
STATE_NAMES = {0: 'starting', 1: 'configuring', 2: 'streaming', 3: 'disconnected', 4: 'stalled', 5: 'stopped', 6: 'error'}


class State:
    def __init__(self):
        self.lock = threading.Lock()
        self.sensors = {}
        self.pose = None
        self.source = 'live'
        self.t0 = time.time()

    def sensor(self, name):
        return self.sensors.setdefault(name, {'q': [1, 0, 0, 0], 'flags': 0, 'mode': '', 'seq': -1, 'n': 0,
                                              'rate_hz': 0.0, 'driver': 'unknown', 'static': False,
                                              'alpha': None, 'mu': None, 'mag_disturbed': False})

    def handle(self, channel, data):
        with self.lock:
            if channel.startswith('ORIENT_'):
                o = orient_t.decode(data)
                if channel != 'ORIENT_' + o.sensor.upper():
                    return  # a secondary mode (ORIENT_<SENSOR>_<MODE>): the view follows the primary one
                s = self.sensor(o.sensor)
                s.update(q=list(o.q_wxyz), flags=o.flags, mode=o.mode, seq=o.seq, n=s['n'] + 1,
                         mag_disturbed=bool(o.flags & orient_t.FLAG_MAG_DISTURBED), static=bool(o.flags & orient_t.FLAG_STATIC))
            elif channel.startswith('FILTER_DIAG_'):
                d = filter_diag_t.decode(data)
                if channel == 'FILTER_DIAG_' + d.sensor.upper():
                    self.sensor(d.sensor).update(alpha=d.alpha, mu=d.mu)
            elif channel.startswith('DRIVER_STATUS_'):
                d = driver_status_t.decode(data)
                self.sensor(d.sensor).update(rate_hz=d.measured_rate_hz, driver=STATE_NAMES.get(d.state, str(d.state)),
                                             serial=d.serial_number, errors=d.n_checksum_errors + d.n_rejected,
                                             reconnects=d.n_reconnects)
            elif channel == 'HAND_POSE':
                p = hand_pose_t.decode(data)
                self.pose = {'flexion_deg': p.flexion_rad * 57.29577951308232, 'valid': bool(p.valid)}

    def snapshot(self):
        with self.lock:
            return {'t': time.time() - self.t0, 'source': self.source, 'sensors': json.loads(json.dumps(self.sensors)),
                    'pose': self.pose}


def live(state, url, stop):
    lc = lcm.LCM(url) if url else lcm.LCM()
    lc.subscribe('ORIENT_.*|FILTER_DIAG_.*|DRIVER_STATUS_.*|HAND_POSE', state.handle)
    while not stop.is_set():
        lc.handle_timeout(100)


def replay(state, path, speed, loop, stop):
    while not stop.is_set():
        t_log0 = t_wall0 = None
        for ev in lcm.EventLog(path, 'r'):
            if stop.is_set():
                return
            if t_log0 is None:
                t_log0, t_wall0 = ev.timestamp, time.time()
            wait = (ev.timestamp - t_log0) * 1e-6 / speed - (time.time() - t_wall0)
            if wait > 0:
                time.sleep(wait)
            state.handle(ev.channel, ev.data)
        if not loop:
            return


async def serve(state, host, port):
    import websockets
    from websockets.http11 import Response
    from websockets.datastructures import Headers

    clients = set()

    def http(connection, request):
        path = request.path.split('?')[0]
        if path == '/ws':
            return None  # upgrade to WebSocket
        if path == '/state':
            body, ctype = json.dumps(state.snapshot()).encode(), 'application/json'
        else:
            if path == '/':
                path = '/index.html'
            base = THREE_DIR if path.startswith('/three.') else STATIC  # three.js from the local npm install
            f = os.path.normpath(os.path.join(base, path.lstrip('/')))
            if not f.startswith(base + os.sep) or not os.path.isfile(f):
                return Response(404, 'Not Found', Headers([('Content-Type', 'text/plain')]), b'not found\n')
            body = open(f, 'rb').read()
            ctype = mimetypes.guess_type(f)[0] or 'application/octet-stream'
            if f.endswith('.js'):
                ctype = 'text/javascript'
        return Response(200, 'OK', Headers([('Content-Type', ctype), ('Content-Length', str(len(body))),
                                            ('Cache-Control', 'no-store')]), body)

    async def handler(ws):
        clients.add(ws)
        try:
            async for _ in ws:
                pass
        finally:
            clients.discard(ws)

    async def broadcast():
        while True:
            await asyncio.sleep(1 / 30)
            if clients:
                msg = json.dumps(state.snapshot())
                for ws in list(clients):
                    try:
                        await ws.send(msg)
                    except Exception:
                        clients.discard(ws)

    async with websockets.serve(handler, host, port, process_request=http):
        print(f'ht-viewer: open http://{host}:{port}/', flush=True)
        await broadcast()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--port', type=int, default=8642)
    ap.add_argument('--host', default='127.0.0.1')
    ap.add_argument('--lcm-url', default=os.environ.get('LCM_DEFAULT_URL', ''))
    ap.add_argument('--log', help='replay this LCM log instead of listening')
    ap.add_argument('--speed', type=float, default=1.0)
    ap.add_argument('--loop', action='store_true')
    a = ap.parse_args()
    if not os.path.isfile(THREE):
        sys.exit(f'ht-viewer: error: {THREE} missing: run scripts/deps.sh --with-viewer (npm install in tools/viewer)')
    if a.log and not os.path.isfile(a.log):
        sys.exit(f'ht-viewer: error: {a.log}: no such file')
    if not (0 < a.port < 65536) or a.speed <= 0:
        print('ht-viewer: error: --port must be 1..65535 and --speed > 0', file=sys.stderr)
        sys.exit(2)
    state = State()
    stop = threading.Event()
    if a.log:
        state.source = os.path.basename(a.log)
        th = threading.Thread(target=replay, args=(state, a.log, a.speed, a.loop, stop), daemon=True)
    else:
        th = threading.Thread(target=live, args=(state, a.lcm_url, stop), daemon=True)
    th.start()
    try:
        asyncio.run(serve(state, a.host, a.port))
    except KeyboardInterrupt:
        pass
    except OSError as e:
        sys.exit(f'ht-viewer: error: cannot listen on {a.host}:{a.port}: {e.strerror}')
    finally:
        stop.set()


if __name__ == '__main__':
    import signal
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    main()
