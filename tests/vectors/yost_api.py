"""Yost's own 2.x Python API (PyPI `threespace` 2.0.2.3) for the tests: downloaded at test time, never
committed, converted to Python 3 in the download directory.

The API is Python 2. The conversion is lib2to3 plus the two fixes it needs on Python 3 and nothing else:
`time.clock` -> `time.perf_counter` (removed in 3.8) and the `import multiprocessing.forking` line dropped
(the module does not exist in Python 3; the API imports it and never uses it). The API's logic is
otherwise unmodified.

install(cache_dir, pyserial=False) -> the directory to put first on sys.path (it holds `threespace/`
and, with pyserial=True, `serial/` from PyPI pyserial 3.5, which the API opens its ports with).
Everything lives under cache_dir: a rerun with the same cache_dir downloads and converts nothing.
Raises Unreachable when the packages cannot be downloaded (callers skip: "SKIP: ...", exit 77).
"""
import glob, os, shutil, subprocess, sys, zipfile

THREESPACE = 'threespace==2.0.2.3'
PYSERIAL = 'pyserial==3.5'
# bump when the conversion below changes: a cache converted by an older rule is redone
CONVERSION = '1'


class Unreachable(Exception):
    pass


def _pip(args, what):
    r = subprocess.run([sys.executable, '-m', 'pip', *args, '--disable-pip-version-check', '-q'],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        last = (r.stdout.strip().splitlines() or ['(no output)'])[-1]
        raise Unreachable(f'cannot download {what} from PyPI: {last}')


def _convert(pkg):
    subprocess.run([sys.executable, '-W', 'ignore', '-m', 'lib2to3', '-w', '-n', pkg], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for f in glob.glob(os.path.join(pkg, '*.py')):
        with open(f) as fh:
            s = fh.read().replace('time.clock()', 'time.perf_counter()')
        s = '\n'.join(line for line in s.splitlines() if 'import multiprocessing.forking' not in line)
        with open(f, 'w') as fh:
            fh.write(s + '\n')


def install(cache_dir, pyserial=False):
    cache_dir = os.path.abspath(cache_dir)
    dl = os.path.join(cache_dir, 'download')
    site = os.path.join(cache_dir, 'site')
    os.makedirs(dl, exist_ok=True)
    stamp = os.path.join(site, '.threespace-converted')
    if not (os.path.exists(stamp) and open(stamp).read() == CONVERSION):
        if not glob.glob(os.path.join(dl, 'threespace-2.0.2.3.zip')):
            _pip(['download', '--no-deps', '--no-binary', ':all:', THREESPACE, '-d', dl], THREESPACE)
        work = os.path.join(cache_dir, 'unpack')
        shutil.rmtree(work, ignore_errors=True)
        with zipfile.ZipFile(glob.glob(os.path.join(dl, 'threespace-2.0.2.3.zip'))[0]) as z:
            z.extractall(work)
        pkg = os.path.join(work, 'threespace-2.0.2.3', 'threespace')
        _convert(pkg)
        os.makedirs(site, exist_ok=True)
        shutil.rmtree(os.path.join(site, 'threespace'), ignore_errors=True)
        shutil.move(pkg, os.path.join(site, 'threespace'))
        shutil.rmtree(work, ignore_errors=True)
        with open(stamp, 'w') as fh:
            fh.write(CONVERSION)
    if pyserial and not os.path.isdir(os.path.join(site, 'serial')):
        if not glob.glob(os.path.join(dl, 'pyserial-3.5*')):
            _pip(['download', '--no-deps', PYSERIAL, '-d', dl], PYSERIAL)
        _pip(['install', '--no-deps', '--no-index', '--find-links', dl, '--target', site, '--upgrade', PYSERIAL],
             PYSERIAL + ' (install from the download cache)')
    return site


def skip(e):
    """The one skip message and exit code (77) of every test that needs the API."""
    print(f'SKIP: {e}')
    sys.exit(77)


if __name__ == '__main__':
    # ./ht test: the tests run in a network namespace without PyPI; this fetches the API into each
    # build tree's cache first (downloaded once, copied to the others). Never fails: without PyPI the
    # yost-api tests skip.
    caches = sys.argv[1:]
    if not caches:
        sys.exit('usage: yost_api.py CACHE_DIR [CACHE_DIR...]')
    try:
        install(caches[0], pyserial=True)
        for c in caches[1:]:
            os.makedirs(c, exist_ok=True)
            shutil.copytree(os.path.join(caches[0], 'download'), os.path.join(c, 'download'), dirs_exist_ok=True)
            install(c, pyserial=True)
        print(f'yost-api: Yost\'s 2.x Python API ready in {", ".join(caches)}')
    except (Unreachable, OSError, subprocess.CalledProcessError) as e:
        print(f'yost-api: not fetched ({e}); the yost-api tests will skip')
