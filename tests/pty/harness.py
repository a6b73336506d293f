"""Shared helpers for the multi-process tests: start processes, collect LCM traffic."""
import json, os, signal, subprocess, sys, tempfile, threading, time

import lcm

BIN = os.environ.get('HT_BIN', '')


def fail(msg):
    print(f'FAIL: {msg}')
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print(f'ok: {msg}')


class Bus:
    """Subscribes in a thread and keeps every decoded message, with receive time."""

    def __init__(self, url, types):
        self.lc = lcm.LCM(url)
        self.msgs = {}
        self.lock = threading.Lock()
        self.stop = False
        for pattern, t in types.items():
            self.lc.subscribe(pattern, self._handler(t)).set_queue_capacity(1000000)
        self.th = threading.Thread(target=self._run, daemon=True)
        self.th.start()

    def _handler(self, t):
        def h(ch, data):
            m = t.decode(data)
            with self.lock:
                self.msgs.setdefault(ch, []).append((time.monotonic(), m))
        return h

    def _run(self):
        while not self.stop:
            self.lc.handle_timeout(50)

    def get(self, ch):
        with self.lock:
            return list(self.msgs.get(ch, []))

    def wait_for(self, ch, pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for _, m in self.get(ch):
                if pred(m):
                    return m
            time.sleep(0.02)
        return None

    def close(self):
        self.stop = True
        self.th.join(2)


class Proc:
    def __init__(self, args, env=None, name=None):
        self.name = name or os.path.basename(args[0])
        self.log = tempfile.NamedTemporaryFile('w+', prefix=self.name + '-', suffix='.log', delete=False)
        self.p = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT, env=env)

    def stop(self, sig=signal.SIGTERM, timeout=5):
        if self.p.poll() is None:
            self.p.send_signal(sig)
            try:
                self.p.wait(timeout)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()
                fail(f'{self.name} did not exit within {timeout} s of signal {sig}')
        return self.p.returncode

    def output(self):
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()


def wait_file(path, timeout=5.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if os.path.exists(path):
            return True
        time.sleep(0.02)
    return False


def read_json(path):
    with open(path) as f:
        return json.load(f)
