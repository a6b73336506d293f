// Quaternion helpers for the filter core. Hamilton product, Eigen's
// Quaterniond (constructor order w,x,y,z; memory order x,y,z,w).
// q maps sensor vectors into the reference frame: v_ref = q v q*.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#define HT_INLINE inline __attribute__((always_inline))

namespace ht {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// max/min of finite values (std::fmax's NaN rules cost a libm call at -O2/-O3).
HT_INLINE double max2(double a, double b) { return a > b ? a : b; }
HT_INLINE double min2(double a, double b) { return a < b ? a : b; }

inline Quaterniond pure(const Vector3d &v) { return Quaterniond(0.0, v.x(), v.y(), v.z()); }

// Reference-frame vector seen in the sensor frame: w = q* (x) v (x) q (paper Eq. 6).
// (Eigen's optimised vector rotation; equal to the triple product, see tests.)
// Rotate v by the unit quaternion (w, r): v + 2w (r x v) + 2 r x (r x v).
HT_INLINE Vector3d rotate(double w, const Vector3d &r, const Vector3d &v)
{
    const Vector3d t = 2.0 * r.cross(v);
    return v + w * t + r.cross(t);
}

HT_INLINE Vector3d to_sensor(const Quaterniond &q, const Vector3d &v_ref)
{
    return rotate(q.w(), -q.vec(), v_ref);
}

// Sensor-frame vector in the reference frame: q (x) v (x) q*.
HT_INLINE Vector3d to_ref(const Quaterniond &q, const Vector3d &v_sensor)
{
    return rotate(q.w(), q.vec(), v_sensor);
}

// exp of the pure quaternion [0, v]: [cos|v|, sin|v| v/|v|] (a rotation by 2|v|).
// Second-order Taylor terms below 1e-8 keep it exact near zero.
// Below |v| = 0.02 (a rotation of 0.04 rad per sample, e.g. 11 rad/s at
// 285 Hz) the Taylor series, truncated where the next term is < 1e-19, are
// exact in double precision and spare the sin/cos.
inline Quaterniond exp_pure(const Vector3d &v)
{
    const double n2 = v.squaredNorm();
    if (n2 < 4e-4) {
        const double s = 1.0 - n2 / 6.0 * (1.0 - n2 / 20.0 * (1.0 - n2 / 42.0));                 // sin(n)/n
        const double c = 1.0 - n2 / 2.0 * (1.0 - n2 / 12.0 * (1.0 - n2 / 30.0 * (1.0 - n2 / 56.0))); // cos(n)
        return Quaterniond(c, s * v.x(), s * v.y(), s * v.z());
    }
    const double n = std::sqrt(n2);
    const double s = std::sin(n) / n;
    return Quaterniond(std::cos(n), s * v.x(), s * v.y(), s * v.z());
}

// Rotation vector (axis * angle, rad) of a unit quaternion, shortest way.
inline Vector3d rotvec(const Quaterniond &q_in)
{
    Quaterniond q = q_in.w() < 0 ? Quaterniond(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
    const double vn = q.vec().norm();
    if (vn < 1e-12) {
        return 2.0 * q.vec();
    }
    return (2.0 * std::atan2(vn, q.w()) / vn) * q.vec();
}

// Angle between two vectors, rad, in [0, pi]; 0 if either is zero.
inline double vec_angle(const Vector3d &a, const Vector3d &b)
{
    const double c = a.cross(b).norm();
    const double d = a.dot(b);
    if (c == 0.0 && d == 0.0) {
        return 0.0;
    }
    return std::atan2(c, d);
}

// Angle of the rotation between two unit quaternions, rad, sign-invariant.
// atan2 form: accurate for tiny angles, where acos(|a.b|) is not.
inline double quat_angle(const Quaterniond &a, const Quaterniond &b)
{
    const Quaterniond d = a.conjugate() * b;
    return 2.0 * std::atan2(d.vec().norm(), std::fabs(d.w()));
}

HT_INLINE Quaterniond normalized_or_identity(const Quaterniond &q)
{
    const double n = q.norm();
    if (!(n > 1e-300) || !std::isfinite(n)) {
        return Quaterniond::Identity();
    }
    const double k = 1.0 / n;
    return Quaterniond(q.w() * k, q.x() * k, q.y() * k, q.z() * k);
}

// Paper Eqs. 8-10 (and 13-15): dq = normalize([u x v, |u||v| + u.v]).
// This quaternion rotates u onto v (dq u dq* is parallel to v). With
// u = measured, v = predicted, q (x) dq then predicts the measurement
// (proved in tests/test_filter_equations.c). Opposite vectors get a
// rotation by pi about an axis perpendicular to u; a zero vector gives identity.
HT_INLINE Quaterniond vector_alignment(const Vector3d &u, const Vector3d &v)
{
    const double uu = u.squaredNorm(), vv = v.squaredNorm();
    if (!(uu > 0.0) || !(vv > 0.0)) {
        return Quaterniond::Identity();
    }
    const double nn = std::sqrt(uu * vv); // |u||v|
    const Vector3d c = u.cross(v);
    const double w = nn + u.dot(v);
    if (!(w > 1e-12 * nn)) {
        // antiparallel: any axis perpendicular to u
        Vector3d axis = u.cross(Vector3d::UnitX());
        if (axis.squaredNorm() < 1e-12 * uu) {
            axis = u.cross(Vector3d::UnitY());
        }
        axis.normalize();
        return Quaterniond(0.0, axis.x(), axis.y(), axis.z());
    }
    // |(w, c)|^2 = |u x v|^2 + w^2 = 2 |u||v| w: the norm without another square root of sums
    const double k = 1.0 / std::sqrt(2.0 * nn * w);
    return Quaterniond(w * k, c.x() * k, c.y() * k, c.z() * k);
}

// The SLERP weights sin(t W) / sin(W) for t = h and t = 1 - h from d = cos W
// alone, by the series in (d - 1) of D. Eberly, "A fast and accurate algorithm
// for computing SLERP" (J. Graphics, GPU & Game Tools 15(3), 2011):
//   sin(t W) / sin(W) = sum_i b_i(t) (d - 1)^i,  b_0 = t,  b_i = b_{i-1} (t^2 - i^2) / (i (2i + 1)).
// |b_i(t)| <= t 2^-i, so for 1 - d <= 1/16 (W <= 0.355 rad: a relative rotation
// of up to 41 deg) the terms after i = 11 sum below t 2^-60: exact in double
// (tests/test_filter_equations.cpp checks it against long double trigonometry).
// No trigonometry, no division, no branch between small and large arcs.
constexpr int kSlerpSeriesTerms = 11;
constexpr double kSlerpSeriesMinDot = 15.0 / 16.0;

HT_INLINE void slerp_weights_series(double d, double h, double *k0, double *k1)
{
    const double y = d - 1.0;
    const double t0 = 1.0 - h, t1 = h;
    const double t0s = t0 * t0, t1s = t1 * t1;
    double b0 = t0, b1 = t1, s0 = t0, s1 = t1, yp = 1.0;
    for (int i = 1; i <= kSlerpSeriesTerms; i++) {
        const double u = 1.0 / (i * (2.0 * i + 1.0)), v = i / (2.0 * i + 1.0); // constants once unrolled
        yp *= y;
        b0 *= u * t0s - v;
        b1 *= u * t1s - v;
        s0 += b0 * yp;
        s1 += b1 * yp;
    }
    *k0 = s0;
    *k1 = s1;
}

// Paper Eq. 17-18: SLERP(q0, q1, h), h in [0,1] (0 gives q0, 1 gives q1).
// Shortest path (q1 negated when q0.q1 < 0). Arcs up to 41 deg (all but the
// largest corrections) take the series weights above; larger ones acos and sincos.
// This form leaves the result unit only to rounding (|r| - 1 ~ 1e-16); slerp() below normalizes it.
HT_INLINE Quaterniond slerp_unnormalized(const Quaterniond &q0, const Quaterniond &q1_in, double h)
{
    if (h <= 0.0) {
        return q0;
    }
    double d = q0.dot(q1_in);
    Quaterniond q1 = q1_in;
    if (d < 0.0) {
        d = -d;
        q1 = Quaterniond(-q1_in.w(), -q1_in.x(), -q1_in.y(), -q1_in.z());
    }
    if (h >= 1.0) {
        return q1;
    }
    double k0, k1;
    if (d >= kSlerpSeriesMinDot) { // also d slightly above 1 from rounding: then k = t to rounding
        slerp_weights_series(d, h, &k0, &k1);
    } else {
        // sin((1-h) W) = sin W cos(hW) - cos W sin(hW): one sincos instead of two sines
        const double omega = std::acos(d);
        const double inv_s = 1.0 / std::sqrt(1.0 - d * d); // 1/sin(Omega); d < 15/16 here
        const double sh = std::sin(h * omega), ch = std::cos(h * omega);
        k1 = sh * inv_s;
        k0 = ch - d * k1;
    }
    return Quaterniond(k0 * q0.w() + k1 * q1.w(), k0 * q0.x() + k1 * q1.x(), k0 * q0.y() + k1 * q1.y(),
                       k0 * q0.z() + k1 * q1.z());
}

HT_INLINE Quaterniond slerp(const Quaterniond &q0, const Quaterniond &q1, double h)
{
    return normalized_or_identity(slerp_unnormalized(q0, q1, h));
}

// Paper Eqs. 4-5: qdot = 1/2 q0 (x) omega; q_G = exp(dt qdot (x) q0*) (x) q0.
// (Equal to the body-rate update q0 (x) exp(1/2 omega dt).)
inline Quaterniond integrate_eq5(const Quaterniond &q0, const Vector3d &omega_rad_s, double dt_s)
{
    Quaterniond qdot = q0 * pure(omega_rad_s);
    qdot.coeffs() *= 0.5;                                   // Eq. 4
    Quaterniond w = qdot * q0.conjugate();                  // pure: 1/2 q0 omega q0*
    const Vector3d v = dt_s * w.vec();
    return normalized_or_identity(exp_pure(v) * q0);        // Eq. 5
}

// The same update in one product: q0 (x) exp(1/2 omega dt) (equal to Eq. 5
// because exp(q0 v q0*) = q0 exp(v) q0*; tests/test_filter_equations.cpp
// checks the two agree to 1e-15). Used per sample: a third of the products.
// Not normalized: the product of two unit quaternions is unit to rounding
// (|q| - 1 ~ 1e-16), and the filter normalizes q_OUT once per step.
HT_INLINE Quaterniond integrate_body_unnormalized(const Quaterniond &q0, const Vector3d &omega_rad_s, double dt_s)
{
    return q0 * exp_pure((0.5 * dt_s) * omega_rad_s);
}

} // namespace ht
