"""ht-filter's I/O choices as a user sees them (run inside a private network namespace, like
every multicast test):

batching: above --batch-above-hz (default 4,000 samples/s in total, measured over >= 100 ms
  windows) the batched loop reads the socket once per --batch-us instead of at every datagram.
  Observable in the filter's own words: the info lines "input N samples/s: reading in batches"
  / "...: reading every datagram as it arrives" (its decision at each change) and, at the stop,
  "batched I/O: D datagrams in R reads". With --batch-us 10000 (10 ms):
  A. 5,000 samples/s, default threshold: it batches (some window is above 4,000), and every
     decision line agrees with 4,000 (N > 4000 exactly when it says "reading in batches");
  B. 1,500 samples/s with --batch-above-hz 1000: it batches, every decision agrees with 1,000,
     and it needs fewer reads: D/R > 3 (ideally 15 per 10 ms period);
  C. the same 1,500 samples/s with the default threshold: every decision agrees with 4,000, and
     D/R is below half of B's (the threshold decides, not the rate).
  In every run every sample read gives one estimate (samples in = estimates out). The checks
  hold on a loaded machine: a starved publisher sends in bursts, which moves the windows'
  rates and the filter's decisions, never their agreement with the threshold; the publisher's
  mean rate is 1.25-1.5x the threshold, so some window exceeds it. (RUN_SERIAL: no other test
  of the suite competes for the CPU meanwhile.)
out_url: with --out-url the estimates appear on the other URL (every one of them) and none on
  the input URL; with --io batched and with --io lcm.

usage: filter_io_test.py batching|out_url BIN_DIR PORT   (uses PORT .. PORT+1)
"""
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time

import lcm

GROUP = '239.255.76.67'


def url(port):
    return f'udpm://{GROUP}:{port}?ttl=0'


class Filter:
    def __init__(self, bin_dir, *args):
        self.p = subprocess.Popen([os.path.join(bin_dir, 'ht-filter'), *args], stderr=subprocess.PIPE, text=True)
        self.lines = []
        self.ready = threading.Event()
        self.t = threading.Thread(target=self._read, daemon=True)
        self.t.start()
        if not self.ready.wait(30):
            self.p.kill()
            sys.exit(f'FAIL: ht-filter did not start: {self.lines}')

    def _read(self):
        for line in self.p.stderr:
            self.lines.append(line.rstrip())
            if ' I/O' in line and 'modes ' in line:
                self.ready.set()

    def stop(self):
        self.p.send_signal(signal.SIGINT)
        rc = self.p.wait(30)
        self.t.join(5)
        text = '\n'.join(self.lines)
        if rc != 0:
            sys.exit(f'FAIL: ht-filter exited {rc}:\n{text}')
        return text


def stats(text):
    m = re.search(r'stopping: \d+ sensors, (\d+) samples in, .* (\d+) estimates out', text)
    b = re.search(r'batched I/O: (\d+) datagrams in (\d+) reads', text)
    if not m or not b:
        sys.exit(f'FAIL: no stop statistics in the filter log:\n{text}')
    return int(m.group(1)), int(m.group(2)), int(b.group(1)), int(b.group(2))


def blast(bin_dir, rate, secs, port):
    out = subprocess.run([os.path.join(bin_dir, 'lcm_blast'), str(rate), str(secs), '1', url(port)],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def decisions(text):
    """(rate, batching?) of every 'input N samples/s: ...' line."""
    return [(float(m.group(1)), m.group(2) == 'reading in batches')
            for m in re.finditer(r'input (\d+) samples/s: (reading in batches|reading every datagram as it arrives)', text)]


def batching(bin_dir, port):
    ok = True
    ratios = {}
    runs = [('A', 5000, [], 4000), ('B', 1500, ['--batch-above-hz', '1000'], 1000), ('C', 1500, [], 4000)]
    for name, rate, extra, thr in runs:
        f = Filter(bin_dir, '--lcm-url', url(port), '-m', 'gyro', '--diag-every', '0', '--batch-us', '10000', *extra)
        sent = blast(bin_dir, rate, 2, port)
        time.sleep(0.5)
        text = f.stop()
        n_in, n_out, dgrams, reads = stats(text)
        dec = decisions(text)
        ratios[name] = ratio = dgrams / max(reads, 1)
        wrong = [d for d in dec if d[1] != (d[0] > thr)]
        print(f'{name}: {rate} samples/s, threshold {thr}: sent {sent["sent"]}; filter: {n_in} samples in, {n_out} '
              f'estimates out, {dgrams} datagrams in {reads} reads ({ratio:.1f} per read); decisions: '
              + (', '.join(f'{r:.0f}/s {"batches" if b else "every datagram"}' for r, b in dec) or 'none'))
        good = not wrong and n_in == n_out and n_in >= 0.5 * sent['sent']
        if name in 'AB':
            good &= any(b for _, b in dec)
        if name == 'B':
            good &= ratio > 3
        if name == 'C':
            good &= ratio < ratios['B'] / 2
        if not good:
            print(f'  FAIL: {name}' + (f': decisions against the threshold {thr}: {wrong}' if wrong else '') + '\n' + text)
            ok = False
    return ok


def out_url(bin_dir, port):
    ok = True
    for io in ('batched', 'lcm'):
        got = {port: 0, port + 1: 0}
        stop = threading.Event()

        def listen(p):
            # a receive buffer that holds every estimate of the run however late this thread runs
            # (the default 208 KiB lost one of 1,000 under the ASan build's load)
            lc = lcm.LCM(url(p) + '&recv_buf_size=4194304')

            def h(chan, data):
                got[p] += 1
            lc.subscribe('ORIENT_.*', h)
            while not stop.is_set():
                lc.handle_timeout(50)
        ths = [threading.Thread(target=listen, args=(p,), daemon=True) for p in got]
        for t in ths:
            t.start()
        time.sleep(0.5)
        # the filter's input with a receive buffer that holds the whole run too (--io lcm: liblcm's
        # socket, whose default 208 KiB lost a sample under load)
        f = Filter(bin_dir, '--lcm-url', url(port) + '&recv_buf_size=4194304', '--out-url', url(port + 1), '--io', io, '-m', 'gmv',
                   '--diag-every', '0')
        sent = blast(bin_dir, 500, 2, port)['sent']
        deadline = time.time() + 10
        while got[port + 1] < sent and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.3)
        text = f.stop()
        stop.set()
        for t in ths:
            t.join(5)
        print(f'--io {io}: {sent} samples on {url(port)}; estimates: {got[port + 1]} on the --out-url '
              f'{url(port + 1)}, {got[port]} on the input URL')
        # the filter's own count says every estimate was sent; the listener (liblcm's Python receiver,
        # starved of CPU: 934 of 1,000 under the stress load even with a 4 MiB socket buffer, so the
        # loss is past the socket, in the listener) says where they went: the --out-url, never the input
        m = re.search(r'(\d+) estimates out, (\d+) publish errors', text)
        sent_out = int(m.group(1)) if m and m.group(2) == '0' else -1
        if sent_out != sent or got[port] != 0 or got[port + 1] < sent // 2 or got[port + 1] > sent:
            print(f'  FAIL: every estimate sent ({sent_out} of {sent}) to the --out-url, none on the input URL\n' + text)
            ok = False
    return ok


def main():
    case, bin_dir, port = sys.argv[1], sys.argv[2], int(sys.argv[3])
    ok = {'batching': batching, 'out_url': out_url}[case](bin_dir, port)
    print('filter_io: ' + ('ok' if ok else 'FAILED'))
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
