"""A second, deliberately plain implementation of the paper modes gmv, gmv-d and
gmvdmk in NumPy: the independent oracle the C++ core (filter/src) is checked
against, sample by sample (tests/oracle/oracle_test.py).

Written from the equations: seed paper (../shared/docs/seed-paper.md, Eqs. 1-20,
Fig. 5) and the follow-ups (../shared/docs/seed-followups.md, sections 2.2-2.4,
3.1, 3.2 and 4), with the documented parameters of filter/include/ht_filter.h
and README "Filter modes". Each equation is computed the literal way (Eq. 4's
quaternion rate, Eq. 5's exp, the triple products of Eqs. 7 and 12, Eq. 17's
sines, the regression of Eqs. 2-3 from the stored static samples), not in the
C++'s optimised forms (body-rate exp, Eigen's rotation formula, the series SLERP,
left-invariant SLERP of the corrections, West's running moments).

Choices where the papers are ambiguous or silent, as the C++ made them
(read from filter/src and ht_filter.h; each is a documented choice, none is a
line-by-line translation):
  C1  Quaternions Hamilton, scalar first, q maps sensor vectors into the
      reference frame (v_ref = q v q*); the paper's scalar-last [0,0,0,1] start
      is the identity here. The output is normalised and given w >= 0.
  C2  Time: dt = difference of the sample time stamps; the first sample uses
      nominal_dt_s = 0.01; dt <= 0, dt > max_dt_s = 0.25 or dt > clock_jump_s
      reuse the last good dt (counted as a fault, DT_FAULT flag). The
      regression's time is the sum of the dt used (filter time).
  C3  Stillness (Fig. 5): gyroMaxAvg = max over axes of |mean of the raw gyro
      over the last 50 samples| (fewer before 50 have arrived); static once it
      has been below 0.0232 rad/s for 25 consecutive samples (counting the
      current one).
  C4  Bias (Eqs. 1-3): a static sample joins the regression before the bias is
      predicted for it; every static sample since start (no forgetting); the
      slope beta1 is used only once the static times' rms spread is >= 2 s
      (else beta1 = 0, the bias is their mean); in motion Eq. 1 extrapolates, its
      time capped 60 s after the last static sample; bias 0 before any rest.
  C5  A_int, M_int: the mean of the first 25 samples, each rotated into the
      reference frame with the gyro-only orientation q_G of its step (the
      paper's "first sample" would make a start in motion inconsistent). During
      those 25 samples q_OUT = q_G (INITIALIZING); the 25th is already VALID.
      Corrections start with the 26th.
  C6  alpha (the paper's "stillness", undefined there), alpha_source = auto:
      gmv: (mean of the last 3 confidence values, clamped to [0,1])^2 (2.2);
      gmv-d: gamma filter alpha_k = 0.25 S_{k-1}^2 + 0.75 alpha_{k-1},
      alpha_0 = 0, returned as max(0, alpha) and 0.5 when below 0.01 (2.3);
      gmvdmk, and gmv / gmv-d on a sample without confidence: the
      accelerometer's (2.4, the final C#): a = accel / 9.80665 (g), trailing
      3-sample mean, d = max over axes |abar_{k-5} - abar_k| (0 until six means
      exist), s = 1 - d/0.5 for d <= 0.5 else 0, alpha_k = 0.5 s^2 + 0.5 alpha_{k-1},
      alpha_0 = 1. alpha is updated on every sample, also while initialising.
  C7  gmv-d and gmvdmk correct with the trailing 3-sample means of the
      accelerometer and the magnetometer (section 4 step 1); gmv with the raw
      sample (the seed paper).
  C8  gmv-d mu (3.1): gamma = angle(mbar, q_GA* M_int q_GA), mu' = max(0, 1 - gamma),
      mu_k = 0.25 mu'_{k-1}^2 + 0.75 mu_{k-1}, mu_0 = 0 (updated from the first
      corrected sample on).
  C9  gmvdmk mu_K (3.2, the C#): m_I = q_OUT,k-1 mbar q_OUT,k-1*; mbar30 = mean of
      the first 30 m_I (the current one included while fewer than 30);
      mu_KA = max(0, 1 - 1.5 angle(m_I, M_int)); mu_KM = max(0, 1 - rho eta),
      rho = |m_I| / |mbar30|, eta = angle(m_I, mbar30); mu_m = (mu_KA + mu_KM) / 2;
      mu_K = mean_8(mu_m) * max(0, 4 mean_8(alpha) - 3) (fewer than 8 at first).
  C10 SLERP takes the shortest path (q1 negated when q0.q1 < 0; the authors'
      MATLAB does not, their C# does); h <= 0 gives q0, h >= 1 gives q1.
  C11 Two-tier SLERP (section 4 step 7): q_SA = SLERP(q_G, q_GA, alpha),
      q_SM = SLERP(q_G, q_GM, mu), q_OUT = SLERP(q_SM, q_SA, alpha).
  C12 A sample without a field (has_mag = 0, or no field seen while
      initialising): q_GM = q_G, mu = 0, MAG_DISTURBED. gmv-d / gmvdmk also flag
      MAG_DISTURBED when mu < 0.5; ACC_REJECTED when alpha <= 0.
Hostile-input rejection (NaN, absurd magnitudes) is not modelled: the inputs
used here have none (the C++ API tests cover it).
"""
import math

import numpy as np

G = 9.80665
FLAG_VALID, FLAG_INIT, FLAG_STATIC, FLAG_MAG, FLAG_ACC_REJ, FLAG_DT = 1, 2, 4, 8, 16, 64

# documented defaults (filter/include/ht_filter.h)
P = dict(gyro_avg_window=50, static_count=25, gyro_threshold_rad_s=0.0232, bias_min_span_s=2.0,
         bias_max_extrapolate_s=60.0, ref_init_samples=25, nominal_dt_s=0.01, max_dt_s=0.25, clock_jump_s=5.0)


# ---------- quaternions: numpy arrays (w, x, y, z), Hamilton product ----------
def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def conj(q):
    return np.array([q[0], -q[1], -q[2], -q[3]])


def pure(v):
    return np.array([0.0, v[0], v[1], v[2]])


def normalize(q):
    return q / np.linalg.norm(q)


def qexp(p):
    """exp of a pure quaternion p = [0, v]: [cos|v|, sin|v| v/|v|]."""
    v = p[1:]
    n = np.linalg.norm(v)
    if n == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate(([math.cos(n)], math.sin(n) / n * v))


def to_sensor(q, v_ref):
    """Eq. 6/7/12: q* (x) v (x) q."""
    return qmul(qmul(conj(q), pure(v_ref)), q)[1:]


def to_ref(q, v_sensor):
    """q (x) v (x) q*."""
    return qmul(qmul(q, pure(v_sensor)), conj(q))[1:]


def angle(a, b):
    """Angle between two vectors, rad."""
    c, d = np.linalg.norm(np.cross(a, b)), float(np.dot(a, b))
    return 0.0 if c == 0.0 and d == 0.0 else math.atan2(c, d)


def qangle(a, b):
    """Rotation angle of a* (x) b, rad, sign-invariant."""
    d = qmul(conj(a), b)
    return 2.0 * math.atan2(np.linalg.norm(d[1:]), abs(d[0]))


def alignment(meas, pred):
    """Eqs. 8-10 / 13-15: H(meas x pred, |meas||pred| + meas.pred), normalised."""
    v = np.cross(meas, pred)
    w = np.linalg.norm(meas) * np.linalg.norm(pred) + float(np.dot(meas, pred))
    return normalize(np.concatenate(([w], v)))


def slerp(q0, q1, h):
    """Eqs. 17-18, shortest path (C10)."""
    if h <= 0.0:
        return q0
    d = float(np.dot(q0, q1))
    if d < 0.0:
        q1, d = -q1, -d
    if h >= 1.0:
        return q1
    om = math.atan2(np.linalg.norm(q1 - d * q0), d)  # accurate for small arcs, unlike acos
    if om == 0.0:
        return q0
    s = math.sin(om)
    return normalize((math.sin((1.0 - h) * om) * q0 + math.sin(h * om) * q1) / s)


# ---------- the filter ----------
class PaperFilter:
    def __init__(self, mode):
        assert mode in ('gmv', 'gmv-d', 'gmvdmk')
        self.mode = mode
        self.q = np.array([1.0, 0.0, 0.0, 0.0])
        self.t_s = 0.0
        self.last_t_us = None
        self.last_good_dt = P['nominal_dt_s']
        self.gyro_win = []           # C3
        self.run = 0
        self.bias_t = np.zeros(1 << 16)  # C4: static samples, time from the first
        self.bias_b = np.zeros((1 << 16, 3))
        self.bias_n = 0
        self.bias_t0 = 0.0
        self.beta0 = np.zeros(3)
        self.beta1 = np.zeros(3)
        self.init_n = self.init_mag_n = 0
        self.A_sum, self.M_sum = np.zeros(3), np.zeros(3)
        self.A_int = self.M_int = None
        self.acc3, self.mag3 = [], []   # C7
        self.conf3 = []                 # C6 gmv
        self.gamma_alpha, self.gamma_prev = 0.0, None
        self.acc_alpha, self.acc_a3, self.acc_hist = 1.0, [], []
        self.mu, self.mu_prime_prev = 0.0, None  # C8
        self.m30 = []                   # C9
        self.mu_m8, self.alpha8 = [], []

    # C2
    def _dt(self, t_us):
        dt, fault = P['nominal_dt_s'], False
        if self.last_t_us is not None:
            d = (t_us - self.last_t_us) * 1e-6
            if d <= 0.0 or d > P['clock_jump_s'] or d > P['max_dt_s']:
                dt, fault = self.last_good_dt, True
            else:
                dt = self.last_good_dt = d
        self.last_t_us = t_us
        return dt, fault

    # C3
    def _still(self, g):
        self.gyro_win.append(g)
        if len(self.gyro_win) > P['gyro_avg_window']:
            self.gyro_win.pop(0)
        max_avg = float(np.max(np.abs(np.mean(np.array(self.gyro_win), axis=0))))
        self.run = self.run + 1 if max_avg < P['gyro_threshold_rad_s'] else 0
        return self.run >= P['static_count']

    # C4, Eqs. 1-3
    def _bias_add(self, t, g):
        if self.bias_n == 0:
            self.bias_t0 = t
        self.bias_t[self.bias_n] = t - self.bias_t0
        self.bias_b[self.bias_n] = g
        self.bias_n += 1
        ts, bs = self.bias_t[:self.bias_n], self.bias_b[:self.bias_n]
        tbar, bbar = ts.mean(), bs.mean(axis=0)
        stt = float(np.sum((ts - tbar) ** 2))
        if self.bias_n > 1 and stt > 0.0 and stt / self.bias_n >= P['bias_min_span_s'] ** 2:
            self.beta1 = np.sum((ts - tbar)[:, None] * (bs - bbar), axis=0) / stt  # Eq. 2
        else:
            self.beta1 = np.zeros(3)
        self.beta0 = bbar - self.beta1 * tbar  # Eq. 3

    def _bias(self, t):
        if self.bias_n == 0:
            return np.zeros(3)
        tt = min(t - self.bias_t0, self.bias_t[self.bias_n - 1] + P['bias_max_extrapolate_s'])
        return self.beta0 + self.beta1 * tt  # Eq. 1

    # C6
    def _alpha_accel(self, acc):
        self.acc_a3.append(acc / G)
        if len(self.acc_a3) > 3:
            self.acc_a3.pop(0)
        self.acc_hist.append(np.mean(np.array(self.acc_a3), axis=0))
        if len(self.acc_hist) > 6:
            self.acc_hist.pop(0)
        d = float(np.max(np.abs(self.acc_hist[0] - self.acc_hist[-1]))) if len(self.acc_hist) == 6 else 0.0
        s = 1.0 - d / 0.5 if d <= 0.5 else 0.0
        self.acc_alpha = 0.5 * s * s + 0.5 * self.acc_alpha
        return self.acc_alpha

    def _alpha(self, smp):
        if self.mode == 'gmvdmk' or not smp['has_confidence']:
            return self._alpha_accel(smp['accel'])
        c = min(1.0, max(0.0, smp['confidence']))
        if self.mode == 'gmv':
            self.conf3.append(c)
            if len(self.conf3) > 3:
                self.conf3.pop(0)
            return (sum(self.conf3) / len(self.conf3)) ** 2
        if self.gamma_prev is not None:
            self.gamma_alpha = 0.25 * self.gamma_prev ** 2 + 0.75 * self.gamma_alpha
        self.gamma_prev = c
        a = max(0.0, self.gamma_alpha)
        return 0.5 if a < 0.01 else a

    # C8
    def _mu_gmvd(self, mbar, qGA):
        if self.mu_prime_prev is not None:
            self.mu = 0.25 * self.mu_prime_prev ** 2 + 0.75 * self.mu
        self.mu_prime_prev = max(0.0, 1.0 - angle(mbar, to_sensor(qGA, self.M_int)))
        return self.mu

    # C9
    def _mu_k(self, mbar, q_prev, alpha):
        m_i = to_ref(q_prev, mbar)
        if len(self.m30) < 30:
            self.m30.append(m_i)
        m30 = np.mean(np.array(self.m30), axis=0)
        ka = max(0.0, 1.0 - 1.5 * angle(m_i, self.M_int))
        n30 = np.linalg.norm(m30)
        rho = np.linalg.norm(m_i) / n30 if n30 > 0 else 0.0
        km = max(0.0, 1.0 - rho * angle(m_i, m30))
        self.mu_m8 = (self.mu_m8 + [0.5 * (ka + km)])[-8:]
        self.alpha8 = (self.alpha8 + [alpha])[-8:]
        return float(np.mean(self.mu_m8)) * max(0.0, 4.0 * float(np.mean(self.alpha8)) - 3.0)

    def step(self, smp):
        """smp: dict t_us, gyro, accel, mag (np arrays), has_mag, has_confidence, confidence.
        Returns (q_out (w,x,y,z), flags)."""
        flags = 0
        dt, fault = self._dt(smp['t_us'])
        if fault:
            flags |= FLAG_DT
        self.t_s += dt
        g = smp['gyro']
        static = self._still(g)
        if static:
            self._bias_add(self.t_s, g)
            flags |= FLAG_STATIC
        omega = g - self._bias(self.t_s)
        q0 = self.q
        qdot = 0.5 * qmul(q0, pure(omega))                       # Eq. 4
        qG = normalize(qmul(qexp(dt * qmul(qdot, conj(q0))), q0))  # Eq. 5
        acc, mag, has_mag = smp['accel'], smp['mag'], smp['has_mag']
        smooth = self.mode != 'gmv'
        if smooth:
            self.acc3 = (self.acc3 + [acc])[-3:]
            if has_mag:
                self.mag3 = (self.mag3 + [mag])[-3:]
        alpha = self._alpha(smp)
        mu = 1.0
        q = qG
        if self.A_int is None:  # C5
            self.A_sum = self.A_sum + to_ref(qG, acc)
            self.init_n += 1
            if has_mag:
                self.M_sum = self.M_sum + to_ref(qG, mag)
                self.init_mag_n += 1
            if self.init_n >= P['ref_init_samples']:
                self.A_int = self.A_sum / self.init_n
                self.M_int = self.M_sum / self.init_mag_n if self.init_mag_n else np.zeros(3)
            flags |= FLAG_INIT
        else:
            mag_ok = has_mag and self.init_mag_n > 0
            a0 = np.mean(np.array(self.acc3), axis=0) if smooth else acc
            m0 = np.mean(np.array(self.mag3), axis=0) if smooth and mag_ok else mag
            qGA = normalize(qmul(qG, alignment(a0, to_sensor(qG, self.A_int))))                      # Eqs. 7-11
            qGM = normalize(qmul(qG, alignment(m0, to_sensor(qG, self.M_int)))) if mag_ok else qG  # Eqs. 12-16
            if self.mode == 'gmv':
                q = slerp(qGM, qGA, alpha)  # Eqs. 19-20
                if not mag_ok:
                    flags |= FLAG_MAG
            else:
                if not mag_ok:
                    mu = 0.0
                elif self.mode == 'gmv-d':
                    mu = self._mu_gmvd(m0, qGA)
                else:
                    mu = self._mu_k(m0, q0, alpha)
                qSA = slerp(qG, qGA, alpha)
                qSM = slerp(qG, qGM, mu)
                q = slerp(qSM, qSA, alpha)  # C11
                if mu < 0.5:
                    flags |= FLAG_MAG
        q = normalize(q)
        if q[0] < 0:
            q = -q
        self.q = q
        if self.A_int is not None:
            flags |= FLAG_VALID
        if alpha <= 0.0:
            flags |= FLAG_ACC_REJ
        return q, flags
