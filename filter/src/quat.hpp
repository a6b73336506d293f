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

// sin(x) for |x| <= 0.05 by its series (next term < 1e-22).
inline double sin_small(double x)
{
    const double x2 = x * x;
    return x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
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

inline Quaterniond normalized_or_identity(const Quaterniond &q)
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

// Paper Eq. 17-18: SLERP(q0, q1, h), h in [0,1] (0 gives q0, 1 gives q1).
// Shortest path (q1 negated when q0.q1 < 0) and normalized linear
// interpolation when the arc is too small for sin(Omega) to be trusted.
HT_INLINE Quaterniond slerp(const Quaterniond &q0, const Quaterniond &q1_in, double h)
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
    // the arc from the chord: |q1 - q0| = 2 sin(Omega/2), accurate for small arcs (where acos is not)
    const double cw = q1.w() - q0.w(), cx = q1.x() - q0.x(), cy = q1.y() - q0.y(), cz = q1.z() - q0.z();
    const double chord2 = cw * cw + cx * cx + cy * cy + cz * cz;
    if (chord2 < 1e-24) { // identical to double precision
        k0 = 1.0 - h;
        k1 = h;
    } else if (chord2 < 6.25e-4) { // Omega < 0.05 rad: series for asin and sin (exact in double)
        const double x = 0.5 * std::sqrt(chord2), x2 = x * x;
        const double omega = 2.0 * x * (1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * 35.0 / 1152.0))));
        const double inv_s = 1.0 / sin_small(omega);
        k0 = sin_small((1.0 - h) * omega) * inv_s;
        k1 = sin_small(h * omega) * inv_s;
    } else {
        // sin((1-h) W) = sin W cos(hW) - cos W sin(hW): one sincos instead of two sines
        const double omega = std::acos(d);
        const double inv_s = 1.0 / std::sqrt(1.0 - d * d); // 1/sin(Omega); d < 1 here
        const double sh = std::sin(h * omega), ch = std::cos(h * omega);
        k1 = sh * inv_s;
        k0 = ch - d * k1;
    }
    Quaterniond r(k0 * q0.w() + k1 * q1.w(), k0 * q0.x() + k1 * q1.x(), k0 * q0.y() + k1 * q1.y(),
                  k0 * q0.z() + k1 * q1.z());
    return normalized_or_identity(r);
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
inline Quaterniond integrate_body(const Quaterniond &q0, const Vector3d &omega_rad_s, double dt_s)
{
    return normalized_or_identity(q0 * exp_pure((0.5 * dt_s) * omega_rad_s));
}

} // namespace ht
