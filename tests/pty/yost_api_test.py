#!/usr/bin/env python3
"""Yost's own 2.x Python API as the judge of the emulator, over a pty.

usage: yost_api_test.py PORT CACHE_DIR     (HT_BIN, PYTHONPATH as for the other pty tests)

The API (PyPI threespace 2.0.2.3, and pyserial 3.5 that it opens ports with) is downloaded at test
time into CACHE_DIR (the build tree; a rerun downloads nothing) and converted to Python 3
(tests/vectors/yost_api.py); its logic is unmodified. It opens the emulator's pty link like any
serial port: TSUSBSensor(com_port=PATH). Then, through the API's own transport (writeRead: F9,
its header 0x47, its command table's formats) every command of its USB sensor class is sent:
  - every get decodes, and its value is checked against the emulator's truth (TRUTH_<SENSOR>,
    matched by the reply header's time stamp = the time stamp of the sample it was computed from):
    quaternions, Euler angles (rebuilt in the decomposition order read back), matrices,
    axis-angle and two vectors against the truth's orientation (and the tare read back);
  - every setter succeeds and reads back what was written;
  - streaming with several slot sets at 100 and 500 Hz: every packet decodes, its orientation
    matches the truth, the data of one packet agree among themselves (normalized = corrected /
    |corrected|, raw = range counts x corrected, linear acceleration = R accel - up, F = 1.8 C + 32),
    no slot streams zeros, device time stamps one interval apart; delay and duration as set;
    interval 0 at the filter rate; tare; stop.
It counts the commands answered as a real sensor would (the target: >= 125 of the 133), lists the
rest, and fails when one is not in EXPECTED_NOT (each failed check of a command counts against it).
Skips (exit 77) when PyPI is unreachable.
"""
import math, os, sys, tempfile, threading, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, '..', 'vectors'))
from harness import BIN, Bus, Proc, check, fail, wait_file  # noqa: E402
import yost_api  # noqa: E402

port, cache = int(sys.argv[1]), sys.argv[2]
try:
    site = yost_api.install(cache, pyserial=True)
except yost_api.Unreachable as e:
    yost_api.skip(e)
sys.path.insert(0, site)
import warnings  # noqa: E402
warnings.simplefilter('ignore', SyntaxWarning)
import threespace.threespace_api as ts  # noqa: E402
from ht import ground_truth_t  # noqa: E402

url = f'udpm://239.255.76.67:{port}?ttl=0'
env = dict(os.environ, LCM_DEFAULT_URL=url)
tmp = tempfile.mkdtemp(prefix='ht-yost-api-')
link = os.path.join(tmp, 'ttyYOST')
SERIAL = 0x2A55AA01
# what no unit can answer to this API, and why: docs/yost-protocol.md, "The count"
EXPECTED_NOT = {'getJoystickAndMousePresentRemoved'}  # the API's format '>B' for a 2-byte reply
UP_W = (0.0, 0.0, -1.0)     # the simulator's global frame in natural axes (docs/yost-protocol.md)
NORTH_W = (0.0, 1.0, 0.0)

# ---- small quaternion / matrix helpers (x, y, z, w; R maps sensor -> global) ----


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def qconj(q):
    return (-q[0], -q[1], -q[2], q[3])


def qangle(a, b):
    d = abs(sum(x * y for x, y in zip(a, b))) / math.sqrt(sum(x * x for x in a) * sum(y * y for y in b))
    return 2 * math.acos(min(1.0, d))


def qmat(q):
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def mv(R, v, T=False):
    return [sum((R[j][i] if T else R[i][j]) * v[j] for j in range(3)) for i in range(3)]


def mm(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    return {0: [[1, 0, 0], [0, c, -s], [0, s, c]], 1: [[c, 0, s], [0, 1, 0], [-s, 0, c]],
            2: [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]


ORDERS = {0: (0, 1, 2), 1: (1, 2, 0), 2: (2, 0, 1), 3: (2, 1, 0), 4: (0, 2, 1), 5: (1, 0, 2)}  # XYZ YZX ZXY ZYX XZY YXZ


def euler_matrix(pyr, order):
    """R = R_i(angle about i) R_j(...) R_k(...) for the order; pyr = angles about X, Y, Z"""
    i, j, k = ORDERS[order]
    return mm(mm(rot(i, pyr[i]), rot(j, pyr[j])), rot(k, pyr[k]))


def maxdiff(a, b):
    fa = [x for r in a for x in (r if isinstance(r, (list, tuple)) else [r])]
    fb = [x for r in b for x in (r if isinstance(r, (list, tuple)) else [r])]
    return max(abs(x - y) for x, y in zip(fa, fb))


# ---- the run ----
emu = Proc([os.path.join(BIN, 'ht-yost-emulator'), '--link', link, '--sensor', 'API', '--serial', hex(SERIAL),
            '--seed', '5', '--phase', '3'], env=env)
if not wait_file(link):
    fail('emulator did not create its pty link')
bus = Bus(url, {'TRUTH_API': ground_truth_t})
results = {}  # command name -> (ok, why)


def truth_at(stamp, timeout=3.0):
    """natural-axes (x, y, z, w) truth of the sample stamped `stamp`"""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for _, m in reversed(bus.get('TRUTH_API')):
            if (m.device_utime & 0xFFFFFFFF) == stamp:
                w, x, y, z = m.q_wxyz
                return (-x, -y, z, w)
        time.sleep(0.01)
    return None


def note(name, ok, why=''):
    if not ok:
        print(f'  (not as a real sensor: {name}: {why})')
    if name in results and not results[name][0]:
        return ok  # one failed check is enough: it stays failed
    results[name] = (bool(ok), why)
    return ok


sensor = None
try:
    sensor = ts.TSUSBSensor(com_port=link)
    check(sensor is not None and sensor.device_type == 'USB',
          f'the unmodified API connects and recognises the unit as {getattr(sensor, "device_type", None)!r}')
    cmds = {n: v for n, v in ts.TSUSBSensor.command_dict.items() if n != 'null'}
    check(len(cmds) == 133, f'the API\'s USB class has {len(cmds)} commands')
    api_wr = sensor.writeRead

    def wr(name, args=None):
        # the API's writeRead returns (True, None, None) when no reply came within its 0.5 s, also on a
        # loaded machine that kept the emulator or the API's reader thread off the CPU: asked again (a
        # failure byte comes with its header's time stamp and is never asked again)
        for k in range(3):
            r = api_wr(name, args)
            if not (r[0] and r[1] is None and r[2] is None):
                if k:
                    print(f'note: {name}: answered at try {k + 1} (the API\'s 0.5 s reply timeout, under load)')
                return r
        return r

    def get(name, args=None):
        fail_byte, stamp, data = wr(name, args)
        return (None if fail_byte else data), stamp

    # --- identity
    v, _ = get('getSerialNumber')
    note('getSerialNumber', v == SERIAL, f'{v}')
    v, _ = get('getFirmwareVersionString')
    note('getFirmwareVersionString', v is not None and time.strptime(v[:9].decode(), '%d%b%Y'), f'{v}')
    v, _ = get('getHardwareVersionString')
    note('getHardwareVersionString', v is not None and v.decode()[4:-8].strip() == 'USB', f'{v}')
    v, _ = get('_getWiredResponseHeaderBitfield')
    note('_getWiredResponseHeaderBitfield', v == 0x47, f'{v}')
    note('_setWiredResponseHeaderBitfield', not wr('_setWiredResponseHeaderBitfield', 0x47)[0])
    v, _ = get('checkLongCommands')
    note('checkLongCommands', v == 0, f'{v}')
    period, _ = get('getCurrentUpdateRate')
    note('getCurrentUpdateRate', period is not None and 0 < period <= 100000, f'{period}')

    # --- orientation in every representation, against the truth
    def orientation_checks(tare, tag):
        order, _ = get('getEulerAngleDecompositionOrder')
        tol = 2e-5
        for name, tared in (('getTaredOrientationAsQuaternion', 1), ('getUntaredOrientationAsQuaternion', 0)):
            v, st = get(name)
            t = truth_at(st)
            want = qmul(qconj(tare), t) if tared and t else t
            note(name, v is not None and t is not None and qangle(v, want) < 1e-4,
                 f'{tag}: {v} vs truth {want}')
        for name, tared in (('getTaredOrientationAsEulerAngles', 1), ('getUntaredOrientationAsEulerAngles', 0),
                            ('getTaredOrientationAsRotationMatrix', 1), ('getUntaredOrientationAsRotationMatrix', 0),
                            ('getTaredOrientationAsAxisAngle', 1), ('getUntaredOrientationAsAxisAngle', 0),
                            ('getTaredOrientationAsTwoVector', 1), ('getUntaredOrientationAsTwoVector', 0),
                            ('getTaredTwoVectorInSensorFrame', 1), ('getUntaredTwoVectorInSensorFrame', 0)):
            v, st = get(name)
            t = truth_at(st)
            if v is None or t is None:
                note(name, False, f'{tag}: no answer ({v}) or no truth')
                continue
            R = qmat(qmul(qconj(tare), t) if tared else t)
            if 'Euler' in name:
                got = euler_matrix(v, order)
            elif 'Matrix' in name:
                got = [list(v[0:3]), list(v[3:6]), list(v[6:9])]
            elif 'AxisAngle' in name:
                ax, a = v[:3], v[3]
                n = math.sqrt(sum(c * c for c in ax))
                s = math.sin(a / 2) / n
                got = qmat((ax[0] * s, ax[1] * s, ax[2] * s, math.cos(a / 2)))
            else:
                got, R = [list(v[:3]), list(v[3:])], R
                if 'SensorFrame' in name:
                    fwd, down = ((0, 0, 1), (0, -1, 0)) if tared else (NORTH_W, tuple(-c for c in UP_W))
                    R = [mv(R, fwd, True), mv(R, down, True)]
                else:
                    R = [mv(R, (0, 0, 1)), mv(R, (0, -1, 0))]
            d = maxdiff(got, R)
            note(name, d < tol, f'{tag}: max deviation {d:.2e} from the truth\'s')
        return order

    note('getEulerAngleDecompositionOrder', get('getEulerAngleDecompositionOrder')[0] == 5, 'factory YXZ')
    orientation_checks((0, 0, 0, 1), 'untared, factory tare')
    note('setEulerAngleDecompositionOrder', not wr('setEulerAngleDecompositionOrder', 3)[0]
         and get('getEulerAngleDecompositionOrder')[0] == 3)
    check(orientation_checks((0, 0, 0, 1), 'Euler order ZYX') == 3, 'Euler angles checked in a second order (ZYX)')
    # tare with the current orientation: the tare is the truth of the sample the tare reply is stamped with
    end = time.monotonic() + 20
    while time.monotonic() < end and qangle(get('getUntaredOrientationAsQuaternion')[0], (0, 0, 0, 1)) < 0.2:
        time.sleep(0.05)  # the motion script turns the sensor away from its start
    fb, st, _ = wr('tareWithCurrentOrientation')
    tare, _ = get('getTareAsQuaternion')
    t = truth_at(st)
    note('tareWithCurrentOrientation', not fb and t is not None and tare is not None and qangle(tare, t) < 1e-4,
         f'tare {tare} vs truth at the tare {t}')
    note('getTareAsQuaternion', tare is not None and abs(math.sqrt(sum(c * c for c in tare)) - 1) < 1e-5)
    check(tare is not None and qangle(tare, (0, 0, 0, 1)) > 1e-3, f'{tare}: the sensor is not at the tare\'s identity (a real tare)')
    orientation_checks(tare, 'after tareWithCurrentOrientation')
    tm, _ = get('getTareAsRotationMatrix')
    note('getTareAsRotationMatrix', tm is not None and maxdiff([tm[0:3], tm[3:6], tm[6:9]], qmat(tare)) < 1e-5)
    q2 = (0.2, -0.4, 0.1, math.sqrt(1 - 0.21))
    note('tareWithQuaternion', not wr('tareWithQuaternion', q2)[0] and qangle(get('getTareAsQuaternion')[0], q2) < 1e-5)
    orientation_checks(q2, 'after tareWithQuaternion')
    R3 = qmat((0.0, math.sin(0.3), 0.0, math.cos(0.3)))
    note('tareWithRotationMatrix', not wr('tareWithRotationMatrix', [c for r in R3 for c in r])[0]
         and qangle(get('getTareAsQuaternion')[0], (0.0, math.sin(0.3), 0.0, math.cos(0.3))) < 1e-5)
    v, _ = get('getDifferenceQuaternion')
    v2, _ = get('getDifferenceQuaternion')
    note('getDifferenceQuaternion', v is not None and v2 is not None and abs(math.sqrt(sum(c * c for c in v2)) - 1) < 1e-5)
    note('setEulerAngleDecompositionOrder', not wr('setEulerAngleDecompositionOrder', 5)[0])

    # --- offsets
    note('offsetWithQuaternion', not wr('offsetWithQuaternion', q2)[0])
    v, _ = get('getOffsetOrientationAsQuaternion')
    note('getOffsetOrientationAsQuaternion', v is not None and qangle(v, q2) < 1e-5, f'{v}')
    fb, st, _ = wr('offsetWithCurrentOrientation')
    v, _ = get('getOffsetOrientationAsQuaternion')
    t = truth_at(st)
    note('offsetWithCurrentOrientation', not fb and t is not None and qangle(v, t) < 1e-4, f'{v} vs {t}')
    note('offsetWithQuaternion', not wr('offsetWithQuaternion', (0, 0, 0, 1))[0] and get('getOffsetOrientationAsQuaternion')[0] == (0, 0, 0, 1))
    note('setBaseOffsetWithCurrentOrientation', not wr('setBaseOffsetWithCurrentOrientation')[0])
    note('resetBaseOffset', not wr('resetBaseOffset')[0])

    # --- sensor data: one batch for data that must agree among themselves
    def batch(slots):
        sensor.setStreamingSlots(*(slots + ['null'] * (8 - len(slots))))
        v, st = get('_getStreamingBatch')
        return v, st

    slots_b = ['getAllNormalizedComponentSensorData', 'getAllCorrectedComponentSensorData', 'getAllRawComponentSensorData',
               'getCorrectedLinearAccelerationInGlobalSpace', 'getUntaredOrientationAsQuaternion', 'getTemperatureC',
               'getTemperatureF', 'getConfidenceFactor']

    def data_consistent(v, where):
        norm, corr, raw, lin, q, tc, tf, conf = v[0:9], v[9:18], v[18:27], v[27:30], v[30:34], v[34], v[35], v[36]
        errs = []
        for k in (1, 2):
            c = corr[3 * k:3 * k + 3]
            n = math.sqrt(sum(x * x for x in c))
            if maxdiff(norm[3 * k:3 * k + 3], [x / n for x in c]) > 1e-5:
                errs.append(f'normalized {k} != corrected / |corrected|')
        if maxdiff(norm[0:3], corr[0:3]) > 1e-7:
            errs.append('normalized gyro != corrected gyro')
        gr, ar, cr = get('getGyroscopeRange')[0], get('getAccelerometerRange')[0], get('getCompassRange')[0]
        k = [(131.0, 65.5, 16.4)[gr] * 180 / math.pi, (16384.0, 8192.0, 4096.0)[ar],
             (1370.0, 1100.0, 855.0, 670.0, 450.0, 400.0, 330.0, 230.0)[cr]]
        for s in range(3):
            if maxdiff(raw[3 * s:3 * s + 3], [k[s] * x for x in corr[3 * s:3 * s + 3]]) > 1e-3 * max(1, max(abs(x) for x in raw)):
                errs.append(f'raw {s} != range counts x corrected')
        want = [a - u for a, u in zip(mv(qmat(q), corr[3:6]), UP_W)]
        if maxdiff(lin, want) > 1e-5:
            errs.append(f'linear acceleration {lin} != R accel - up {want}')
        if abs(tf - (tc * 1.8 + 32)) > 1e-3 or not 0 < tc < 60:
            errs.append(f'temperature {tc} C / {tf} F')
        if not 0 <= conf <= 1:
            errs.append(f'confidence {conf}')
        if abs(math.sqrt(sum(x * x for x in corr[3:6])) - 1) > 0.5:
            errs.append(f'|accel| {corr[3:6]} not ~1 g')
        return errs

    v, st = batch(slots_b)
    t = truth_at(st) if v else None
    errs = data_consistent(v, 'batch') if v else ['no batch']
    if v and t and qangle(v[30:34], t) > 1e-4:
        errs.append('untared quaternion of the batch != truth')
    note('_getStreamingBatch', not errs, '; '.join(errs))
    check(not errs, 'one batch: normalized, corrected, raw, linear acceleration, temperature, confidence agree; '
          + ('; '.join(errs) if errs else 'quaternion = truth'))
    v, _ = get('_getStreamingSlots')
    note('_getStreamingSlots', v == tuple(ts.TSUSBSensor.command_dict[n][0] for n in slots_b), f'{v}')
    # every single get of the sensor data decodes, plausibly, and agrees with its batch twin's kind
    for name in ['getAllNormalizedComponentSensorData', 'getAllCorrectedComponentSensorData', 'getAllRawComponentSensorData',
                 'getNormalizedGyroRate', 'getNormalizedAccelerometerVector', 'getNormalizedCompassVector',
                 'getCorrectedGyroRate', 'getCorrectedAccelerometerVector', 'getCorrectedCompassVector',
                 'getCorrectedLinearAccelerationInGlobalSpace', 'getRawGyroscopeRate', 'getRawAccelerometerData',
                 'getRawCompassData', 'getTemperatureC', 'getTemperatureF', 'getConfidenceFactor', 'getButtonState']:
        v, st = get(name)
        vals = v if isinstance(v, tuple) else (v,)
        ok = v is not None and all(math.isfinite(x) for x in vals)
        if ok and 'Normalized' in name and 'Gyro' not in name and 'All' not in name:
            ok = abs(math.sqrt(sum(x * x for x in vals)) - 1) < 1e-5
        if ok and name not in ('getButtonState', 'getCorrectedLinearAccelerationInGlobalSpace', 'getConfidenceFactor'):
            ok = any(x != 0 for x in vals)
        note(name, ok, f'{v}')

    # --- settings: set, read back
    pairs = [('setGyroscopeEnabled', 'getGyroscopeEnabledState', 0, 1), ('setAccelerometerEnabled', 'getAccelerometerEnabledState', 0, 1),
             ('setCompassEnabled', 'getCompassEnabledState', 0, 1), ('setReferenceVectorMode', 'getReferenceVectorMode', 2, 1),
             ('setOversampleRate', 'getOversampleRate', 4, 1), ('setAccelerometerRange', 'getAccelerometerRange', 2, 0),
             ('setGyroscopeRange', 'getGyroscopeRange', 1, 2), ('setCompassRange', 'getCompassRange', 5, 1),
             ('setFilterMode', 'getFilterMode', 0, 1), ('setRunningAverageMode', 'getRunningAverageMode', 1, 0),
             ('setRunningAveragePercent', 'getRunningAveragePercent', 0.25, 0.0), ('setDesiredUpdateRate', 'getDesiredUpdateRate', 4000, 0),
             ('setCalibrationMode', 'getCalibrationMode', 0, 1), ('setLEDMode', 'getLEDMode', 1, 0),
             ('setSleepMode', 'getSleepMode', 1, 0), ('_setUARTBaudRate', 'getUARTBaudRate', 921600, 115200),
             ('setJoystickEnabled', 'getJoystickEnabled', 1, 0), ('setMouseEnabled', 'getMouseEnabled', 1, 0),
             ('setMouseAbsoluteRelativeMode', 'getMouseAbsoluteRelativeMode', 1, 0), ('setAxisDirections', 'getAxisDirections', 0x13, 0),
             ('setLEDColor', 'getLEDColor', (0.5, 0.25, 1.0), (0.0, 0.0, 1.0)),
             ('setCompassReferenceVector', 'getCompassReferenceVector', (0.0, 0.5, 0.75), NORTH_W),
             ('setAccelerometerReferenceVector', 'getAccelerometerReferenceVector', (0.0, -1.0, 0.0), UP_W),
             ('setMagnetoresistiveThreshold', 'getMagnetoresistiveThreshold', (0.5, 7, 0.25, 0.125), None),
             ('setAccelerometerResistanceThreshold', 'getAccelerometerResistanceThreshold', (0.75, 9), None)]
    for setter, getter, val, back in pairs:
        ok = not wr(setter, val)[0]
        if getter not in cmds:  # the API has no getter for it (0x87): the set must succeed
            note(setter, ok)
            continue
        got, _ = get(getter)
        note(getter, got is not None and (got == val or (isinstance(val, float) and abs(got - val) < 1e-6)), f'{got} after {val}')
        note(setter, ok and results[getter][0])
        if back is not None:
            wr(setter, back)
    # during the accel-range test the raw scale changed: the batch agrees at another range too
    wr('setAccelerometerRange', 1)
    v, _ = batch(slots_b)
    errs = data_consistent(v, 'range 4 g') if v else ['no batch']
    check(not errs, 'raw data follow the accelerometer range (+-4 g) ' + '; '.join(errs))
    wr('setAccelerometerRange', 0)
    for setter, val, getter, want in [('setStaticAccelerometerTrustValue', 0.5, 'getAccelerometerTrustValues', (0.5, 0.5)),
                                      ('setConfidenceAccelerometerTrustValues', (0.25, 0.75), 'getAccelerometerTrustValues', (0.25, 0.75)),
                                      ('setStaticCompassTrustValue', 0.5, 'getCompassTrustValues', (0.5, 0.5)),
                                      ('setConfidenceCompassTrustValues', (0.125, 0.625), 'getCompassTrustValues', (0.125, 0.625))]:
        ok = not wr(setter, val)[0]
        got, _ = get(getter)
        note(setter, ok and got == want, f'{got}')
        note(getter, got == want)
    cal = [2.0, 0, 0, 0, 0.5, 0, 0, 0, 1.0, 0.1, -0.2, 0.3]
    for setter, getter in [('setCompassCalibrationCoefficients', 'getCompassCalibrationCoefficients'),
                           ('setAccelerometerCalibrationCoefficients', 'getAccelerometerCalibrationCoefficients'),
                           ('setGyroscopeCalibrationCoefficients', 'getGyroscopeCalibrationCoefficients')]:
        v, _ = get(getter)
        factory = v == (1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0, 0, 0, 0)
        ok = not wr(setter, cal)[0]
        got, _ = get(getter)
        note(setter, ok and maxdiff(got, cal) < 1e-6)
        note(getter, factory and maxdiff(got, cal) < 1e-6, f'factory {v}, then {got}')
        wr(setter, [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0, 0, 0, 0])
    note('setOrthoCalibrationDataPointFromVector', not wr('setOrthoCalibrationDataPointFromVector', (1, 7, 0.5, -0.5, 0.25))[0])
    v, _ = get('getOrthoCalibrationDataPoint', (1, 7))
    note('getOrthoCalibrationDataPoint', v == (0.5, -0.5, 0.25), f'{v}')
    note('clearOrthoCalibrationData', not wr('clearOrthoCalibrationData')[0] and get('getOrthoCalibrationDataPoint', (1, 7))[0] == (0, 0, 0))
    for name in ('setOrthoCalibrationDataPointFromCurrentOrientation', 'performOrthoCalibration', 'beginGyroscopeAutoCalibration',
                 'resetKalmanFilter', 'commitSettings'):
        note(name, not wr(name)[0])
    note('setControlMode', not wr('setControlMode', (1, 2, 3))[0])
    v, _ = get('getControlMode', (1, 2))
    note('getControlMode', v == 3, f'{v}')
    note('setControlData', not wr('setControlData', (0, 1, 4, 0.375))[0])
    v, _ = get('getControlData', (0, 1, 4))
    note('getControlData', v == 0.375, f'{v}')
    note('setJoystickAndMousePresentRemoved', not wr('setJoystickAndMousePresentRemoved', (1, 0))[0])
    try:
        v, _ = get('getJoystickAndMousePresentRemoved')
        note('getJoystickAndMousePresentRemoved', v is not None, f'{v}')
    except Exception as e:  # the API's table has '>B' for this 2-byte reply: it cannot decode any sensor's
        note('getJoystickAndMousePresentRemoved', False, f'the API cannot decode its 2-byte reply: {e}')
    # a bad value is refused with the failure byte, and the setting stays
    check(wr('setCompassRange', 9)[0] and get('getCompassRange')[0] == 1, 'a value out of range is refused, the setting kept')
    fb, st, _ = wr('updateCurrentTimestamp', 123456789)
    v, st2 = get('getConfidenceFactor')
    note('updateCurrentTimestamp', not fb and 123456789 <= st2 < 123456789 + 10000000, f'stamp after: {st2}')

    # --- streaming
    sets = [['getTaredOrientationAsQuaternion', 'getUntaredOrientationAsQuaternion', 'getTemperatureC', 'getConfidenceFactor'],
            slots_b,
            ['getTaredOrientationAsRotationMatrix', 'getTaredOrientationAsEulerAngles', 'getUntaredOrientationAsQuaternion',
             'getCorrectedGyroRate', 'getNormalizedCompassVector', 'getRawAccelerometerData'],
            ['getTaredOrientationAsAxisAngle', 'getTaredOrientationAsTwoVector', 'getUntaredTwoVectorInSensorFrame',
             'getUntaredOrientationAsQuaternion', 'getTemperatureF', 'getCorrectedCompassVector']]
    wr('tareWithQuaternion', (0, 0, 0, 1))

    def tries(call, what):
        # the API gives up on a reply after 0.5 s and returns False; on a loaded machine the emulator (or the
        # API's reader thread) can be off the CPU that long. A refusal (the failure byte) fails every try.
        for k in range(3):
            if call():
                if k:
                    print(f'note: {what}: answered at try {k + 1} (the API\'s 0.5 s reply timeout, under load)')
                return True
        return False

    for hz in (100, 500):
        for slots in sets:
            check(tries(lambda: sensor.setStreamingSlots(*(slots + ['null'] * (8 - len(slots)))), 'slots'), f'slots {slots}')
            interval = int(1e6 / hz)
            check(tries(lambda: sensor.setStreamingTiming(interval, 0xFFFFFFFF, 0), 'timing'), f'timing {hz} Hz')
            sensor.clearRecordingData()
            check(tries(lambda: sensor.startStreaming(True), 'start'), 'start (recording)')
            end = time.monotonic() + 10
            while len(sensor.stream_data) < 60 and time.monotonic() < end:
                time.sleep(0.05)
            check(tries(sensor.stopStreaming, 'stop'), 'stop')
            sensor.stopRecordingData()
            data = list(sensor.stream_data)
            stamps = [d[0] for d in data]
            check(len(data) >= 20, f'{hz} Hz, {len(slots)} slots: {len(data)} packets decoded')
            # one interval apart on the sensor clock (more where the emulator, kept off the CPU for over
            # 100 ms, skipped ahead as a sensor whose host fell behind; always whole filter cycles)
            check(all(b - a >= interval and (b - a) % period == 0 for a, b in zip(stamps, stamps[1:])),
                  f'{hz} Hz: device time stamps {interval} us apart (no duplicate, no flood)')
            # untared quaternion vs truth, and no slot of zeros
            qi = sum(ts.TSUSBSensor.command_dict[n][1] // 4 for n in slots[:slots.index('getUntaredOrientationAsQuaternion')]) \
                if 'getUntaredOrientationAsQuaternion' in slots else None
            worst, checked = 0.0, 0
            for st, vals in data[-10:]:
                t = truth_at(st)
                if qi is not None and t is not None:
                    worst = max(worst, qangle(vals[qi:qi + 4], t))
                    checked += 1
            check(qi is None or (checked >= 5 and worst < 1e-4), f'{hz} Hz: streamed quaternion = truth ({checked} packets, worst {worst:.1e} rad)')
            k = 0
            zero = []
            for n in slots:
                w = ts.TSUSBSensor.command_dict[n][1] // 4
                if n != 'getConfidenceFactor' and all(all(x == 0 for x in vals[k:k + w]) for _, vals in data):
                    zero.append(n)
                k += w
            check(not zero, f'{hz} Hz: no slot streams zeros {zero} (the confidence is 0 while moving, as the sensor\'s)')
            if slots is slots_b:
                bad = [e for _, vals in data[-5:] for e in data_consistent(vals, 'stream')]
                check(not bad, f'{hz} Hz: every packet\'s data agree among themselves {bad[:2]}')
            time.sleep(0.2)
            n0 = len(sensor.stream_data)
            time.sleep(0.3)
            check(len(sensor.stream_data) == n0, 'no packet after stop')
    # delay and duration, then interval 0
    sensor.setStreamingSlots('getUntaredOrientationAsQuaternion', *(['null'] * 7))
    check(sensor.setStreamingTiming(10000, 300000, 200000), 'timing: 10 ms for 300 ms after 200 ms')
    sensor.clearRecordingData()
    sensor.startRecordingData()
    fb, st0, _ = wr('startStreaming')
    time.sleep(1.5)
    sensor.stopRecordingData()
    stamps = [d[0] for d in sensor.stream_data]
    wr('stopStreaming')
    check(stamps and 200000 - 2 * period <= stamps[0] - st0 <= 200000 + 2 * period,
          f'first packet {stamps[0] - st0 if stamps else None} us after the start: the delay')
    check(stamps and stamps[-1] - stamps[0] < 300000 and len(stamps) <= 30,
          f'{len(stamps)} packets within the 300 ms duration, then the stream ends by itself')
    check(sensor.setStreamingTiming(0, 200000, 0), 'timing: interval 0 (the filter rate) for 200 ms')
    sensor.clearRecordingData()
    check(sensor.startStreaming(True), 'start (recording)')
    time.sleep(1.0)
    sensor.stopRecordingData()
    stamps = [d[0] for d in sensor.stream_data]
    check(len(stamps) >= 10 and all(b - a >= period for a, b in zip(stamps, stamps[1:])) and len(stamps) <= 200000 // period + 1,
          f'interval 0: {len(stamps)} packets in 200 ms, one per filter cycle ({period} us), not a flood')
    for n in ('_setStreamingSlots', '_setStreamingTiming', 'startStreaming', 'stopStreaming'):
        note(n, True)
    v, _ = get('_getStreamingTiming')
    note('_getStreamingTiming', v == (0, 200000, 0), f'{v}')
    # the software reset: no answer (as the real unit: it re-enumerates), the committed settings back
    note('softwareReset', wr('softwareReset')[0] and get('getSerialNumber')[0] == SERIAL,
         'no answer, then the unit answers again')
    fb, _, _ = wr('getSerialNumber')
    check(not fb, 'answers after the reset')
finally:
    if sensor is not None:
        # the API's close() joins its reader thread, which can stay blocked in a read of the port it
        # closed under it (seen once: the test hung in close() for 10 min): bounded, then on
        closer = threading.Thread(target=sensor.close, daemon=True)
        closer.start()
        closer.join(5)
        if closer.is_alive():
            print('note: the API\'s close() did not return within 5 s (its reader thread is blocked); going on')
    bus.close()
    emu.stop()
    exc = sys.exc_info()[1]
    if exc is not None:  # a failed check (SystemExit) or an error: end now, not when the API's threads do
        if not isinstance(exc, SystemExit):
            import traceback
            traceback.print_exc()
        sys.stdout.flush()
        os._exit(exc.code if isinstance(exc, SystemExit) and isinstance(exc.code, int) else 1)

try:  # (exits below with os._exit: the API's reader thread may still block in a read)
    answered = sorted(n for n in cmds if results.get(n, (False,))[0])
    missing = sorted(n for n in cmds if n not in results)
    refused = sorted((n, results[n][1]) for n in cmds if n in results and not results[n][0])
    print(f'answered as a real sensor would: {len(answered)} of {len(cmds)}')
    for n, why in refused:
        print(f'  not: {n} (0x{cmds[n][0]:02X}): {why}')
    for n in missing:
        print(f'  not tried: {n} (0x{cmds[n][0]:02X})')
    check(len(answered) >= 125, f'{len(answered)} >= 125 of the API\'s {len(cmds)} USB commands answered as a real sensor would')
    # the ones docs/yost-protocol.md lists, and no other: any other failed check fails the test
    check(not missing and {n for n, _ in refused} <= EXPECTED_NOT,
          f'every command but {sorted(EXPECTED_NOT)} (docs/yost-protocol.md) answered as a real sensor would')
except SystemExit as e:
    sys.stdout.flush()
    os._exit(e.code if isinstance(e.code, int) else 1)
print('PASS')
sys.stdout.flush()
os._exit(0)  # not waiting for the API's threads (non-daemon) to end
