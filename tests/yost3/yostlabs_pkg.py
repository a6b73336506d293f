"""Yost's official 3.x Python API (PyPI `yostlabs`), installed on demand into a directory that is
never committed (the vector generator: out/; the tests: the build tree). One function for both.

install(target) -> (ok, message): pip-installs yostlabs==VERSION (with its dependencies) into
target unless a complete install of that version is already there, then puts target first on
sys.path. ok is False when PyPI cannot be reached (the caller skips: exit 77)."""
import os, subprocess, sys

VERSION = '2026.8.26'  # the version ../shared/docs/yost-3space-v3-protocol.md was written against


def install(target):
    stamp = os.path.join(target, f'.yostlabs-{VERSION}-complete')
    if not os.path.exists(stamp):
        os.makedirs(target, exist_ok=True)
        try:
            r = subprocess.run([sys.executable, '-m', 'pip', 'install', '--quiet', '--disable-pip-version-check',
                                '--no-input', '--timeout', '20', '--retries', '1', '--target', target,
                                '--upgrade', f'yostlabs=={VERSION}'], capture_output=True, text=True, timeout=600)
        except subprocess.TimeoutExpired:
            return False, 'pip install yostlabs timed out (PyPI unreachable?)'
        if r.returncode != 0:
            tail = (r.stderr or r.stdout).strip().splitlines()[-3:]
            return False, f'pip install yostlabs=={VERSION} failed (PyPI unreachable?): ' + ' | '.join(tail)
        open(stamp, 'w').close()
    if target not in sys.path:
        sys.path.insert(0, target)
    return True, f'yostlabs {VERSION} in {target}'


if __name__ == '__main__':
    # `python yostlabs_pkg.py DIR...`: fetch ahead (./ht test does, before its tests run in a network
    # namespace without PyPI); never fails, the tests skip when the cache is missing
    for d in sys.argv[1:]:
        print('yostlabs: ' + install(d)[1])
