/* Filter core through its C API: properties, hostile input, determinism, goldens. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "ht_filter.h"
#include "ht_quat.h"
#include "ht_sim.h"
#include "ht_test_sim.h"

#define qangle ht_qangle

static ht_filter *make(ht_filter_mode mode)
{
    ht_filter_params p;
    ht_filter_params_default(&p, mode);
    ht_filter_err err;
    char msg[200];
    ht_filter *f = ht_filter_create(&p, &err, msg, sizeof msg);
    assert_non_null(f);
    return f;
}

static void test_params_validation(void **st)
{
    (void)st;
    ht_filter_params p;
    ht_filter_params_default(&p, HT_MODE_GMV);
    char msg[200];
    assert_int_equal(ht_filter_params_validate(&p, msg, sizeof msg), HT_FILTER_OK);
    p.gyro_avg_window = 0;
    ht_filter_err err = HT_FILTER_OK;
    assert_null(ht_filter_create(&p, &err, msg, sizeof msg));
    assert_int_equal(err, HT_FILTER_ERR_PARAM);
    assert_non_null(strstr(msg, "gyro_avg_window"));
    ht_filter_params_default(&p, HT_MODE_GMV);
    p.gyro_threshold_rad_s = NAN;
    assert_int_equal(ht_filter_params_validate(&p, msg, sizeof msg), HT_FILTER_ERR_PARAM);
    assert_non_null(strstr(msg, "gyro_threshold_rad_s"));
    ht_filter_params_default(&p, HT_MODE_GMV);
    p.mode = (ht_filter_mode)99;
    assert_int_equal(ht_filter_params_validate(&p, msg, sizeof msg), HT_FILTER_ERR_PARAM);
    ht_filter_mode m;
    assert_int_equal(ht_filter_mode_parse("gmvdmk", &m), 0);
    assert_int_equal(m, HT_MODE_GMVDMK);
    assert_int_equal(ht_filter_mode_parse("kalman", &m), -1);
    assert_int_equal(ht_filter_step(NULL, NULL, NULL, NULL), HT_FILTER_ERR_ARG);
}

/* Constant rate about z for 2 s integrates to 2 rad (gyro mode, no bias yet). */
static void test_constant_rate_integrates(void **st)
{
    (void)st;
    ht_filter *f = make(HT_MODE_GYRO);
    ht_filter_sample s = {0};
    ht_filter_output o;
    s.accel_m_s2[2] = 9.81;
    s.gyro_rad_s[2] = 1.0;
    for (int i = 0; i <= 200; i++) { /* first sample uses nominal dt = 0.01 */
        s.t_us = i * 10000;
        assert_int_equal(ht_filter_step(f, &s, &o, NULL), HT_FILTER_OK);
    }
    /* 201 steps of 0.01 s */
    assert_near(2.0 * atan2(o.q_wxyz[3], o.q_wxyz[0]), 2.01, 1e-9);
    ht_filter_destroy(f);
}

/* Static sensor, bias = b0 + b1 t: beta0/beta1 recovered, no drift. */
static void test_static_bias_recovered_no_drift(void **st)
{
    (void)st;
    ht_filter *f = make(HT_MODE_GYRO);
    const double b0[3] = {0.008, -0.005, 0.003}, b1[3] = {1.0e-4, -5e-5, 2e-5};
    ht_filter_sample s = {0};
    ht_filter_output o;
    ht_filter_diag d;
    unsigned seed = 7;
    for (int i = 0; i < 12000; i++) { /* 120 s at 100 Hz */
        double t = i * 0.01;
        s.t_us = i * 10000;
        for (int j = 0; j < 3; j++) {
            seed = seed * 1103515245u + 12345u;
            double noise = ((double)(seed >> 8) / (double)(1u << 24) - 0.5) * 0.004;
            s.gyro_rad_s[j] = b0[j] + b1[j] * t + noise;
        }
        s.accel_m_s2[2] = 9.81;
        ht_filter_step(f, &s, &o, &d);
    }
    double t_last = 11999 * 0.01;
    for (int j = 0; j < 3; j++) {
        assert_near(d.gyro_bias_slope_rad_s2[j], b1[j], 2e-6);
        assert_near(d.gyro_bias_rad_s[j], b0[j] + b1[j] * t_last, 2e-4);
    }
    assert_true(d.is_static);
    /* uncorrected, the bias would integrate to ~1.5 rad; corrected it stays small */
    const double ident[4] = {1, 0, 0, 0};
    assert_true(qangle(o.q_wxyz, ident) < 0.02);
    ht_filter_destroy(f);
}

/* NaN/Inf/absurd samples are rejected and leave the state untouched. */
static void test_hostile_sample_leaves_state(void **st)
{
    (void)st;
    for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
        ht_filter *a = make((ht_filter_mode)mode), *b = make((ht_filter_mode)mode);
        struct ht_sim_params sp;
        ht_sim_params_default(&sp);
        struct ht_sim sim;
        ht_sim_init(&sim, &sp);
        ht_filter_output oa, ob;
        ht_filter_diag da;
        for (int i = 0; i < 700; i++) {
            struct ht_sim_sample ss;
            ht_sim_next(&sim, &ss);
            ht_filter_sample s;
            ht_test_sim_to_sample(&ss, &s);
            if (i % 50 == 7) {
                ht_filter_sample bad = s;
                bad.gyro_rad_s[i % 3] = (i % 100 == 7) ? NAN : INFINITY;
                assert_int_equal(ht_filter_step(a, &bad, &oa, &da), HT_FILTER_REJECTED);
                assert_true(oa.flags & HT_FILTER_FLAG_SAMPLE_REJECTED);
                bad = s;
                bad.accel_m_s2[0] = 1e9;
                assert_int_equal(ht_filter_step(a, &bad, &oa, &da), HT_FILTER_REJECTED);
                bad = s; /* the magnetometer is range-checked as well (NaN, absurd field) */
                bad.has_mag = 1;
                bad.mag_ut[1] = NAN;
                assert_int_equal(ht_filter_step(a, &bad, &oa, &da), HT_FILTER_REJECTED);
                bad = s;
                bad.has_mag = 1;
                bad.mag_ut[2] = 1e7;
                assert_int_equal(ht_filter_step(a, &bad, &oa, &da), HT_FILTER_REJECTED);
            }
            ht_filter_step(a, &s, &oa, &da);
            ht_filter_step(b, &s, &ob, NULL);
            assert_memory_equal(oa.q_wxyz, ob.q_wxyz, sizeof oa.q_wxyz);
        }
        assert_int_equal(da.n_rejected_nonfinite, 28);
        assert_int_equal(da.n_rejected_range, 28);
        ht_filter_destroy(a);
        ht_filter_destroy(b);
    }
}

/* dt <= 0, gaps and clock jumps are counted and never break the output. */
static void test_time_faults_counted(void **st)
{
    (void)st;
    ht_filter *f = make(HT_MODE_GMV);
    ht_filter_sample s = {0};
    ht_filter_output o;
    ht_filter_diag d;
    s.accel_m_s2[2] = 9.81;
    s.mag_ut[1] = 20;
    s.mag_ut[2] = -40;
    s.has_mag = 1;
    int64_t t = 0;
    for (int i = 0; i < 100; i++) {
        t += 10000;
        s.t_us = t;
        ht_filter_step(f, &s, &o, &d);
    }
    s.t_us = t; /* repeated */
    ht_filter_step(f, &s, &o, &d);
    s.t_us = t - 2000000; /* backwards 2 s */
    ht_filter_step(f, &s, &o, &d);
    t = s.t_us + 500000; /* gap 0.5 s */
    s.t_us = t;
    ht_filter_step(f, &s, &o, &d);
    assert_true(o.flags & HT_FILTER_FLAG_DT_FAULT);
    assert_near(d.dt_s, 0.01, 1e-12); /* the gap is not integrated: the last good dt is */
    t += 3600LL * 1000000; /* jump 1 h */
    s.t_us = t;
    ht_filter_step(f, &s, &o, &d);
    assert_int_equal(d.n_dt_nonpositive, 2);
    assert_int_equal(d.n_gaps, 1);
    assert_int_equal(d.n_clock_jumps, 2);
    assert_near(d.dt_s, 0.01, 1e-12); /* fault: last good dt used */
    ht_filter_destroy(f);
}

/* The reference gravity is the mean of the first ref_init_samples specific forces: its magnitude is
 * what robust's shock gate compares |a| with. Held still at exactly 1 g, with a tight gate (0.2 m/s^2),
 * no sample is a shock; 1 m/s^2 more is. */
static void test_reference_gravity_magnitude(void **st)
{
    (void)st;
    ht_filter_params p;
    ht_filter_params_default(&p, HT_MODE_ROBUST);
    p.acc_reject_m_s2 = 0.2;
    ht_filter_err err;
    char msg[200];
    ht_filter *f = ht_filter_create(&p, &err, msg, sizeof msg);
    assert_non_null(f);
    ht_filter_sample s = {0};
    ht_filter_output o;
    s.accel_m_s2[2] = 9.80665;
    s.mag_ut[1] = 22;
    s.mag_ut[2] = -42;
    s.has_mag = 1;
    for (int i = 0; i < p.ref_init_samples + 50; i++) {
        s.t_us = (int64_t)(i + 1) * 10000;
        assert_int_equal(ht_filter_step(f, &s, &o, NULL), HT_FILTER_OK);
        if (i >= p.ref_init_samples) {
            assert_true(o.flags & HT_FILTER_FLAG_VALID);
            assert_false(o.flags & HT_FILTER_FLAG_ACC_REJECTED);
        }
    }
    s.t_us += 10000;
    s.accel_m_s2[2] = 9.80665 + 1.0;
    ht_filter_step(f, &s, &o, NULL);
    assert_true(o.flags & HT_FILTER_FLAG_ACC_REJECTED);
    ht_filter_destroy(f);
}

/* 10^6 random samples, some hostile: the output is always finite and unit norm. */
static void test_random_never_nan(void **st)
{
    (void)st;
    uint64_t r = 12345;
#define RND() (r = r * 6364136223846793005ull + 1442695040888963407ull, (double)(r >> 11) / 9007199254740992.0)
    for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
        ht_filter *f = make((ht_filter_mode)mode);
        ht_filter_sample s = {0};
        ht_filter_output o;
        int64_t t = 0;
        for (int i = 0; i < 200000; i++) {
            double k = RND();
            t += (int64_t)(k < 0.01 ? -50000 : (k < 0.02 ? 900000 : 1 + RND() * 20000));
            s.t_us = t;
            double scale = RND() < 0.05 ? 1e4 : 5.0;
            for (int j = 0; j < 3; j++) {
                s.gyro_rad_s[j] = (RND() - 0.5) * scale;
                s.accel_m_s2[j] = (RND() - 0.5) * scale * 4;
                s.mag_ut[j] = (RND() - 0.5) * scale * 20;
            }
            if (RND() < 0.01)
                s.accel_m_s2[0] = s.accel_m_s2[1] = s.accel_m_s2[2] = 0; /* degenerate */
            if (RND() < 0.01)
                s.mag_ut[1] = NAN;
            s.has_mag = RND() < 0.9;
            s.has_confidence = RND() < 0.5;
            s.confidence = RND() * 1.4 - 0.2;
            ht_filter_step(f, &s, &o, NULL);
            double n = 0;
            for (int j = 0; j < 4; j++) {
                assert_true(isfinite(o.q_wxyz[j]));
                n += o.q_wxyz[j] * o.q_wxyz[j];
            }
            assert_near(n, 1.0, 1e-9);
        }
        ht_filter_destroy(f);
    }
}

/* A run split in two with the state copied into a fresh filter is bit-identical. */
static void test_split_run_bit_identical(void **st)
{
    (void)st;
    for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
        ht_filter *whole = make((ht_filter_mode)mode), *first = make((ht_filter_mode)mode),
                  *second = make((ht_filter_mode)mode);
        struct ht_sim_params sp;
        ht_sim_params_default(&sp);
        struct ht_sim sim;
        ht_sim_init(&sim, &sp);
        size_t n = ht_filter_state_size();
        void *blob = malloc(n);
        ht_filter_output ow, os;
        for (int i = 0; i < 6000; i++) {
            struct ht_sim_sample ss;
            ht_sim_next(&sim, &ss);
            ht_filter_sample s;
            ht_test_sim_to_sample(&ss, &s);
            if (i == 3000) {
                assert_int_equal(ht_filter_get_state(first, blob, n), HT_FILTER_OK);
                assert_int_equal(ht_filter_set_state(second, blob, n), HT_FILTER_OK);
            }
            ht_filter_step(whole, &s, &ow, NULL);
            ht_filter_step(i < 3000 ? first : second, &s, &os, NULL);
            assert_memory_equal(ow.q_wxyz, os.q_wxyz, sizeof ow.q_wxyz);
        }
        /* a state from another mode is refused */
        ht_filter *other = make((ht_filter_mode)((mode + 1) % HT_MODE_COUNT_));
        assert_int_equal(ht_filter_set_state(other, blob, n), HT_FILTER_ERR_STATE);
        assert_int_equal(ht_filter_set_state(other, blob, n - 1), HT_FILTER_ERR_ARG);
        free(blob);
        ht_filter_destroy(whole);
        ht_filter_destroy(first);
        ht_filter_destroy(second);
        ht_filter_destroy(other);
    }
}

static double run_sim_rmse_deg(ht_filter_mode mode, int disturbance)
{
    ht_filter *f = make(mode);
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.disturbance = disturbance;
    struct ht_sim sim;
    ht_sim_init(&sim, &sp);
    ht_filter_output o;
    double se = 0;
    int n = 0;
    for (int i = 0; i < 12000; i++) {
        struct ht_sim_sample ss;
        ht_sim_next(&sim, &ss);
        ht_filter_sample s;
        ht_test_sim_to_sample(&ss, &s);
        ht_filter_step(f, &s, &o, NULL);
        if (i > 100) {
            double e = qangle(o.q_wxyz, ss.q_true_wxyz) * 57.29577951308232;
            se += e * e;
            n++;
        }
    }
    ht_filter_destroy(f);
    return sqrt(se / n);
}

/* Every mode tracks the simulator's truth in a clean field (the simulator
 * starts at identity, so the start frame is the truth frame); with the
 * magnetic disturbance, robust stays accurate and beats the paper's modes,
 * which follow the disturbed field (a known weakness, seed-followups 7). */
static void test_modes_track_truth(void **st)
{
    (void)st;
    const double clean_bound_deg[HT_MODE_COUNT_] = {4.5, 10, 7.5, 4.5, 1.8}; /* measured x1.5 */
    for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
        double clean = run_sim_rmse_deg((ht_filter_mode)mode, 0);
        double dist = run_sim_rmse_deg((ht_filter_mode)mode, 1);
        print_message("mode %-7s rmse vs truth: clean field %.2f deg, disturbed %.2f deg\n",
                      ht_filter_mode_name((ht_filter_mode)mode), clean, dist);
        assert_true(clean < clean_bound_deg[mode]);
        if (mode == HT_MODE_ROBUST)
            assert_true(dist < 3.0);
        else if (mode != HT_MODE_GYRO)
            assert_true(dist > run_sim_rmse_deg(HT_MODE_ROBUST, 1));
    }
}

/* robust's windows are in seconds (issue 13, item 4): the same script at 60 Hz, 100 Hz, 1 kHz, and
 * 1 kHz with a random two thirds of the samples dropped (irregular dt, 1-10 ms), gives the same
 * stillness periods (each rest detected and left at the same time within 40 ms), the end of the
 * reference averaging at the same time, the same accuracy and the same gyro bias. With sample-counted
 * windows (the paper's 50/25) rests are found 5x sooner at 1 kHz than at 100 Hz and these differ. */
struct rate_run {
    int n_edges;
    double edge_s[64];  /* times the STATIC flag rises or falls */
    double init_end_s;  /* first sample without INITIALIZING */
    double rmse_deg;
    double bias[3];
};

static void run_robust_at(double rate_hz, unsigned keep_one_in, struct rate_run *r)
{
    ht_filter *f = make(HT_MODE_ROBUST);
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.rate_hz = rate_hz;
    struct ht_sim sim;
    ht_sim_init(&sim, &sp);
    memset(r, 0, sizeof *r);
    r->init_end_s = -1;
    ht_filter_output o;
    ht_filter_diag d;
    double se = 0;
    long n = 0;
    int was_static = 0;
    unsigned seed = 99;
    const long total = (long)(60.0 * rate_hz);
    for (long i = 0; i < total; i++) {
        struct ht_sim_sample ss;
        ht_sim_next(&sim, &ss);
        seed = seed * 1103515245u + 12345u;
        if (keep_one_in > 1 && i > 0 && (seed >> 16) % keep_one_in != 0)
            continue;
        ht_filter_sample s;
        ht_test_sim_to_sample(&ss, &s);
        assert_int_equal(ht_filter_step(f, &s, &o, &d), HT_FILTER_OK);
        const double t = (double)ss.t_us * 1e-6;
        if (r->init_end_s < 0 && !(o.flags & HT_FILTER_FLAG_INITIALIZING))
            r->init_end_s = t;
        const int is_static = (o.flags & HT_FILTER_FLAG_STATIC) != 0;
        if (is_static != was_static && r->n_edges < 64)
            r->edge_s[r->n_edges++] = t;
        was_static = is_static;
        if (t > 1.0) {
            const double e = qangle(o.q_wxyz, ss.q_true_wxyz) * 57.29577951308232;
            se += e * e;
            n++;
        }
    }
    r->rmse_deg = sqrt(se / (double)n);
    memcpy(r->bias, d.gyro_bias_rad_s, sizeof r->bias);
    ht_filter_destroy(f);
}

static void test_robust_rate_independent(void **st)
{
    (void)st;
    struct rate_run ref, r;
    run_robust_at(100.0, 1, &ref);
    print_message("robust 100 Hz: %d stillness edges, init end %.3f s, rmse %.3f deg\n", ref.n_edges,
                  ref.init_end_s, ref.rmse_deg);
    assert_true(ref.n_edges >= 8); /* the script has rests: at least 4 found and left */
    const struct {
        double rate_hz;
        unsigned keep_one_in;
    } cases[] = {{60.0, 1}, {1000.0, 1}, {1000.0, 3}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        run_robust_at(cases[c].rate_hz, cases[c].keep_one_in, &r);
        double worst_edge = 0;
        for (int i = 0; i < r.n_edges && i < ref.n_edges; i++)
            worst_edge = fmax(worst_edge, fabs(r.edge_s[i] - ref.edge_s[i]));
        print_message("robust %4.0f Hz (1 in %u kept): %d edges (worst %.3f s off), init end %.3f s, "
                      "rmse %.3f deg, bias diff %.2g rad/s\n",
                      cases[c].rate_hz, cases[c].keep_one_in, r.n_edges, worst_edge, r.init_end_s, r.rmse_deg,
                      fmax(fabs(r.bias[0] - ref.bias[0]), fmax(fabs(r.bias[1] - ref.bias[1]), fabs(r.bias[2] - ref.bias[2]))));
        assert_int_equal(r.n_edges, ref.n_edges);
        assert_true(worst_edge < 0.04);
        assert_true(fabs(r.init_end_s - ref.init_end_s) < 0.03);
        assert_true(fabs(r.rmse_deg - ref.rmse_deg) < 0.25 * ref.rmse_deg + 0.1);
        for (int j = 0; j < 3; j++)
            assert_near(r.bias[j], ref.bias[j], 1.5e-3);
    }
}

/* robust on the simulator with its parameters changed by name (key=value pairs, NULL-terminated);
 * in each phase [t0_s, t1_s) the field (reference frame) is turned about the vertical by rot_deg and scaled
 * by norm_scale (rot_deg alone keeps the norm and dip: a distortion only the heading can tell). Returns the
 * RMS error (deg) from 1 s on; the max error inside [win0_s, win1_s), the error at t_probe_s and the last
 * bias estimate are stored. */
struct field_run {
    double rmse_deg, max_in_deg, at_probe_deg, rms_late_deg;
    double bias[3];
};

struct field_phase {
    double t0_s, t1_s, rot_deg, norm_scale;
};

static void run_robust_phases(const char *const *kv, const struct ht_sim_params *sp, double seconds,
                              const struct field_phase *ph, int n_ph, double win0_s, double win1_s,
                              double t_probe_s, struct field_run *r)
{
    ht_filter_params p;
    ht_filter_params_default(&p, HT_MODE_ROBUST);
    for (; kv && kv[0]; kv += 2)
        assert_int_equal(ht_filter_params_set(&p, kv[0], kv[1], NULL, 0), HT_FILTER_OK);
    ht_filter *f = ht_filter_create(&p, NULL, NULL, 0);
    assert_non_null(f);
    struct ht_sim sim;
    ht_sim_init(&sim, sp);
    memset(r, 0, sizeof *r);
    ht_filter_output o;
    ht_filter_diag d;
    double se = 0, se_late = 0;
    long n = 0, n_late = 0;
    const long total = (long)(seconds * sp->rate_hz);
    for (long i = 0; i < total; i++) {
        struct ht_sim_sample ss;
        ht_sim_next(&sim, &ss);
        ht_filter_sample s;
        ht_test_sim_to_sample(&ss, &s);
        const double t = (double)ss.t_us * 1e-6;
        for (int k = 0; k < n_ph; k++) {
            if (t >= ph[k].t0_s && t < ph[k].t1_s) {
                const double c = cos(ph[k].rot_deg * M_PI / 180), sn = sin(ph[k].rot_deg * M_PI / 180);
                const double *F = sp->field_ut, g = ph[k].norm_scale;
                const double m_ref[3] = {g * (c * F[0] - sn * F[1]), g * (sn * F[0] + c * F[1]), g * F[2]};
                ht_qrotate_inv(ss.q_true_wxyz, m_ref, s.mag_ut);
                break;
            }
        }
        assert_int_equal(ht_filter_step(f, &s, &o, &d), HT_FILTER_OK);
        const double e = qangle(o.q_wxyz, ss.q_true_wxyz) * 57.29577951308232;
        if (t > 1.0) {
            se += e * e;
            n++;
        }
        if (t >= seconds - 20.0) {
            se_late += e * e;
            n_late++;
        }
        if (t >= win0_s && t < win1_s && e > r->max_in_deg)
            r->max_in_deg = e;
        if (fabs(t - t_probe_s) < 0.5 / sp->rate_hz)
            r->at_probe_deg = e;
    }
    r->rmse_deg = sqrt(se / (double)n);
    r->rms_late_deg = sqrt(se_late / (double)n_late);
    memcpy(r->bias, d.gyro_bias_rad_s, sizeof r->bias);
    ht_filter_destroy(f);
}

/* ... with one phase, whose max error is stored */
static void run_robust_field(const char *const *kv, const struct ht_sim_params *sp, double seconds, double rot_deg,
                             double norm_scale, double t0_s, double t1_s, double t_probe_s, struct field_run *r)
{
    const struct field_phase ph = {t0_s, t1_s, rot_deg, norm_scale};
    run_robust_phases(kv, sp, seconds, &ph, 1, t0_s, t1_s, t_probe_s, r);
}

/* The simulator without its disturbance phase, with a constant gyro bias b (rad/s, no drift). */
static void sim_constant_bias(struct ht_sim_params *sp, const double b[3])
{
    ht_sim_params_default(sp);
    sp->disturbance = 0;
    memcpy(sp->gyro_bias_rad_s, b, sizeof sp->gyro_bias_rad_s);
    memset(sp->gyro_bias_drift_rad_s2, 0, sizeof sp->gyro_bias_drift_rad_s2);
}

/* Heading that comes back, bounded while it cannot (issue 13, item 3): for 30 s the field keeps the
 * reference's norm and dip but points 60 deg away. robust's check of the field against the heading the
 * gyro allows rejects it (the error stays a few degrees: gyro drift only), and 10 s after the field
 * is the reference again the heading has converged. Without that check (tolerance pi) the same run
 * follows the distortion. */
static void test_robust_heading_distortion(void **st)
{
    (void)st;
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.disturbance = 0;
    struct field_run on, off;
    run_robust_field(NULL, &sp, 90.0, 60.0, 1.0, 15.0, 45.0, 55.0, &on);
    const char *const no_check[] = {"mag_heading_tol_rad", "3.14159", NULL};
    run_robust_field(no_check, &sp, 90.0, 60.0, 1.0, 15.0, 45.0, 55.0, &off);
    print_message("robust, field turned 60 deg for 30 s: max error inside %.2f deg (no heading check %.2f), "
                  "10 s after %.2f deg (%.2f), rmse %.2f (%.2f)\n",
                  on.max_in_deg, off.max_in_deg, on.at_probe_deg, off.at_probe_deg, on.rmse_deg, off.rmse_deg);
    assert_true(on.max_in_deg < 8.0);
    assert_true(off.max_in_deg > 30.0);
    assert_true(on.at_probe_deg < 3.0);
}

/* Gyro bias found in motion (issue 13, item 3): 6 deg/s about z and 1.7 about x and y, on a sensor
 * whose rests the bias hides. With the in-motion estimate from the heading and the tilt corrections
 * (bias_tilt_tau_s = 100 s; off by default, where it costs on the real data: docs/accuracy.md) every
 * axis is found within 0.01 rad/s and the error stays small; without it (the defaults with
 * bias_motion_tau_s = 0) the heading runs away. */
static void test_robust_motion_bias(void **st)
{
    (void)st;
    const double b[3] = {0.03, -0.03, 0.105};
    struct ht_sim_params sp;
    sim_constant_bias(&sp, b);
    struct field_run on, off;
    const char *const tl[] = {"bias_tilt_tau_s", "100", NULL};
    run_robust_field(tl, &sp, 240.0, 0.0, 1.0, -1.0, -1.0, -1.0, &on);
    const char *const off_kv[] = {"bias_motion_tau_s", "0", NULL};
    run_robust_field(off_kv, &sp, 240.0, 0.0, 1.0, -1.0, -1.0, -1.0, &off);
    print_message("robust, bias (%.3f %.3f %.3f) rad/s: rms error over the last 20 s %.2f deg (no in-motion "
                  "bias %.2f), bias found (%.3f %.3f %.3f)\n",
                  b[0], b[1], b[2], on.rms_late_deg, off.rms_late_deg, on.bias[0], on.bias[1], on.bias[2]);
    assert_true(on.rms_late_deg < 5.0);
    assert_true(off.rms_late_deg > 3.0 * on.rms_late_deg);
    for (int j = 0; j < 3; j++)
        assert_near(on.bias[j], b[j], 0.01);
}

/* A start in a field that is not the one the sensor then lives in (a phone whose first quarter second
 * saw a 15 % stronger field: the Inria recordings), with a gyro bias of 2.9 deg/s about z that no rest
 * reveals. The start's norm rejects the field for the whole run, so without a second reference
 * (mag_new_s = 0) the heading runs away with the bias; with the defaults the field's steady norm and
 * dip become a second reference after mag_new_s and the heading and the bias are held. */
static void test_robust_new_field_norm(void **st)
{
    (void)st;
    const double b[3] = {0.0, 0.0, 0.05};
    struct ht_sim_params sp;
    sim_constant_bias(&sp, b);
    struct field_run on, off;
    run_robust_field(NULL, &sp, 120.0, 0.0, 1.0 / 1.15, 0.3, 1e9, -1.0, &on);
    const char *const off_kv[] = {"mag_new_s", "0", NULL};
    run_robust_field(off_kv, &sp, 120.0, 0.0, 1.0 / 1.15, 0.3, 1e9, -1.0, &off);
    print_message("robust, the start's field 15 %% stronger, bias %.3f rad/s about z: rms error over the last 20 s "
                  "%.2f deg (no second reference %.2f), bias found %.3f\n",
                  b[2], on.rms_late_deg, off.rms_late_deg, on.bias[2]);
    assert_true(on.rms_late_deg < 5.0);
    assert_true(off.rms_late_deg > 30.0);
    assert_near(on.bias[2], b[2], 0.01);
}

/* ... and a steady distorted field far from the heading cannot become that second reference's heading:
 * for 100 s the field has 85 % of the reference's norm and points 55 deg away (FIUMARGDB rec12 at B:
 * 56 deg). Its norm and dip become the second reference after mag_new_s, but the heading it asks for is
 * beyond what the second reference may correct (trust 0 beyond 4 x mag_heading_tol_rad = 46 deg), so it
 * never turns the estimate; 10 s after the true field is back the heading has converged. (With the
 * start's own drift bound, which grows without limit while the field is not trusted, the same run
 * followed the distortion.) A field closer than 46 deg is followed: the bound is what the gyro could
 * have drifted, not a test of the direction. */
static void test_robust_new_field_guard(void **st)
{
    (void)st;
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.disturbance = 0;
    struct field_run r;
    run_robust_field(NULL, &sp, 140.0, 55.0, 0.85, 15.0, 115.0, 125.0, &r);
    print_message("robust, field 85 %% of the norm and turned 55 deg for 100 s: max error inside %.2f deg, "
                  "10 s after %.2f deg\n", r.max_in_deg, r.at_probe_deg);
    assert_true(r.max_in_deg < 8.0);
    assert_true(r.at_probe_deg < 3.0);
}

/* ... and a second reference that replaces another starts with its own drift bound, not the old one's
 * (which grows to its cap while the start's field is back): the field is 80 % of the reference's norm for
 * 30 s (the second reference), the reference again for 60 s, then 65 % of it and turned 35 deg for 60 s
 * (a new candidate, accepted as the replacement after mag_new_s). Within 8 s of its start the heading
 * may move only as far as it does when that field is the first second reference (its candidate's own
 * bound: a few degrees); inheriting the old bound (0.2 rad) pulled it 12.7 deg. */
static void test_robust_second_field_replaced(void **st)
{
    (void)st;
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.disturbance = 0;
    const struct field_phase ph[] = {{15.0, 45.0, 0.0, 0.8}, {105.0, 165.0, 35.0, 0.65}};
    struct field_run two, one;
    run_robust_phases(NULL, &sp, 175.0, ph, 2, 105.0, 113.0, -1.0, &two);
    run_robust_phases(NULL, &sp, 175.0, ph + 1, 1, 105.0, 113.0, -1.0, &one);
    print_message("robust, a second reference replaced by a field turned 35 deg: max error in its first 8 s "
                  "%.2f deg (as the first second reference %.2f)\n", two.max_in_deg, one.max_in_deg);
    assert_true(one.max_in_deg < 5.0);
    assert_true(two.max_in_deg < one.max_in_deg + 0.5);
}

/* ... and before any rest the second reference may turn the heading by any angle (the gyro bias is
 * unknown, so the heading may have drifted any angle; the Inria phones): a bias of 2.9 deg/s about z hides
 * every rest (robust detects rest on the bias-corrected rate), the field is unsteady (its norm
 * alternating between 0.6 and 1.4 times the start's every 0.5 s: neither the start's reference nor a
 * candidate takes it) for 30 s, so the heading drifts 44 deg, then steady at 87 % of the start's norm. Its
 * norm and dip become the second reference after mag_new_s, which must bring the heading back from
 * beyond the 34 deg a rested sensor's second reference fully trusts: with that cap (0.2 rad) the
 * error over the last 20 s was 55.5 deg RMS (1.3 with pi). */
static void test_robust_second_field_before_rest(void **st)
{
    (void)st;
    const double b[3] = {0.0, 0.0, 0.05};
    struct ht_sim_params sp;
    sim_constant_bias(&sp, b);
    struct field_phase ph[61];
    for (int k = 0; k < 60; k++)
        ph[k] = (struct field_phase){0.3 + 0.5 * k, 0.8 + 0.5 * k, 0.0, k % 2 ? 1.4 : 0.6};
    ph[60] = (struct field_phase){30.3, 1e9, 0.0, 1.0 / 1.15};
    struct field_run r;
    run_robust_phases(NULL, &sp, 120.0, ph, 61, 25.0, 30.3, -1.0, &r);
    print_message("robust, no rest, field unsteady for 30 s then steady at 87 %%: max error in the unsteady field's "
                  "last 5 s %.2f deg, rms over the last 20 s %.2f deg\n", r.max_in_deg, r.rms_late_deg);
    assert_true(r.max_in_deg > 40.0); /* the premise: beyond the 34 deg of full trust under the rested cap */
    assert_true(r.rms_late_deg < 5.0);
}

/* Golden outputs: each mode on the simulator's synthetic input reproduces the
 * committed tests/golden/filter_<mode>.csv (every 50th sample, 1e-9 tolerance;
 * the files hold %.17g, which reads back to the same double, so a
 * regeneration on an unchanged build rewrites nothing). HT_REGOLDEN=1
 * rewrites them and prints, per mode, whether it changed and by how much
 * (say why in the commit). */
#define GOLDEN_N 8000
#define GOLDEN_EVERY 50
#define GOLDEN_ROWS (GOLDEN_N / GOLDEN_EVERY)

struct golden_row {
    int i;
    double q[4];
    unsigned flags;
};

/* Reads a golden file (comment lines start with '#'); returns the rows read, -1 if absent. */
static int golden_read(const char *path, struct golden_row *rows, int max)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return -1;
    char line[512];
    int n = 0;
    while (n < max && fgets(line, sizeof line, fp)) {
        if (line[0] == '#' || line[0] == '\n')
            continue;
        struct golden_row *r = &rows[n];
        if (sscanf(line, "%d,%lf,%lf,%lf,%lf,%u", &r->i, &r->q[0], &r->q[1], &r->q[2], &r->q[3], &r->flags) != 6) {
            print_error("%s: row %d does not parse: %s", path, n + 1, line);
            break;
        }
        n++;
    }
    fclose(fp);
    return n;
}

/* Differences between two row sets: max |dq| over components, first row index differing at all. */
static void golden_diff(const struct golden_row *a, int na, const struct golden_row *b, int nb, double *max_abs,
                        int *first_i, int *n_changed)
{
    *max_abs = 0;
    *first_i = -1;
    *n_changed = 0;
    for (int k = 0; k < (na > nb ? na : nb); k++) {
        int changed = k >= na || k >= nb || a[k].i != b[k].i || a[k].flags != b[k].flags;
        for (int j = 0; j < 4 && k < na && k < nb; j++) {
            double d = fabs(a[k].q[j] - b[k].q[j]);
            if (d > *max_abs)
                *max_abs = d;
            changed |= a[k].q[j] != b[k].q[j];
        }
        if (changed) {
            (*n_changed)++;
            if (*first_i < 0)
                *first_i = k < na ? a[k].i : b[k].i;
        }
    }
}

static void test_golden_outputs(void **st)
{
    (void)st;
    const char *src = getenv("HT_SOURCE_DIR");
    assert_non_null(src);
    int regolden = getenv("HT_REGOLDEN") && strcmp(getenv("HT_REGOLDEN"), "1") == 0;
    int failed = 0;
    for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
        const char *mname = ht_filter_mode_name((ht_filter_mode)mode);
        char path[1024];
        snprintf(path, sizeof path, "%s/tests/golden/filter_%s.csv", src, mname);
        static struct golden_row now[GOLDEN_ROWS], old[GOLDEN_ROWS + 1];
        ht_filter *f = make((ht_filter_mode)mode);
        struct ht_sim_params sp;
        ht_sim_params_default(&sp);
        sp.seed = 2024;
        struct ht_sim sim;
        ht_sim_init(&sim, &sp);
        ht_filter_output o;
        int n = 0;
        for (int i = 0; i < GOLDEN_N; i++) {
            struct ht_sim_sample ss;
            ht_sim_next(&sim, &ss);
            ht_filter_sample s;
            ht_test_sim_to_sample(&ss, &s);
            ht_filter_step(f, &s, &o, NULL);
            if (i % GOLDEN_EVERY != 0)
                continue;
            now[n].i = i;
            memcpy(now[n].q, o.q_wxyz, sizeof now[n].q);
            now[n].flags = o.flags;
            n++;
        }
        ht_filter_destroy(f);
        int n_old = golden_read(path, old, GOLDEN_ROWS + 1);
        double max_abs;
        int first_i, n_changed;
        golden_diff(now, n, old, n_old < 0 ? 0 : n_old, &max_abs, &first_i, &n_changed);
        if (regolden) {
            if (n_old < 0)
                print_message("golden %-7s: new file %s\n", mname, path);
            else if (n_changed == 0)
                print_message("golden %-7s: unchanged\n", mname);
            else
                print_message("golden %-7s: CHANGED: %d of %d rows, max |dq| %.3g, first at sample %d\n", mname,
                              n_changed, n, max_abs, first_i);
            if (n_old >= 0 && n_changed == 0)
                continue;
            FILE *fp = fopen(path, "w");
            if (!fp) {
                print_error("cannot write %s\n", path);
                fail();
            }
            fprintf(fp, "# filter mode %s, default parameters, on the simulator (ht_sim defaults, seed 2024, 100 Hz),\n"
                        "# every %dth of %d samples: sample index, q_OUT w,x,y,z (%%.17g: reads back exactly), flags.\n"
                        "# Checked by tests/test_filter_api.c (tolerance 1e-9); HT_REGOLDEN=1 rewrites it.\n",
                    mname, GOLDEN_EVERY, GOLDEN_N);
            for (int k = 0; k < n; k++)
                fprintf(fp, "%d,%.17g,%.17g,%.17g,%.17g,%u\n", now[k].i, now[k].q[0], now[k].q[1], now[k].q[2],
                        now[k].q[3], now[k].flags);
            fclose(fp);
            continue;
        }
        if (n_old < 0) {
            print_error("cannot open %s (run with HT_REGOLDEN=1 to create)\n", path);
            failed++;
            continue;
        }
        int flags_bad = 0, first_bad = -1;
        for (int k = 0; k < n && k < n_old; k++) {
            int bad = now[k].i != old[k].i || now[k].flags != old[k].flags;
            for (int j = 0; j < 4; j++)
                bad |= !(fabs(now[k].q[j] - old[k].q[j]) <= 1e-9);
            flags_bad += now[k].flags != old[k].flags;
            if (bad && first_bad < 0)
                first_bad = now[k].i;
        }
        if (n_old != n || first_bad >= 0) {
            print_error("golden %s: differs from %s: %d of %d rows (file has %d), max |dq| %.3g, first at sample %d, "
                        "%d with other flags (tolerance 1e-9; HT_REGOLDEN=1 rewrites it: say why in the commit)\n",
                        mname, path, n_changed, n, n_old, max_abs, first_bad >= 0 ? first_bad : first_i, flags_bad);
            failed++;
        } else {
            print_message("golden %-7s: %d rows, max |dq| %.3g (%d bit-identical)\n", mname, n, max_abs, n - n_changed);
        }
    }
    assert_int_equal(failed, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_params_validation),
        cmocka_unit_test(test_constant_rate_integrates),
        cmocka_unit_test(test_static_bias_recovered_no_drift),
        cmocka_unit_test(test_hostile_sample_leaves_state),
        cmocka_unit_test(test_time_faults_counted),
        cmocka_unit_test(test_reference_gravity_magnitude),
        cmocka_unit_test(test_random_never_nan),
        cmocka_unit_test(test_split_run_bit_identical),
        cmocka_unit_test(test_modes_track_truth),
        cmocka_unit_test(test_robust_rate_independent),
        cmocka_unit_test(test_robust_heading_distortion),
        cmocka_unit_test(test_robust_motion_bias),
        cmocka_unit_test(test_robust_new_field_norm),
        cmocka_unit_test(test_robust_new_field_guard),
        cmocka_unit_test(test_robust_second_field_replaced),
        cmocka_unit_test(test_robust_second_field_before_rest),
        cmocka_unit_test(test_golden_outputs),
    };
    return cmocka_run_group_tests_name("filter_api", tests, NULL, NULL);
}
