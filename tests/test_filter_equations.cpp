// Each equation of the seed paper against an independent computation
// (rotation matrices, explicit sums, the paper's own matrix form).
#include <cmath>
#include <cstdio>
#include <random>

#include <vector>

#include "bias.hpp"
#include "quat.hpp"
#include "stillness.hpp"
#include "trust.hpp"
extern "C" {
#include "cmocka_wrap.h" // last: cmocka's fail() macro clashes with <ios>
}

using namespace ht;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector4d;

static std::mt19937_64 rng(42);
static double urand(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
static Quaterniond rand_quat()
{
    Quaterniond q(urand(-1, 1), urand(-1, 1), urand(-1, 1), urand(-1, 1));
    q.normalize();
    return q;
}
static Vector3d rand_vec(double s) { return Vector3d(urand(-s, s), urand(-s, s), urand(-s, s)); }

// Rotation matrix of q written out by hand (not Eigen's toRotationMatrix).
static Matrix3d R_of(const Quaterniond &q)
{
    const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
    Matrix3d R;
    R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
    return R;
}
// Rodrigues' formula for a rotation vector.
static Matrix3d rodrigues(const Vector3d &r)
{
    const double th = r.norm();
    if (th < 1e-15) {
        return Matrix3d::Identity();
    }
    const Vector3d k = r / th;
    Matrix3d K;
    K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
    return Matrix3d::Identity() + std::sin(th) * K + (1 - std::cos(th)) * K * K;
}

// Eq. 4: the paper's 4x4 matrix (scalar-last) equals 1/2 q0 (x) omega.
static void test_eq4_matrix_form(void **)
{
    for (int i = 0; i < 1000; i++) {
        const Quaterniond q0 = rand_quat();
        const Vector3d w = rand_vec(5);
        Matrix4d M;
        M << 0, w.z(), -w.y(), w.x(), -w.z(), 0, w.x(), w.y(), w.y(), -w.x(), 0, w.z(), -w.x(), -w.y(), -w.z(), 0;
        const Vector4d qv(q0.x(), q0.y(), q0.z(), q0.w());
        const Vector4d paper = 0.5 * M * qv;
        const Quaterniond ours = q0 * pure(w);
        assert_near(paper[0], 0.5 * ours.x(), 1e-12);
        assert_near(paper[1], 0.5 * ours.y(), 1e-12);
        assert_near(paper[2], 0.5 * ours.z(), 1e-12);
        assert_near(paper[3], 0.5 * ours.w(), 1e-12);
    }
}

// Eq. 5 equals R(q_G) = R(q0) * Rodrigues(omega dt): the body-frame rotation.
static void test_eq5_integration_matches_matrices(void **)
{
    for (int i = 0; i < 1000; i++) {
        const Quaterniond q0 = rand_quat();
        const Vector3d w = rand_vec(10);
        const double dt = urand(1e-4, 0.05);
        const Matrix3d R = R_of(integrate_eq5(q0, w, dt));
        const Matrix3d expect = R_of(q0) * rodrigues(w * dt);
        assert_true((R - expect).cwiseAbs().maxCoeff() < 1e-12);
    }
}

// The per-sample form q0 (x) exp(1/2 omega dt) equals the literal Eq. 5.
static void test_eq5_fast_form_equals_literal(void **)
{
    for (int i = 0; i < 1000; i++) {
        const Quaterniond q0 = rand_quat();
        const Vector3d w = rand_vec(10);
        const double dt = urand(1e-4, 0.05);
        assert_near(std::fabs(integrate_eq5(q0, w, dt).dot(integrate_body_unnormalized(q0, w, dt))), 1.0, 1e-15);
        assert_true((to_sensor(q0, w) - (q0.conjugate() * pure(w) * q0).vec()).norm() < 1e-12);
    }
}

// Eq. 5 over many steps: constant rate integrates to angle = rate * time.
static void test_eq5_constant_rate_angle(void **)
{
    Quaterniond q = Quaterniond::Identity();
    const Vector3d axis = Vector3d(1, 2, -0.5).normalized();
    const double rate = 0.7, dt = 0.001;
    for (int i = 0; i < 2000; i++) {
        q = integrate_eq5(q, rate * axis, dt);
    }
    const Vector3d r = rotvec(q);
    assert_near(r.norm(), 1.4, 1e-9);
    assert_true((r.normalized() - axis).norm() < 1e-9);
}

// Eq. 6/7: q* v q is R(q)^T v, i.e. a reference vector seen in the sensor frame.
static void test_eq7_rotation_into_sensor(void **)
{
    for (int i = 0; i < 1000; i++) {
        const Quaterniond q = rand_quat();
        const Vector3d v = rand_vec(10);
        assert_true((to_sensor(q, v) - R_of(q).transpose() * v).norm() < 1e-12);
        assert_true((to_ref(q, v) - R_of(q) * v).norm() < 1e-12);
    }
}

// Eqs. 8-11 (and 13-16, the same code): q_G (x) dq predicts exactly the
// measured direction; the other sign convention (q_G (x) dq*) doubles the
// error, which is why we chose this one.
static void test_eq8_11_correction_reduces_angle(void **)
{
    for (int i = 0; i < 2000; i++) {
        const Quaterniond qG = rand_quat();
        const Vector3d A_int = rand_vec(10);
        const Vector3d a0 = rand_vec(10);
        const Vector3d a_pred = to_sensor(qG, A_int);
        const double before = vec_angle(a0, a_pred);
        const Quaterniond dq = vector_alignment(a0, a_pred);
        // Eq. 9, 10 by hand, then normalised (Eq. 8)
        const Vector3d c = a0.cross(a_pred);
        const double w = a0.norm() * a_pred.norm() + a0.dot(a_pred);
        Quaterniond h(w, c.x(), c.y(), c.z());
        h.normalize();
        if (before < 3.1) {
            assert_near(std::fabs(h.dot(dq)), 1.0, 1e-12);
        }
        const Quaterniond qGA = qG * dq; // Eq. 11
        const double after = vec_angle(a0, to_sensor(qGA, A_int));
        assert_true(after < 1e-7);
        const double wrong = vec_angle(a0, to_sensor(qG * dq.conjugate(), A_int));
        if (before > 1e-3 && before < 1.5) {
            assert_true(wrong > 1.5 * before);
        }
    }
}

// Eqs. 8-10 degenerate inputs: zero and antiparallel vectors.
static void test_eq8_degenerate(void **)
{
    Quaterniond q = vector_alignment(Vector3d(0, 0, 0), Vector3d(1, 0, 0));
    assert_near(q.w(), 1.0, 0);
    q = vector_alignment(Vector3d(0, 0, 2), Vector3d(0, 0, -3));
    assert_near(q.norm(), 1.0, 1e-15);
    assert_true((q * pure(Vector3d(0, 0, 1)) * q.conjugate()).vec().isApprox(Vector3d(0, 0, -1), 1e-12));
}

// Eq. 17-18 against an independent construction q0 (x) (q0* q1)^h.
static void test_eq17_slerp(void **)
{
    for (int i = 0; i < 2000; i++) {
        const Quaterniond q0 = rand_quat();
        Quaterniond q1 = rand_quat();
        const double h = urand(0, 1);
        Quaterniond d = q0.conjugate() * q1;
        if (d.w() < 0) {
            d.coeffs() *= -1; // shortest path
        }
        const Vector3d r = rotvec(d);
        const Quaterniond expect = q0 * exp_pure(0.5 * h * r);
        const Quaterniond got = slerp(q0, q1, h);
        assert_near(std::fabs(got.dot(expect)), 1.0, 1e-12);
        // the arc angle is divided linearly
        assert_near(quat_angle(q0, got), h * quat_angle(q0, q1), 1e-9);
    }
    // left invariance, which the gmv mode uses: SLERP(g a, g b, t) = g SLERP(a, b, t)
    for (int i = 0; i < 1000; i++) {
        const Quaterniond g = rand_quat(), a = rand_quat(), b = a * exp_pure(rand_vec(0.3));
        const double t = urand(0, 1);
        assert_near(std::fabs(slerp(g * a, g * b, t).dot(g * slerp(a, b, t))), 1.0, 1e-12);
    }
    // endpoints and a tiny arc (small-angle branch)
    const Quaterniond a = rand_quat();
    const Quaterniond b = a * exp_pure(Vector3d(1e-5, 0, 0));
    assert_near(std::fabs(slerp(a, b, 0.0).dot(a)), 1.0, 1e-15);
    assert_near(std::fabs(slerp(a, b, 1.0).dot(b)), 1.0, 1e-15);
    assert_near(quat_angle(a, slerp(a, b, 0.25)), 0.25 * 2e-5, 1e-12);
    // q1 and -q1 are the same rotation: same result
    Quaterniond nb = b;
    nb.coeffs() *= -1;
    assert_near(std::fabs(slerp(a, nb, 0.5).dot(slerp(a, b, 0.5))), 1.0, 1e-15);
}

// The SLERP weights sin(tW)/sin(W): the series form (arcs up to acos(15/16))
// and the acos/sincos form, against long double trigonometry, from identical
// quaternions up to opposite ones, and continuous where the two forms meet.
static void test_eq17_slerp_weights_exact(void **)
{
    double worst_series = 0.0, worst_all = 0.0;
    for (int i = 0; i < 200000; i++) {
        long double W;
        switch (i % 4) {
        case 0: W = urand(0, 1e-6); break;                       // (nearly) identical
        case 1: W = urand(0, std::acos(kSlerpSeriesMinDot)); break; // the series range
        case 2: W = std::acos(kSlerpSeriesMinDot) * urand(0.999, 1.001); break; // the seam
        default: W = urand(0, M_PI / 2); break;                   // every shortest-path arc
        }
        const double h = urand(0, 1);
        const double d = (double)cosl(W);
        const long double Wd = acosl((long double)d); // the arc d really encodes
        const long double s = sinl(Wd);
        const long double e1 = s > 0 ? sinl(h * Wd) / s : (long double)h;
        const long double e0 = s > 0 ? sinl((1.0L - h) * Wd) / s : 1.0L - (long double)h;
        // slerp() of two unit quaternions with this dot product, weights read back
        const Quaterniond a(1, 0, 0, 0), b(d, std::sqrt(std::fmax(0.0, 1.0 - d * d)), 0, 0);
        const Quaterniond r = slerp_unnormalized(a, b, h);
        const double k1 = b.x() > 0 ? r.x() / b.x() : h, k0 = r.w() - k1 * d;
        if (d >= kSlerpSeriesMinDot) {
            double s0, s1;
            slerp_weights_series(d, h, &s0, &s1);
            worst_series = std::fmax(worst_series, (double)fabsl(s1 - e1));
            worst_series = std::fmax(worst_series, (double)fabsl(s0 - e0));
        }
        if (b.x() > 1e-3) { // reading k back divides by sin W
            worst_all = std::fmax(worst_all, (double)fabsl(k1 - e1));
            worst_all = std::fmax(worst_all, (double)fabsl(k0 - e0));
        }
        assert_near(r.norm(), 1.0, 1e-15); // b is unit to rounding itself
    }
    printf("slerp weights: worst error series %.3g, all forms %.3g\n", worst_series, worst_all);
    assert_true(worst_series < 6e-16); // a few units in the last place (measured 4.2e-16)
    assert_true(worst_all < 1e-15);    // (measured 5.6e-16: the acos/sincos form is no better)
    // t = 0 and t = 1 give exactly 1 and 0 (no series residue)
    double k0, k1;
    slerp_weights_series(0.97, 0.0, &k0, &k1);
    assert_near(k0, 1.0, 2e-16);
    assert_near(k1, 0.0, 0.0);
}

// Eqs. 1-3 against the two-pass textbook formulas.
static void test_eq1_3_regression_matches_two_pass(void **)
{
    BiasRegression br;
    br.init(0.0, 0.0, true, 1e9);
    const int n = 5000;
    std::vector<double> ts(n), bs(n);
    for (int i = 0; i < n; i++) {
        ts[i] = 1000.0 + 0.01 * i + (i > 2500 ? 30.0 : 0.0); // two static periods
        bs[i] = 0.02 - 3e-4 * ts[i] + urand(-0.003, 0.003);
        const double b[3] = {bs[i], -bs[i], 2 * bs[i]};
        br.add(ts[i], b);
    }
    double tm = 0, bm = 0;
    for (int i = 0; i < n; i++) {
        tm += ts[i] / n;
        bm += bs[i] / n;
    }
    double stb = 0, stt = 0;
    for (int i = 0; i < n; i++) {
        stb += (ts[i] - tm) * (bs[i] - bm);
        stt += (ts[i] - tm) * (ts[i] - tm);
    }
    const double beta1 = stb / stt, beta0 = bm - beta1 * tm;
    double s[3], pred[3];
    br.slope(s);
    assert_near(s[0], beta1, 1e-12);
    assert_near(s[1], -beta1, 1e-12);
    assert_near(s[2], 2 * beta1, 1e-12);
    br.predict(ts[n - 1], pred);
    assert_near(pred[0], beta0 + beta1 * ts[n - 1], 1e-12);
}

// Forgetting: equals an explicitly weighted regression with w_i = exp(-(t_n - t_i)/tau).
static void test_bias_forgetting_is_weighted_regression(void **)
{
    const double tau = 5.0;
    BiasRegression br;
    br.init(tau, 0.0, true, 1e9);
    const int n = 3000;
    std::vector<double> ts(n), bs(n);
    for (int i = 0; i < n; i++) {
        ts[i] = 0.01 * i;
        bs[i] = std::sin(0.1 * ts[i]) + urand(-0.01, 0.01);
        const double b[3] = {bs[i], 0, 0};
        br.add(ts[i], b);
    }
    double W = 0, tm = 0, bm = 0;
    for (int i = 0; i < n; i++) {
        const double w = std::exp(-(ts[n - 1] - ts[i]) / tau);
        W += w;
        tm += w * ts[i];
        bm += w * bs[i];
    }
    tm /= W;
    bm /= W;
    double stb = 0, stt = 0;
    for (int i = 0; i < n; i++) {
        const double w = std::exp(-(ts[n - 1] - ts[i]) / tau);
        stb += w * (ts[i] - tm) * (bs[i] - bm);
        stt += w * (ts[i] - tm) * (ts[i] - tm);
    }
    double s[3];
    br.slope(s);
    assert_near(s[0], stb / stt, 1e-9);
    double pred[3];
    br.predict(ts[n - 1], pred);
    assert_near(pred[0], bm + stb / stt * (ts[n - 1] - tm), 1e-9);
}

// Long runs: 10 h of static samples at 100 Hz keep the slope exact.
static void test_bias_long_run_stable(void **)
{
    BiasRegression br;
    br.init(0.0, 0.0, true, 1e9);
    for (long i = 0; i < 3600L * 100 * 10; i += 1) {
        const double t = 1e5 + 0.01 * (double)i;
        const double b[3] = {0.01 + 1e-6 * (t - 1e5), 0, 0};
        br.add(t, b);
    }
    double s[3];
    br.slope(s);
    assert_near(s[0], 1e-6, 1e-13);
}

// Extrapolation rules: slope only after the span, hold vs extrapolate, cap.
static void test_bias_extrapolation_rules(void **)
{
    BiasRegression br;
    br.init(0.0, 2.0, true, 10.0);
    for (int i = 0; i < 100; i++) { // 1 s of samples: rms span 0.29 s < 2 s
        const double b[3] = {0.01 + 0.001 * (0.01 * i), 0, 0};
        br.add(0.01 * i, b);
    }
    double s[3], p[3];
    br.slope(s);
    assert_near(s[0], 0.0, 0); // not yet trusted
    for (int i = 100; i < 1000; i++) { // 10 s: span 2.9 s
        const double b[3] = {0.01 + 0.001 * (0.01 * i), 0, 0};
        br.add(0.01 * i, b);
    }
    br.slope(s);
    assert_near(s[0], 0.001, 1e-9);
    br.predict(9.99 + 5.0, p);
    assert_near(p[0], 0.01 + 0.001 * 14.99, 1e-9);
    br.predict(9.99 + 100.0, p); // capped at 10 s past the last static sample
    assert_near(p[0], 0.01 + 0.001 * 19.99, 1e-9);
    br.extrapolate = false;
    br.predict(9.99 + 5.0, p);
    assert_near(p[0], 0.01 + 0.001 * 9.99, 1e-9);
}

// Stillness: gyroMaxAvg is the max |mean| of the last W samples; static after N below.
static void test_stillness_window_and_count(void **)
{
    Stillness st;
    st.init(50, 25, 0.02);
    const double moving[3] = {0.5, 0, 0};
    for (int i = 0; i < 60; i++) {
        st.push(moving);
    }
    assert_false(st.is_static);
    const double still[3] = {0.001, -0.002, 0.0};
    int first_static = -1;
    for (int i = 0; i < 200; i++) {
        st.push(still);
        // by hand: mean over the last 50 = (k*0.5 + (50-k)*0.001)/50 for k moving samples left
        if (i < 49) {
            const int k = 50 - (i + 1);
            assert_near(st.max_avg, (k * 0.5 + (50 - k) * 0.001) / 50.0, 1e-12);
        }
        if (st.is_static && first_static < 0) {
            first_static = i;
        }
    }
    // mean drops below 0.02 once k*0.5/50 < ~0.019 -> k <= 1 -> i = 48; then 25 more
    assert_int_equal(first_static, 48 + 24);
}

// alpha and mu recursions against hand-computed sequences (seed-followups 2-3).
static void test_alpha_mu_recursions(void **)
{
    AlphaSeed as{};
    assert_near(as.update(1.0), 1.0, 1e-15);
    assert_near(as.update(0.4), 0.49, 1e-15);                 // ((1+0.4)/2)^2
    assert_near(as.update(0.1), 0.25, 1e-15);                 // (1.5/3)^2
    AlphaGamma ag{};
    assert_near(ag.update(1.0), 0.5, 1e-15);                  // alpha_0 = 0 < 0.01 -> 0.5
    assert_near(ag.update(1.0), 0.25, 1e-15);                 // 0.25*1 + 0.75*0
    assert_near(ag.update(1.0), 0.4375, 1e-15);               // 0.25 + 0.75*0.25
    AlphaAccel aa{};
    const Vector3d g(0, 0, 1);
    assert_near(aa.update(g), 1.0, 1e-15); // no lag yet: s = 1, 0.5 + 0.5
    for (int i = 0; i < 5; i++) {
        aa.update(g);
    }
    assert_near(aa.alpha, 1.0, 1e-15);
    // a 0.3 g step: after smoothing, abar jumps by 0.1, 0.2, 0.3 over 3 samples
    aa.update(Vector3d(0.3, 0, 1)); // d = 0.1 -> s = 0.8 -> 0.5*0.64 + 0.5
    assert_near(aa.alpha, 0.82, 1e-12);
    MuGmvd mg{};
    const Vector3d m(1, 0, 0);
    assert_near(mg.update(m, m), 0.0, 1e-15);
    assert_near(mg.update(m, m), 0.25, 1e-15);
    assert_near(mg.update(m, Vector3d(0, 1, 0)), 0.4375, 1e-15); // uses mu' of the previous step
    assert_near(mg.update(m, m), 0.25 * 0 + 0.75 * 0.4375, 1e-15); // previous gamma = pi/2 > 1 -> mu' = 0
    MuK mk{};
    // aligned field, alpha = 1: mu_m = 1, gate = 1
    assert_near(mk.update(m, m, 1.0), 1.0, 1e-12);
    // alpha mean over 8 drops below 0.75 -> mu_K = 0
    for (int i = 0; i < 8; i++) {
        mk.update(m, m, 0.5);
    }
    assert_near(mk.update(m, m, 0.5), 0.0, 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eq4_matrix_form),
        cmocka_unit_test(test_eq5_integration_matches_matrices),
        cmocka_unit_test(test_eq5_fast_form_equals_literal),
        cmocka_unit_test(test_eq5_constant_rate_angle),
        cmocka_unit_test(test_eq7_rotation_into_sensor),
        cmocka_unit_test(test_eq8_11_correction_reduces_angle),
        cmocka_unit_test(test_eq8_degenerate),
        cmocka_unit_test(test_eq17_slerp),
        cmocka_unit_test(test_eq17_slerp_weights_exact),
        cmocka_unit_test(test_eq1_3_regression_matches_two_pass),
        cmocka_unit_test(test_bias_forgetting_is_weighted_regression),
        cmocka_unit_test(test_bias_long_run_stable),
        cmocka_unit_test(test_bias_extrapolation_rules),
        cmocka_unit_test(test_stillness_window_and_count),
        cmocka_unit_test(test_alpha_mu_recursions),
    };
    return cmocka_run_group_tests_name("filter_equations", tests, nullptr, nullptr);
}
