// alpha (accelerometer trust / stillness) and mu (magnetometer trust) of the
// seed paper's follow-ups, as reconstructed from the authors' code
// (docs: ../shared/docs/seed-followups.md, sections 2 and 3).
#pragma once

#include "quat.hpp"

namespace ht {

// Trailing mean of the last N 3-vectors (N <= 8).
template <int N> struct TrailingMean3 {
    double buf[N][3];
    int head;
    int count;
    void push(const double v[3])
    {
        for (int j = 0; j < 3; j++) {
            buf[head][j] = v[j];
        }
        if (++head == N) {
            head = 0;
        }
        if (count < N) {
            count++;
        }
    }
    Vector3d mean() const
    {
        Vector3d m(0, 0, 0);
        for (int i = 0; i < count; i++) {
            m += Vector3d(buf[i][0], buf[i][1], buf[i][2]);
        }
        return count ? Vector3d(m / count) : m;
    }
};

template <int N> struct TrailingMean1 {
    double buf[N];
    int head;
    int count;
    void push(double v)
    {
        buf[head] = v;
        if (++head == N) {
            head = 0;
        }
        if (count < N) {
            count++;
        }
    }
    double mean() const
    {
        double m = 0;
        for (int i = 0; i < count; i++) {
            m += buf[i];
        }
        return count ? m / count : 0.0;
    }
};

// Seed era (2.2): alpha = (mean of the last 3 confidence values)^2.
struct AlphaSeed {
    TrailingMean1<3> s;
    double update(double confidence)
    {
        s.push(confidence);
        const double m = s.mean();
        return m * m;
    }
};

// GMV-D (2.3): gamma memory filter on the squared previous confidence,
// alpha_k = 0.25 S_{k-1}^2 + 0.75 alpha_{k-1}; alpha < 0.01 -> 0.5 (the
// authors' C# GetAlphaPara).
struct AlphaGamma {
    double alpha;
    double prev_s;
    bool have_prev;
    double update(double confidence)
    {
        if (have_prev) {
            alpha = 0.25 * prev_s * prev_s + 0.75 * alpha;
        }
        prev_s = confidence;
        have_prev = true;
        double a = alpha < 0.0 ? 0.0 : alpha;
        return a < 0.01 ? 0.5 : a;
    }
};

// GMVD-muK (2.4), "Accel_MTNLNS": 3-sample mean of the accelerometer (g),
// d = max over axes |abar_{k-5} - abar_k|, s = max(0, 1 - d/0.5 g),
// alpha_k = 0.5 s^2 + 0.5 alpha_{k-1}, alpha_0 = 1.
struct AlphaAccel {
    double sum3[3];    // running sum of the last 3 samples (g)
    double last3[3][3];
    int n3, h3;
    double hist[6][3]; // last 6 smoothed values, for the 5-sample lag
    int head;
    int count;
    double alpha;
    bool started;
    double update(const Vector3d &accel_g)
    {
        if (!started) {
            alpha = 1.0;
            started = true;
        }
        if (n3 == 3) {
            for (int j = 0; j < 3; j++) {
                sum3[j] -= last3[h3][j];
            }
        } else {
            n3++;
        }
        for (int j = 0; j < 3; j++) {
            last3[h3][j] = accel_g[j];
            sum3[j] += accel_g[j];
        }
        if (++h3 == 3) {
            h3 = 0;
        }
        const double inv = n3 == 3 ? 1.0 / 3.0 : 1.0 / n3; // the same value, no division when full
        for (int j = 0; j < 3; j++) {
            hist[head][j] = sum3[j] * inv;
        }
        const int cur = head;
        if (++head == 6) {
            head = 0;
        }
        if (count < 6) {
            count++;
        }
        double d = 0.0;
        if (count == 6) {
            const int lag = head; // oldest = k-5
            for (int j = 0; j < 3; j++) {
                d = max2(d, std::fabs(hist[lag][j] - hist[cur][j]));
            }
        }
        const double s = d <= 0.5 ? 1.0 - 2.0 * d : 0.0; // 1 - d / 0.5, exactly
        alpha = 0.5 * s * s + 0.5 * alpha;
        return alpha;
    }
};

// GMV-D mu (3.1): gamma = angle(mbar, m_GA) with m_GA = q_GA* M_int q_GA,
// mu' = max(0, 1 - gamma), mu_k = 0.25 mu'_{k-1}^2 + 0.75 mu_{k-1}, mu_0 = 0.
struct MuGmvd {
    double mu;
    double prev_mu_prime;
    bool have_prev;
    double update(const Vector3d &mbar, const Vector3d &m_ga)
    {
        if (have_prev) {
            mu = 0.25 * prev_mu_prime * prev_mu_prime + 0.75 * mu;
        }
        const double gamma = vec_angle(mbar, m_ga);
        prev_mu_prime = gamma < 1.0 ? 1.0 - gamma : 0.0;
        have_prev = true;
        return mu;
    }
};

// GMVD-muK mu_K (3.2): m_I = q_OUT,k-1 mbar q_OUT,k-1*;
// mu_KA = max(0, 1 - 1.5 angle(m_I, M_int));
// mbar30 = mean of the first 30 m_I; rho = |m_I|/|mbar30|, eta = angle(m_I, mbar30);
// mu_KM = max(0, 1 - rho eta); mu_m = (mu_KA + mu_KM)/2;
// mu_K = mean_8(mu_m) * max(0, 4 mean_8(alpha) - 3).
struct MuK {
    double m30_sum[3];
    int m30_n;
    TrailingMean1<8> mu_m;
    TrailingMean1<8> alpha;
    double update(const Vector3d &m_i, const Vector3d &m_int, double alpha_k)
    {
        if (m30_n < 30) {
            for (int j = 0; j < 3; j++) {
                m30_sum[j] += m_i[j];
            }
            m30_n++;
        }
        const Vector3d m30 = Vector3d(m30_sum[0], m30_sum[1], m30_sum[2]) / m30_n;
        const double ka = 1.0 - 1.5 * vec_angle(m_i, m_int);
        const double n30 = m30.norm();
        const double rho = n30 > 0.0 ? m_i.norm() / n30 : 0.0;
        const double km = 1.0 - rho * vec_angle(m_i, m30);
        mu_m.push(0.5 * ((ka > 0 ? ka : 0) + (km > 0 ? km : 0)));
        alpha.push(alpha_k);
        const double gate = 4.0 * alpha.mean() - 3.0;
        return mu_m.mean() * (gate > 0 ? gate : 0.0);
    }
};

} // namespace ht
