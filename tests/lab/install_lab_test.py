#!/usr/bin/env python3
"""./ht install-lab without root: --dry-run changes nothing and prints both files and every command;
--prefix DIR writes the rendered udev rule and systemd unit there (checked: the unit runs
`ht-launch run CONFIG` with restart and journald logging, `systemd-analyze verify` where installed; the
rule by udev_rule_test.py with the group asked for); bad options exit 2 naming what is wrong; without
root, a real install is refused. usage: install_lab_test.py SRC_DIR"""
import os, re, shutil, subprocess, sys, tempfile

src = os.path.abspath(sys.argv[1])
ht = os.path.join(src, 'ht')
launch = os.path.join(src, 'build', 'release', 'bin', 'ht-launch')
tmp = tempfile.mkdtemp(prefix='ht-install-lab-')
failures = 0


def check(cond, msg):
    global failures
    print(('ok: ' if cond else 'FAIL: ') + msg)
    failures += not cond


def run(*args, pre=()):
    p = subprocess.run([*pre, ht, 'install-lab', *args], capture_output=True, text=True, timeout=120, cwd=tmp)
    return p.returncode, p.stdout + p.stderr


cfg = os.path.join(tmp, 'lab.conf')
with open(cfg, 'w') as f:
    f.write('[session]\nlog_dir = sessions\nviewer_port = 0\n[sensor HAND]\nport = /dev/yost/0012AB34\n'
            '[sensor INDEX]\nport = auto\nserial = 00C0FFEE\n')
me = subprocess.run(['id', '-un'], capture_output=True, text=True).stdout.strip()
etc_files = ['/etc/udev/rules.d/99-handtrack-yost.rules', '/etc/systemd/system/handtrack.service']
before = [os.path.exists(p) for p in etc_files]

rc, out = run('--dry-run', '--config', cfg)
check(rc == 0, f'--dry-run exits 0 ({rc})')
check(f'ExecStart={launch} run {cfg}' in out, '--dry-run prints the unit: ExecStart = ht-launch run CONFIG (absolute)')
check('would write /etc/udev/rules.d/99-handtrack-yost.rules' in out and 'SYMLINK+="yost/$attr{serial}"' in out,
      '--dry-run prints the udev rule and where it goes')
check('udevadm trigger' in out and 'systemctl enable --now handtrack.service' in out and 'usermod -a -G handtrack' in out,
      '--dry-run prints the activation commands')
check([os.path.exists(p) for p in etc_files] == before, '--dry-run wrote nothing to /etc')

prefix = os.path.join(tmp, 'root')
rc, out = run('--prefix', prefix, '--config', cfg, '--group', 'labgrp', '--user', me, '--workdir', tmp)
check(rc == 0, f'--prefix exits 0 ({rc}): {out.strip().splitlines()[0] if out.strip() else ""}')
unit = os.path.join(prefix, 'etc/systemd/system/handtrack.service')
rules = os.path.join(prefix, 'etc/udev/rules.d/99-handtrack-yost.rules')
check(os.path.isfile(unit) and os.path.isfile(rules), 'both files written under the prefix')
check('not activated' in out and 'systemctl enable --now handtrack.service' in out,
      '--prefix activates nothing and says what would')
text = open(unit).read() if os.path.isfile(unit) else ''
lines = set(text.splitlines())
for want in [f'ExecStart={launch} run {cfg}', f'User={me}', 'SupplementaryGroups=labgrp', f'WorkingDirectory={tmp}',
             'Restart=on-failure', 'RestartPreventExitStatus=2', 'StandardOutput=journal', 'StandardError=journal',
             'KillSignal=SIGTERM', 'WantedBy=multi-user.target']:
    check(want in lines, f'unit: {want}')
check(text and not re.search(r'@[A-Z_]+@', text), 'unit: no placeholder left')
p = subprocess.run([sys.executable, os.path.join(src, 'tests/lab/udev_rule_test.py'),
                    os.path.join(src, 'tools/lab/99-handtrack-yost.rules'), rules, 'labgrp'],
                   capture_output=True, text=True)
check(p.returncode == 0, 'the rendered rule gives the sensors to group labgrp (udev_rule_test.py): '
      + p.stdout.strip().splitlines()[-1])
sa = shutil.which('systemd-analyze')
if sa and os.access(launch, os.X_OK):
    p = subprocess.run([sa, 'verify', '--man=no', unit], capture_output=True, text=True, timeout=60)
    bad = [l for l in (p.stdout + p.stderr).splitlines() if unit in l]
    check(p.returncode == 0 and not bad, f'systemd-analyze verify: {bad or "clean"}')
else:
    print('note: systemd-analyze or the release ht-launch missing: the unit checked by text only')

for args, want in [([], '--config FILE is required'), (['--config', os.path.join(tmp, 'none.conf')], 'is not a file'),
                   (['--config', cfg, '--user', 'Bad User'], "--user: 'Bad User'"),
                   (['--config', cfg, '--group', 'x;rm'], "--group: 'x;rm'"),
                   (['--config', cfg, '--prefix'], '--prefix needs a value'),
                   (['--config', cfg, '--bogus'], "unknown option '--bogus'"),
                   (['--config', cfg, 'extra'], "unexpected argument 'extra'")]:
    rc, out = run(*args, '--dry-run')
    check(rc == 2 and want in out, f'install-lab {" ".join(args)} -> exit 2, {want!r} ({rc}: {out.strip()[-120:]!r})')
if os.access(launch, os.X_OK):
    badcfg = os.path.join(tmp, 'bad.conf')
    with open(badcfg, 'w') as f:
        f.write('[sensor HAND]\nrate_hz = fast\n')
    rc, out = run('--config', badcfg, '--dry-run')
    check(rc == 2 and 'rate_hz' in out and 'not a valid session' in out, 'an invalid config: exit 2, ht-launch check says why')

# a real install without root is refused before it writes anything
pre = ()
if os.geteuid() == 0:
    setpriv = shutil.which('setpriv')
    pre = (setpriv, '--reuid=65534', '--regid=65534', '--clear-groups') if setpriv else None
if pre is None:
    print('note: running as root without setpriv: the refusal without root is not tried (it would install)')
else:
    os.chmod(tmp, 0o755)
    os.chmod(cfg, 0o644)
    rc, out = run('--config', cfg, pre=pre)
    check(rc == 1 and 'needs root' in out, f'without root and without --prefix/--dry-run: refused ({rc}: {out.strip()[-100:]!r})')
    check([os.path.exists(p) for p in etc_files] == before, 'nothing written to /etc')
shutil.rmtree(tmp, ignore_errors=True)
print('install-lab: ' + (f'{failures} FAILED' if failures else 'passed'))
sys.exit(1 if failures else 0)
