// The filter: per-sample orchestration of the units (stillness, bias,
// integration, corrections, alpha/mu, SLERP) and the C API.
#include <cmath>
#include <cstring>
#include <new>
#include <type_traits>

#include "bias.hpp"
#include "ht_filter.h"
#include "quat.hpp"
#include "stillness.hpp"
#include "trust.hpp"

namespace {

using namespace ht;

constexpr uint32_t kMagic = 0x48544631u; // "HTF1"
constexpr double kG = 9.80665;           // m/s^2 per g (alpha thresholds are in g)

struct Counters {
    int64_t n_samples, n_nonfinite, n_range, n_dt_nonpos, n_gaps, n_jumps;
};

} // namespace

struct ht_filter {
    uint32_t magic;
    uint32_t size;
    ht_filter_params p;

    double q[4];                 // q_OUT (w,x,y,z), fed back as q0
    Stillness still;
    StillnessTime still_t;       // robust: stillness in seconds
    double init_s;               // robust: time averaged into A_int / M_int so far
    BiasRegression bias;
    double bias_motion[3];       // robust: in-motion bias correction, rad/s
    double since_rest_s;         // robust: time since the last static sample (large before the first)
    AlphaSeed alpha_seed;
    AlphaGamma alpha_gamma;
    AlphaAccel alpha_accel;
    MuGmvd mu_gmvd;
    MuK mu_k;
    TrailingMean3<3> acc3, mag3;

    double A_int[3], M_int[3];   // reference gravity (specific force) and field, reference frame
    double up[3], M_h[3];        // derived once: unit A_int, horizontal part of M_int
    double M_norm, dip_ref;      // |M_int|, dip of M_int below the horizontal (rad)
    double A_sum[3], M_sum[3];
    int init_n, init_mag_n;
    bool initialized;

    double filter_time_s;        // sum of the dt used: monotonic, immune to clock jumps
    int64_t last_t_us;
    bool have_t;
    double last_good_dt_s;
    double mag_disturbed_s;
    double mag_norm_var, mag_dip_var; // robust: mean square of the trusted field's norm (ratio) and dip deviations
    // robust, mag_new_s: a second norm and dip reference (alt_on), and the candidate for it: the running
    // mean and mean square of the rejected field's norm (ratio to M_norm) and dip since cand_s began
    bool alt_on;
    double alt_norm, alt_dip, alt_norm_var, alt_dip_var;
    double cand_s, cand_n1, cand_n2, cand_d1, cand_d2;
    double alt_unc_rad;          // the drift bound of the second reference: cand_unc_rad when it was accepted, then grown
    double cand_unc_rad;         // the drift bound of the candidate: grown from 0 since it began
    double heading_unc_rad;      // robust: how far the heading may have drifted since the field last corrected it
    double acc_lp[3];            // robust: low-passed accelerometer in the reference frame, m/s^2
    bool have_acc_lp;
    double lp_s1[3], lp_s2[3];   // robust, tilt_lp_order 2: low-pass state (value, rate) in the reference frame
    double last_mag[3];          // for the lazily computed diagnostics
    int last_has_mag;
    double dqA[4], dqM[4];       // last corrections, for the diagnostics' angles

    Counters c;
    ht_filter_diag last_diag;
    ht_filter_output last_out;
};

static_assert(std::is_trivially_copyable<ht_filter>::value, "state must be a plain blob");

namespace {

Quaterniond getq(const double q[4]) { return Quaterniond(q[0], q[1], q[2], q[3]); }
void putq(double q[4], const Quaterniond &v)
{
    q[0] = v.w();
    q[1] = v.x();
    q[2] = v.y();
    q[3] = v.z();
}
Vector3d v3(const double a[3]) { return Vector3d(a[0], a[1], a[2]); }
void put3(double o[3], const Vector3d &v)
{
    o[0] = v.x();
    o[1] = v.y();
    o[2] = v.z();
}

bool finite3(const double v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double norm3_sq(const double v[3]) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; }

void reset_state(ht_filter *f)
{
    const ht_filter_params p = f->p;
    std::memset(f, 0, sizeof *f);
    f->magic = kMagic;
    f->size = sizeof *f;
    f->p = p;
    putq(f->q, Quaterniond::Identity());
    f->still.init(p.gyro_avg_window, p.static_count, p.gyro_threshold_rad_s);
    f->still_t.init(p.still_avg_tau_s, p.still_min_s, p.gyro_threshold_rad_s);
    f->bias.init(p.bias_forget_tau_s, p.bias_min_span_s, p.bias_extrapolate != 0, p.bias_max_extrapolate_s);
    f->last_good_dt_s = p.nominal_dt_s;
    f->since_rest_s = 1e9;
    f->last_diag.mu = 1.0;
    putq(f->last_out.q_wxyz, Quaterniond::Identity());
    f->last_out.flags = HT_FILTER_FLAG_INITIALIZING;
}

// 0 = accept; otherwise which counter.
int classify_sample(const ht_filter_params &p, const ht_filter_sample &s)
{
    // Fast path: every squared norm within range (a NaN or Inf fails the <=) and a finite confidence.
    if (norm3_sq(s.gyro_rad_s) <= p.max_gyro_rad_s * p.max_gyro_rad_s &&
        norm3_sq(s.accel_m_s2) <= p.max_accel_m_s2 * p.max_accel_m_s2 &&
        (!s.has_mag || norm3_sq(s.mag_ut) <= p.max_mag_ut * p.max_mag_ut) &&
        (!s.has_confidence || std::isfinite(s.confidence))) {
        return 0;
    }
    if (!finite3(s.gyro_rad_s) || !finite3(s.accel_m_s2) || (s.has_mag && !finite3(s.mag_ut)) ||
        (s.has_confidence && !std::isfinite(s.confidence))) {
        return 1;
    }
    if (norm3_sq(s.gyro_rad_s) > p.max_gyro_rad_s * p.max_gyro_rad_s ||
        norm3_sq(s.accel_m_s2) > p.max_accel_m_s2 * p.max_accel_m_s2 ||
        (s.has_mag && norm3_sq(s.mag_ut) > p.max_mag_ut * p.max_mag_ut)) {
        return 2;
    }
    return 0;
}

// dt from the sample clock, with faults counted. Returns the dt to integrate with.
double step_dt(ht_filter *f, int64_t t_us, bool *fault)
{
    *fault = false;
    double dt = f->p.nominal_dt_s;
    if (f->have_t) {
        const double d = (double)(t_us - f->last_t_us) * 1e-6;
        if (d <= 0.0) {
            f->c.n_dt_nonpos++;
            if (d < -f->p.max_dt_s) {
                f->c.n_jumps++;
            }
            dt = f->last_good_dt_s;
            *fault = true;
        } else if (d > f->p.clock_jump_s) {
            f->c.n_jumps++;
            dt = f->last_good_dt_s;
            *fault = true;
        } else if (d > f->p.max_dt_s) {
            f->c.n_gaps++;
            dt = f->last_good_dt_s;
            *fault = true;
        } else {
            dt = d;
            f->last_good_dt_s = d;
        }
    }
    f->last_t_us = t_us;
    f->have_t = true;
    return dt;
}

// alpha per mode and source (filter/README.md); only the estimator in use is fed.
double compute_alpha(ht_filter *f, const ht_filter_sample &s, const Vector3d &accel)
{
    const ht_alpha_source src = f->p.alpha_source;
    const bool use_conf = src == HT_ALPHA_CONFIDENCE || (src == HT_ALPHA_AUTO && s.has_confidence &&
                                                         f->p.mode != HT_MODE_GMVDMK);
    if (!use_conf) {
        return f->alpha_accel.update(accel / kG);
    }
    if (!s.has_confidence) {
        return 0.0; // CONFIDENCE asked for, none in this sample: do not trust the accelerometer
    }
    const double c = s.confidence < 0.0 ? 0.0 : (s.confidence > 1.0 ? 1.0 : s.confidence);
    return f->p.mode == HT_MODE_GMV_D ? f->alpha_gamma.update(c) : f->alpha_seed.update(c);
}

// Second-order Butterworth low-pass (natural frequency sqrt(2)/tau, damping 1/sqrt(2)), per axis,
// in physical state form (value y, its rate v) stepped by backward Euler with this sample's dt:
// unconditionally stable and exact to first order in dt for any dt sequence, so irregular or
// changing rates leave no transient (a recursive filter with per-dt coefficients would).
Vector3d lowpass2(ht_filter *f, const Vector3d &x, double dt, double tau)
{
    if (!f->have_acc_lp) { // start at the steady state of a constant input
        put3(f->lp_s1, x);
        put3(f->lp_s2, Vector3d::Zero());
    }
    const double w = std::sqrt(2.0) / tau, zeta = std::sqrt(0.5);
    const Vector3d y = v3(f->lp_s1);
    const Vector3d v = (v3(f->lp_s2) + dt * w * w * (x - y)) / (1.0 + 2.0 * zeta * w * dt + w * w * dt * dt);
    put3(f->lp_s2, v);
    put3(f->lp_s1, y + dt * v);
    return v3(f->lp_s1);
}

// robust: the in-motion bias integrates the corrections (rotation vector e, sensor frame, rad) with
// time constant bias_motion_tau_s: a bias b makes the corrections average -b dt per step, so the
// estimate converges to b in about that time whatever the rate. Each axis of the total estimate
// (rests + motion) stays within +-bias_motion_max_rad_s: the corrections also carry the errors of a
// distorted field or a long acceleration, and no error may grow the bias without bound.
void bias_motion_update(ht_filter *f, const Vector3d &e, double tau_s)
{
    double rest[3];
    f->bias.predict(f->filter_time_s, rest);
    const double lim = f->p.bias_motion_max_rad_s;
    // the rests' bias is better than the corrections' (which also carry the tilt filter's lag and
    // field errors): just after a rest they count little, after bias_motion_rest_s of motion half,
    // before any rest fully
    const double g = f->since_rest_s / (f->since_rest_s + f->p.bias_motion_rest_s);
    for (int j = 0; j < 3; j++) {
        const double b = f->bias_motion[j] - g * e[j] / tau_s;
        f->bias_motion[j] = max2(-lim - rest[j], min2(lim - rest[j], b));
    }
}

// robust: a norm or dip tolerance, mag_tol_sigmas times the RMS deviation of the trusted samples
// (mean square var), within [tol, tol_max]
double mag_tol(const ht_filter_params &p, double tol, double tol_max, double var)
{
    return max2(tol, min2(tol_max, p.mag_tol_sigmas * std::sqrt(var)));
}

void set_reference_derived(ht_filter *f)
{
    const Vector3d up = v3(f->A_int).normalized();
    const Vector3d M = v3(f->M_int);
    put3(f->up, up);
    put3(f->M_h, M - M.dot(up) * up);
    f->M_norm = M.norm();
    f->dip_ref = f->M_norm > 0 ? std::asin(std::fmax(-1.0, std::fmin(1.0, -M.dot(up) / f->M_norm))) : 0.0;
}

} // namespace

static void filter_step(ht_filter *f, const ht_filter_sample &s, ht_filter_output *out)
{
    const ht_filter_params &p = f->p;
    ht_filter_diag &dg = f->last_diag;
    uint32_t flags = 0;

    bool dt_fault = false;
    const double dt = step_dt(f, s.t_us, &dt_fault);
    if (dt_fault) {
        flags |= HT_FILTER_FLAG_DT_FAULT;
    }
    f->filter_time_s += dt;
    const double t = f->filter_time_s;

    // 1. stillness and bias (Eqs. 1-3).
    double bias_now[3];
    f->bias.predict(t, bias_now); // before this sample (robust's stillness uses it)
    const bool robust = p.mode == HT_MODE_ROBUST;
    double g_still[3];
    for (int j = 0; j < 3; j++) {
        // robust: detect stillness on the bias-corrected rate (a large bias cannot hide rest)
        g_still[j] = robust ? s.gyro_rad_s[j] - bias_now[j] - f->bias_motion[j] : s.gyro_rad_s[j];
    }
    const bool is_static = robust ? f->still_t.push(g_still, dt) : f->still.push(g_still);
    if (is_static) {
        f->bias.add(t, s.gyro_rad_s);
        f->bias.predict(t, bias_now);
        if (robust) {
            f->bias_motion[0] = f->bias_motion[1] = f->bias_motion[2] = 0.0;
            f->since_rest_s = 0.0;
        }
        flags |= HT_FILTER_FLAG_STATIC;
    }
    if (robust && !is_static) {
        f->since_rest_s = min2(1e9, f->since_rest_s + dt);
    }
    Vector3d omega = v3(s.gyro_rad_s) - v3(bias_now) - v3(f->bias_motion);

    // 2. integration (Eqs. 4-5).
    const Quaterniond q0 = getq(f->q);
    // Eq. 5 (same value, fewer products). Not normalized here: q0 and exp are unit, and q_OUT is
    // normalized once at the end of the step (one square root and division fewer on the serial path).
    const Quaterniond qG = integrate_body_unnormalized(q0, omega, dt);

    const Vector3d acc = v3(s.accel_m_s2);
    const Vector3d mag = v3(s.mag_ut);
    const bool smooth = p.mode == HT_MODE_GMV_D || p.mode == HT_MODE_GMVDMK; // 3-sample means (the authors')
    if (smooth) {
        f->acc3.push(s.accel_m_s2);
        if (s.has_mag) {
            f->mag3.push(s.mag_ut);
        }
    }
    const double alpha = p.mode == HT_MODE_GYRO ? 0.0 : compute_alpha(f, s, acc); // gyro: no correction to weigh

    Quaterniond qOut = qG;
    double mu = 1.0;
    putq(f->dqA, Quaterniond::Identity());
    putq(f->dqM, Quaterniond::Identity());

    if (!f->initialized) {
        // Reference vectors: the first ref_init_samples (robust: ref_init_s), each rotated into the
        // reference frame with the gyro-only orientation, averaged.
        put3(f->A_sum, v3(f->A_sum) + to_ref(qG, acc));
        f->init_n++;
        f->init_s += dt;
        if (s.has_mag) {
            put3(f->M_sum, v3(f->M_sum) + to_ref(qG, mag));
            f->init_mag_n++;
        }
        if (robust ? f->init_s >= p.ref_init_s * (1.0 - 1e-9) : f->init_n >= p.ref_init_samples) {
            put3(f->A_int, v3(f->A_sum) / f->init_n);
            if (f->init_mag_n > 0) {
                put3(f->M_int, v3(f->M_sum) / f->init_mag_n);
            }
            set_reference_derived(f);
            f->initialized = true;
        }
        flags |= HT_FILTER_FLAG_INITIALIZING;
    } else if (p.mode != HT_MODE_GYRO) {
        const Vector3d A_int = v3(f->A_int), M_int = v3(f->M_int);
        const bool mag_ok = s.has_mag && f->init_mag_n > 0;
        const Vector3d a_meas = smooth ? f->acc3.mean() : acc;
        const Vector3d m_meas = smooth ? f->mag3.mean() : mag;

        // 3. gravity correction (Eqs. 7-11) and 4. magnetic correction (Eqs. 12-16),
        // as the correction quaternions dqA, dqM (q_GA = q_G dqA, q_GM = q_G dqM).
        Quaterniond dqA = Quaterniond::Identity(), dqM = Quaterniond::Identity();
        if (p.mode != HT_MODE_ROBUST) {
            dqA = vector_alignment(a_meas, to_sensor(qG, A_int));
            putq(f->dqA, dqA);
            if (mag_ok) {
                dqM = vector_alignment(m_meas, to_sensor(qG, M_int));
                putq(f->dqM, dqM);
            }
        }

        switch (p.mode) {
        case HT_MODE_GMV: // 5. Eq. 19: SLERP(q_GM, q_GA, alpha)
            // SLERP is left-invariant (SLERP(g a, g b, t) = g SLERP(a, b, t), tested), so this is
            // q_G SLERP(dqM, dqA, alpha): one product instead of two, the same orientation.
            qOut = qG * slerp_unnormalized(dqM, dqA, alpha); // normalized once below
            if (!mag_ok) {
                flags |= HT_FILTER_FLAG_MAG_DISTURBED;
            }
            break;
        case HT_MODE_GMV_D:
        case HT_MODE_GMVDMK: {
            const Quaterniond qGA = normalized_or_identity(qG * dqA);
            const Quaterniond qGM = normalized_or_identity(qG * dqM);
            if (!mag_ok) {
                mu = 0.0;
            } else if (p.mode == HT_MODE_GMV_D) {
                mu = f->mu_gmvd.update(m_meas, to_sensor(qGA, M_int));
            } else {
                mu = f->mu_k.update(to_ref(q0, m_meas), M_int, alpha);
            }
            const Quaterniond qSA = slerp(qG, qGA, alpha);
            const Quaterniond qSM = slerp(qG, qGM, mu);
            qOut = slerp(qSM, qSA, alpha);
            if (mu < 0.5) {
                flags |= HT_FILTER_FLAG_MAG_DISTURBED;
            }
            break;
        }
        case HT_MODE_ROBUST: {
            // Tilt: the accelerometer is rotated into the reference frame and
            // low-passed there (time constant tilt_tau_s), where linear
            // accelerations average out while gravity stays; the filtered
            // vector is then brought to the reference vertical by a pure
            // inclination rotation (about an axis perpendicular to it).
            Quaterniond q = qG;
            const Vector3d up = v3(f->up);
            if (std::fabs(acc.norm() - A_int.norm()) < p.acc_reject_m_s2) {
                const Vector3d a_ref = to_ref(qG, acc);
                Vector3d a_lp = f->have_acc_lp ? v3(f->acc_lp) : a_ref;
                const double tau = p.tilt_tau_s;
                if (p.tilt_lp_order == 2) {
                    a_lp = lowpass2(f, a_ref, dt, tau);
                } else {
                    a_lp += min2(1.0, dt / tau) * (a_ref - a_lp);
                }
                const Quaterniond r = vector_alignment(a_lp, up);
                putq(f->dqA, r); // diagnostics: the filtered gravity's angle to the vertical
                q = normalized_or_identity(r * qG);
                put3(f->acc_lp, to_ref(r, a_lp));
                put3(f->lp_s1, to_ref(r, v3(f->lp_s1))); // the filter's memory turns with the frame
                put3(f->lp_s2, to_ref(r, v3(f->lp_s2)));
                f->have_acc_lp = true;
                if (p.bias_tilt_tau_s > 0.0 && !is_static) {
                    // integral action on the tilt correction: the bias that is observable in motion
                    // (the horizontal axes of the reference frame), in the sensor frame
                    bias_motion_update(f, to_sensor(qG, rotvec(r)), p.bias_tilt_tau_s);
                }
            } else {
                flags |= HT_FILTER_FLAG_ACC_REJECTED; // a shock: the filtered vector is kept as it is
            }
            // Heading: rotate about the reference vertical only, so magnetic errors
            // never move the inclination; skip when norm or dip disagree with M_int.
            if (mag_ok) {
                const Vector3d m_ref = to_ref(q, mag);
                const double mn = m_ref.norm(), Mn = f->M_norm;
                const double dip = mn > 0 ? std::asin(max2(-1.0, min2(1.0, -m_ref.dot(up) / mn))) : 0.0;
                // trust falls linearly to 0 as the norm or the dip leave the reference
                // The tolerances follow this sensor's own scatter in a field it trusts (a phone's
                // magnetometer wanders by +-10 %, a calibrated Yost's by 1 %): mag_tol_sigmas times
                // the RMS deviation of the trusted samples, within [tol, tol_max].
                const double d_norm = mn / Mn - 1.0, d_dip = dip - f->dip_ref;
                const double tol_norm = mag_tol(p, p.mag_norm_tol, p.mag_norm_tol_max, f->mag_norm_var);
                const double tol_dip = mag_tol(p, p.mag_dip_tol_rad, p.mag_dip_tol_max_rad, f->mag_dip_var);
                double w_norm = 1.0 - std::fabs(d_norm) / tol_norm;
                double w_dip = 1.0 - std::fabs(d_dip) / tol_dip;
                bool use_alt = false; // the second norm and dip reference agrees better than the start's
                double a_norm = 0.0, a_dip = 0.0;
                if (p.mag_new_s > 0.0) {
                    // the second reference: trusted as much as the field agrees with either
                    if (f->alt_on) {
                        a_norm = mn / f->alt_norm - 1.0;
                        a_dip = dip - f->alt_dip;
                        const double ta_norm = mag_tol(p, p.mag_norm_tol, p.mag_norm_tol_max, f->alt_norm_var);
                        const double ta_dip = mag_tol(p, p.mag_dip_tol_rad, p.mag_dip_tol_max_rad, f->alt_dip_var);
                        const double wa_norm = 1.0 - std::fabs(a_norm) / ta_norm, wa_dip = 1.0 - std::fabs(a_dip) / ta_dip;
                        if (wa_norm > 0.0 && wa_dip > 0.0 && wa_norm * wa_dip > max2(0.0, w_norm) * max2(0.0, w_dip)) {
                            w_norm = wa_norm;
                            w_dip = wa_dip;
                            use_alt = true;
                        }
                    }
                    if (w_norm > 0.0 && w_dip > 0.0) {
                        f->cand_s = 0.0; // a reference agrees: no candidate
                    } else {
                        // a candidate: the norm and dip of the rejected field, steady for mag_new_s
                        const double r = mn / Mn;
                        if (f->cand_s <= 0.0) {
                            f->cand_n1 = f->cand_d1 = f->cand_n2 = f->cand_d2 = 0.0;
                            f->cand_unc_rad = 0.0;
                        }
                        const double k = dt / (f->cand_s + dt); // running mean since the candidate began
                        f->cand_n1 += k * (r - f->cand_n1);
                        f->cand_n2 += k * (r * r - f->cand_n2);
                        f->cand_d1 += k * (dip - f->cand_d1);
                        f->cand_d2 += k * (dip * dip - f->cand_d2);
                        f->cand_s += dt;
                        const double vn = max2(0.0, f->cand_n2 - f->cand_n1 * f->cand_n1) / max2(1e-12, f->cand_n1 * f->cand_n1);
                        const double vd = max2(0.0, f->cand_d2 - f->cand_d1 * f->cand_d1);
                        const double sig = max2(1.0, p.mag_tol_sigmas);
                        if (vn > (p.mag_norm_tol_max / sig) * (p.mag_norm_tol_max / sig) || vd > (p.mag_dip_tol_max_rad / sig) * (p.mag_dip_tol_max_rad / sig)) {
                            f->cand_s = 0.0; // not steady: start again from this sample
                        } else if (f->cand_s >= p.mag_new_s) {
                            f->alt_on = true;
                            f->alt_norm = f->cand_n1 * Mn;
                            f->alt_dip = f->cand_d1;
                            f->alt_norm_var = vn;
                            f->alt_dip_var = vd;
                            f->alt_unc_rad = f->cand_unc_rad; // a replacement does not inherit the old bound
                            f->cand_s = 0.0;
                        }
                    }
                }
                const Vector3d mh = m_ref - m_ref.dot(up) * up;
                const Vector3d Mh = v3(f->M_h);
                const double psi = std::atan2(up.dot(mh.cross(Mh)), mh.dot(Mh));
                // ... and as the heading it asks for leaves what the gyro can have drifted since the
                // field was last trusted: a field with the reference's norm and dip that points
                // elsewhere is a distortion, not the reference
                // (the bound grows as fast as the bias is uncertain: fully before any rest, a tenth
                // of it right after one, as the in-motion bias gain)
                const double g_unc = max2(0.1, f->since_rest_s / (f->since_rest_s + p.bias_motion_rest_s));
                f->heading_unc_rad = min2(M_PI, f->heading_unc_rad + g_unc * p.heading_drift_rad_s * dt);
                const double d_unc = g_unc * p.heading_drift_rad_s * dt;
                // the second reference's bound is capped at mag_heading_tol_rad once a rest has given the
                // bias; before any rest the bias is unknown (a phone's 4-6 deg/s) and the heading may have
                // drifted any angle, so like the start's its bound is capped only by pi
                const double unc_cap = f->bias.n > 0 ? p.mag_heading_tol_rad : M_PI;
                f->alt_unc_rad = min2(unc_cap, f->alt_unc_rad + d_unc);
                f->cand_unc_rad = min2(unc_cap, f->cand_unc_rad + d_unc);
                // the second reference may turn the heading only by what the gyro can have drifted since
                // its candidate began (a steady distorted field must not pull the heading to itself)
                const double psi_ok =
                    p.mag_heading_tol_rad + 2.0 * (use_alt ? f->alt_unc_rad : f->heading_unc_rad);
                const double w_head = 1.0 - max2(0.0, std::fabs(psi) - psi_ok) / p.mag_heading_tol_rad;
                const double w = w_norm > 0.0 && w_dip > 0.0 && w_head > 0.0 ? w_norm * w_dip * w_head : 0.0;
                if (w > 0.0) {
                    f->mag_disturbed_s = 0.0;
                    const double ka = min2(1.0, dt / p.mag_adapt_tau_s);
                    if (use_alt) {
                        f->alt_norm_var += ka * (a_norm * a_norm - f->alt_norm_var);
                        f->alt_dip_var += ka * (a_dip * a_dip - f->alt_dip_var);
                    } else {
                        f->mag_norm_var += ka * (d_norm * d_norm - f->mag_norm_var);
                        f->mag_dip_var += ka * (d_dip * d_dip - f->mag_dip_var);
                    }
                    const double k = min2(1.0, w * dt / p.heading_tau_s);
                    if (use_alt) { // the start's reference keeps its own bound: it is not what corrected
                        f->alt_unc_rad *= 1.0 - k;
                    } else {
                        f->heading_unc_rad *= 1.0 - k;
                    }
                    const Quaterniond r(Eigen::AngleAxisd(k * psi, up));
                    if (p.bias_motion_tau_s > 0.0 && !is_static) {
                        // ... and on the heading correction: the bias about the vertical
                        bias_motion_update(f, to_sensor(q, (k * psi) * up), p.bias_motion_tau_s);
                    }
                    q = normalized_or_identity(r * q);
                    mu = w;
                    if (w < 0.5) {
                        flags |= HT_FILTER_FLAG_MAG_DISTURBED;
                    }
                } else {
                    f->mag_disturbed_s += dt;
                    mu = 0.0;
                    flags |= HT_FILTER_FLAG_MAG_DISTURBED;
                    if (p.mag_reaccept_s > 0.0 && f->mag_disturbed_s > p.mag_reaccept_s && is_static) {
                        put3(f->M_int, m_ref); // accept the new field as the reference
                        set_reference_derived(f);
                        f->mag_disturbed_s = 0.0;
                    }
                }
            } else {
                mu = 0.0;
            }
            qOut = q;
            break;
        }
        default:
            break;
        }
    }

    qOut = normalized_or_identity(qOut);
    if (qOut.w() < 0) { // canonical sign: w >= 0
        qOut.coeffs() *= -1.0;
    }
    putq(f->q, qOut);
    if (f->initialized) {
        flags |= HT_FILTER_FLAG_VALID;
    }
    if (alpha <= 0.0 && p.mode != HT_MODE_ROBUST && p.mode != HT_MODE_GYRO) {
        flags |= HT_FILTER_FLAG_ACC_REJECTED;
    }

    f->c.n_samples++;
    double slope[3];
    f->bias.slope(slope);
    for (int j = 0; j < 3; j++) {
        dg.gyro_bias_rad_s[j] = bias_now[j] + f->bias_motion[j];
        dg.gyro_bias_slope_rad_s2[j] = slope[j];
    }
    dg.bias_n_samples = f->bias.n;
    dg.gyro_max_avg_rad_s = robust ? f->still_t.max_avg : f->still.max_avg;
    dg.is_static = is_static;
    dg.alpha = p.mode == HT_MODE_ROBUST ? (flags & HT_FILTER_FLAG_ACC_REJECTED ? 0.0 : 1.0) : alpha;
    dg.mu = mu;
    put3(f->last_mag, mag);
    f->last_has_mag = s.has_mag;
    dg.dt_s = dt;
    putq(out->q_wxyz, qOut);
    out->flags = flags;
    f->last_out = *out;
}

// Diagnostics that cost trigonometry are computed only when asked for.
static void fill_counters(const ht_filter *f, ht_filter_diag *d)
{
    *d = f->last_diag;
    d->acc_corr_angle_rad = quat_angle(Quaterniond::Identity(), getq(f->dqA));
    d->mag_corr_angle_rad = quat_angle(Quaterniond::Identity(), getq(f->dqM));
    if (f->last_has_mag && f->init_n > 0) {
        const Vector3d up = f->initialized ? v3(f->A_int).normalized() : v3(f->A_sum).normalized();
        const Vector3d m_ref = to_ref(getq(f->q), v3(f->last_mag));
        const double mn = m_ref.norm();
        d->mag_norm_ut = mn;
        d->mag_dip_rad = mn > 0 ? std::asin(max2(-1.0, min2(1.0, -m_ref.dot(up) / mn))) : 0.0;
    }
    d->n_samples = f->c.n_samples;
    d->n_rejected_nonfinite = f->c.n_nonfinite;
    d->n_rejected_range = f->c.n_range;
    d->n_dt_nonpositive = f->c.n_dt_nonpos;
    d->n_gaps = f->c.n_gaps;
    d->n_clock_jumps = f->c.n_jumps;
}

extern "C" {

ht_filter *ht_filter_create(const ht_filter_params *params, ht_filter_err *err, char *msg, size_t msglen)
{
    ht_filter_err e = params ? ht_filter_params_validate(params, msg, msglen) : HT_FILTER_ERR_ARG;
    ht_filter *f = nullptr;
    if (e == HT_FILTER_OK) {
        f = new (std::nothrow) ht_filter;
        if (!f) {
            e = HT_FILTER_ERR_NOMEM;
        } else {
            f->p = *params;
            reset_state(f);
        }
    }
    if (err) {
        *err = e;
    }
    return f;
}

void ht_filter_destroy(ht_filter *f) { delete f; }

void ht_filter_reset(ht_filter *f)
{
    if (f) {
        reset_state(f);
    }
}

ht_filter_err ht_filter_step(ht_filter *f, const ht_filter_sample *s, ht_filter_output *out, ht_filter_diag *diag)
{
    if (!f || !s || !out) {
        return HT_FILTER_ERR_ARG;
    }
    const int bad = classify_sample(f->p, *s);
    if (bad) {
        if (bad == 1) {
            f->c.n_nonfinite++;
        } else {
            f->c.n_range++;
        }
        *out = f->last_out;
        out->flags = (f->last_out.flags & ~(uint32_t)HT_FILTER_FLAG_DT_FAULT) | HT_FILTER_FLAG_SAMPLE_REJECTED;
        if (diag) {
            fill_counters(f, diag);
        }
        return HT_FILTER_REJECTED;
    }
    filter_step(f, *s, out);
    if (diag) {
        fill_counters(f, diag);
    }
    return HT_FILTER_OK;
}

size_t ht_filter_state_size(void) { return sizeof(ht_filter); }

ht_filter_err ht_filter_get_state(const ht_filter *f, void *buf, size_t len)
{
    if (!f || !buf || len != sizeof(ht_filter)) {
        return HT_FILTER_ERR_ARG;
    }
    std::memcpy(buf, f, sizeof *f);
    return HT_FILTER_OK;
}

ht_filter_err ht_filter_set_state(ht_filter *f, const void *buf, size_t len)
{
    if (!f || !buf || len != sizeof(ht_filter)) {
        return HT_FILTER_ERR_ARG;
    }
    ht_filter tmp;
    std::memcpy(&tmp, buf, sizeof tmp);
    if (tmp.magic != kMagic || tmp.size != sizeof tmp || std::memcmp(&tmp.p, &f->p, sizeof tmp.p) != 0) {
        return HT_FILTER_ERR_STATE;
    }
    *f = tmp;
    return HT_FILTER_OK;
}

const ht_filter_params *ht_filter_get_params(const ht_filter *f) { return f ? &f->p : nullptr; }

ht_filter_err ht_filter_ref_to_enu(const ht_filter *f, double r_wxyz[4])
{
    if (!f || !r_wxyz) {
        return HT_FILTER_ERR_ARG;
    }
    putq(r_wxyz, Quaterniond::Identity());
    if (!f->initialized) {
        return HT_FILTER_ERR_STATE;
    }
    const Vector3d up = v3(f->A_int).normalized();
    Vector3d north = v3(f->M_int) - v3(f->M_int).dot(up) * up;
    if (f->init_mag_n == 0 || north.norm() < 1e-9 * (1.0 + v3(f->M_int).norm())) {
        north = Vector3d::UnitY() - up.y() * up; // no field: keep the start frame's heading
        if (north.norm() < 1e-6) {
            north = Vector3d::UnitX() - up.x() * up;
        }
    }
    north.normalize();
    const Vector3d east = north.cross(up);
    Eigen::Matrix3d R; // rows: the ENU axes in reference coordinates -> v_enu = R v_ref
    R.row(0) = east;
    R.row(1) = north;
    R.row(2) = up;
    putq(r_wxyz, Quaterniond(R).normalized());
    return HT_FILTER_OK;
}

} // extern "C"
