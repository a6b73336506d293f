#!/usr/bin/env python3
"""The lab box's udev rule (tools/lab/99-handtrack-yost.rules) against the udev properties of real
devices, with a small evaluator of the udev(7) rule language (the part rules like ours use: match and
assignment keys, globs with |, the parent-device keys ATTRS/SUBSYSTEMS/KERNELS/DRIVERS that must all
match one device, GOTO/LABEL, $attr/$env/$kernel substitution). `udevadm test` needs a udev daemon
and sysfs devices this machine may not have; `udevadm verify` (systemd >= 254) checks the syntax
where it is installed.

usage: udev_rule_test.py RULES_FILE [RENDERED_RULES_FILE GROUP]"""
import fnmatch, os, re, shutil, subprocess, sys

MATCH_KEYS = {'ACTION', 'SUBSYSTEM', 'KERNEL', 'DEVPATH', 'DRIVER', 'ATTR', 'ENV', 'TAG',
              'SUBSYSTEMS', 'KERNELS', 'DRIVERS', 'ATTRS', 'TAGS'}
PARENT_KEYS = {'SUBSYSTEMS', 'KERNELS', 'DRIVERS', 'ATTRS'}
ASSIGN_KEYS = {'SYMLINK', 'GROUP', 'MODE', 'OWNER', 'ENV', 'TAG', 'OPTIONS', 'NAME', 'RUN', 'GOTO', 'LABEL',
               'IMPORT', 'ATTR'}
TOKEN = re.compile(r'\s*([A-Z_]+)(?:\{([^}]*)\})?\s*(==|!=|\+=|-=|:=|=)\s*"((?:[^"\\]|\\.)*)"\s*(,|$)')
failures = 0


def check(cond, msg):
    global failures
    print(('ok: ' if cond else 'FAIL: ') + msg)
    failures += not cond


def parse(path):
    """[(line number, [(key, attr, op, value)])]; a syntax error or an unknown key fails the test."""
    rules, buf, start = [], '', 0
    for n, line in enumerate(open(path), 1):
        line = line.rstrip('\n')
        if not buf:
            start = n
        if line.endswith('\\'):
            buf += line[:-1]
            continue
        buf += line
        text, buf = buf.strip(), ''
        if not text or text.startswith('#'):
            continue
        pos, keys = 0, []
        while pos < len(text):
            m = TOKEN.match(text, pos)
            if not m:
                raise SystemExit(f'FAIL: {path}:{start}: cannot parse at: {text[pos:]!r}')
            key, attr, op, val, _ = m.groups()
            if op in ('==', '!=') and key not in MATCH_KEYS or op not in ('==', '!=') and key not in ASSIGN_KEYS:
                raise SystemExit(f'FAIL: {path}:{start}: {key} {op}: not a udev key for this operator')
            keys.append((key, attr, op, val))
            pos = m.end()
        rules.append((start, keys))
    return rules


def glob(pattern, value):
    """udev's patterns: *, ?, [...] and alternatives separated by |"""
    return value is not None and any(fnmatch.fnmatchcase(value, p) for p in pattern.split('|'))


def substitute(val, dev, parent):
    def attr(name):
        for d in (dev, parent):
            if d and name in d.get('ATTR', {}):
                return d['ATTR'][name]
        return ''
    val = re.sub(r'(?:\$attr|%s)\{([^}]*)\}', lambda m: attr(m.group(1)), val)
    val = re.sub(r'(?:\$env|%E)\{([^}]*)\}', lambda m: dev['ENV'].get(m.group(1), ''), val)
    return val.replace('$kernel', dev['KERNEL']).replace('%k', dev['KERNEL'])


def evaluate(rules, dev):
    """What the rules assign to the event device dev (dict: ACTION, SUBSYSTEM, KERNEL, DRIVER, ATTR,
    ENV, parents = [closest first, each with SUBSYSTEM, KERNEL, DRIVER, ATTR])."""
    out = {'SYMLINK': [], 'GROUP': None, 'MODE': None, 'NAME': None, 'ENV': {}, 'TAG': []}
    labels = {k[0][3]: i for i, (_, k) in enumerate(rules) if k[0][0] == 'LABEL'}
    i = 0
    while i < len(rules):
        _, keys = rules[i]
        i += 1
        matched, parent = True, None
        own = {'ACTION': dev['ACTION'], 'SUBSYSTEM': dev['SUBSYSTEM'], 'KERNEL': dev['KERNEL'],
               'DRIVER': dev.get('DRIVER', '')}
        for key, attr, op, val in keys:
            if op not in ('==', '!=') or key in PARENT_KEYS:
                continue
            have = dev['ATTR'].get(attr) if key == 'ATTR' else dev['ENV'].get(attr, '') if key == 'ENV' else own.get(key)
            if glob(val, have) != (op == '=='):
                matched = False
        pkeys = [(k, a, o, v) for k, a, o, v in keys if k in PARENT_KEYS and o in ('==', '!=')]
        if matched and pkeys:  # all of them against one device: the event device or a parent
            matched = False
            for d in [dev] + dev['parents']:
                fields = {'SUBSYSTEMS': d['SUBSYSTEM'], 'KERNELS': d['KERNEL'], 'DRIVERS': d.get('DRIVER', '')}
                if all(glob(v, d['ATTR'].get(a) if k == 'ATTRS' else fields[k]) == (o == '==') for k, a, o, v in pkeys):
                    matched, parent = True, d
                    break
        if not matched:
            continue
        for key, attr, op, val in keys:
            if op in ('==', '!=') or key == 'LABEL':
                continue
            v = substitute(val, dev, parent)
            if key == 'GOTO':
                if v not in labels:
                    raise SystemExit(f'FAIL: GOTO {v}: no such LABEL')
                i = labels[v]
                break
            if key == 'ENV':
                out['ENV'][attr] = v
            elif key in ('SYMLINK', 'TAG'):
                out[key] = (out[key] if op == '+=' else []) + v.split()
            elif key in out:
                out[key] = v
    return out


def usb_tty(vid, pid, serial, kernel='ttyACM0', action='add'):
    """a CDC-ACM port as udevadm info --attribute-walk shows it: tty, USB interface, USB device, root hub"""
    usbdev = {'SUBSYSTEM': 'usb', 'KERNEL': '1-4', 'DRIVER': 'usb',
              'ATTR': {'idVendor': vid, 'idProduct': pid, 'manufacturer': 'YEI Technology', 'product': 'sensor'}}
    if serial is not None:
        usbdev['ATTR']['serial'] = serial
    return {'ACTION': action, 'SUBSYSTEM': 'tty', 'KERNEL': kernel, 'ATTR': {'dev': '166:0'},
            'ENV': {'ID_VENDOR_ID': vid, 'ID_MODEL_ID': pid},
            'parents': [{'SUBSYSTEM': 'usb', 'KERNEL': '1-4:1.0', 'DRIVER': 'cdc_acm',
                         'ATTR': {'bInterfaceClass': '02', 'bInterfaceNumber': '00'}},
                        usbdev,
                        {'SUBSYSTEM': 'usb', 'KERNEL': 'usb1', 'DRIVER': 'usb',  # the root hub has a serial too
                         'ATTR': {'idVendor': '1d6b', 'idProduct': '0002', 'serial': '0000:00:14.0'}},
                        {'SUBSYSTEM': 'pci', 'KERNEL': '0000:00:14.0', 'DRIVER': 'xhci_hcd', 'ATTR': {'vendor': '0x8086'}}]}


def check_rules(path, group):
    rules = parse(path)
    check(len(rules) >= 3, f'{path}: {len(rules)} rules parsed')
    check(all(k != 'NAME' for _, keys in rules for k, _, _, _ in keys),
          'no NAME=: the kernel name (/dev/ttyACMn) stays, so port = auto still finds the sensor')
    for what, pid, serial in [('wired sensor', '1010', '0012AB34'), ('wireless dongle', '1020', '00C0FFEE'),
                              ('wireless sensor on USB', '1030', '1A2B3C4D')]:
        for action in ('add', 'change'):
            r = evaluate(rules, usb_tty('2476', pid, serial, action=action))
            check(r['SYMLINK'] == [f'yost/{serial}'],
                  f'Yost {what} ({action}): /dev/yost/{serial} (got {r["SYMLINK"]}, not the root hub\'s serial)')
            check(r['GROUP'] == group and r['MODE'] == '0660', f'Yost {what} ({action}): group {group}, mode 0660')
            check(r['ENV'].get('ID_MM_DEVICE_IGNORE') == '1', f'Yost {what} ({action}): ModemManager told to ignore it')
    r = evaluate(rules, usb_tty('2476', '1010', None))
    check(r['SYMLINK'] == [] and r['GROUP'] == group, 'Yost without a USB serial: group access, no symlink')
    r = evaluate(rules, usb_tty('2476', '1010', '0012AB34', action='remove'))
    check(r['SYMLINK'] == [] and r['GROUP'] is None, 'remove event: nothing assigned')
    for what, dev in [('FTDI adapter (0403:6001)', usb_tty('0403', '6001', 'A50285BI', 'ttyUSB0')),
                      ('Arduino (2341:0043)', usb_tty('2341', '0043', '75735353')),
                      ('vendor id 24760', usb_tty('24760', '1010', 'X')),
                      ('on-board UART', {'ACTION': 'add', 'SUBSYSTEM': 'tty', 'KERNEL': 'ttyS0', 'ATTR': {},
                                         'ENV': {}, 'parents': [{'SUBSYSTEM': 'platform', 'KERNEL': 'serial8250',
                                                                 'DRIVER': 'serial8250', 'ATTR': {}}]})]:
        r = evaluate(rules, dev)
        check(r['SYMLINK'] == [] and r['GROUP'] is None and not r['ENV'], f'{what}: not touched')
    yost = usb_tty('2476', '1010', '0012AB34')
    usb_node = {'ACTION': 'add', 'SUBSYSTEM': 'usb', 'KERNEL': '1-4', 'DRIVER': 'usb',
                'ATTR': yost['parents'][1]['ATTR'], 'ENV': {}, 'parents': yost['parents'][2:]}
    r = evaluate(rules, usb_node)
    check(r['SYMLINK'] == [] and r['GROUP'] is None, 'the Yost USB device node itself (not its tty): not touched')


rules_file = sys.argv[1]
check_rules(rules_file, 'handtrack')
if len(sys.argv) > 3:
    check_rules(sys.argv[2], sys.argv[3])
udevadm = shutil.which('udevadm')
if udevadm and subprocess.run([udevadm, 'verify', '--help'], capture_output=True).returncode == 0:
    p = subprocess.run([udevadm, 'verify', rules_file], capture_output=True, text=True)
    check(p.returncode == 0, f'udevadm verify: {(p.stdout + p.stderr).strip()[-200:]}')
else:
    print('note: udevadm verify not available here: syntax checked by the parser above only')
print('udev rule: ' + (f'{failures} FAILED' if failures else 'passed'))
sys.exit(1 if failures else 0)
