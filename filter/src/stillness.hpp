// Stillness detector of the seed paper (Fig. 5): gyroMaxAvg = max over the
// three axes of |moving average of the gyro over the last W samples|; the
// sensor is static once gyroMaxAvg < gyroThreshold for N consecutive samples.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "quat.hpp"

namespace ht {

constexpr int kMaxAvgWindow = 512;

struct Stillness {
    double buf[kMaxAvgWindow][3];
    double sum[3];
    int window;
    int head;
    int count;
    int since_resum;
    int run;            // consecutive samples below the threshold
    int static_count;
    double threshold;
    double inv_window;  // 1 / window
    double max_avg;     // last gyroMaxAvg, rad/s
    bool is_static;

    void init(int window_samples, int static_samples, double threshold_rad_s);
    // Push one gyro reading (rad/s); returns is_static. (In the header: it runs every sample.)
    bool push(const double g[3])
    {
        if (count == window) {
            for (int j = 0; j < 3; j++) {
                sum[j] -= buf[head][j];
            }
        } else {
            count++;
        }
        for (int j = 0; j < 3; j++) {
            buf[head][j] = g[j];
            sum[j] += g[j];
        }
        if (++head == window) {
            head = 0;
        }
        // Re-add from the buffer once per window so rounding cannot accumulate.
        if (++since_resum >= window) {
            since_resum = 0;
            for (int j = 0; j < 3; j++) {
                double s = 0.0;
                for (int i = 0; i < count; i++) {
                    s += buf[i][j];
                }
                sum[j] = s;
            }
        }
        const double inv = count == window ? inv_window : 1.0 / count; // the same value, no division when full
        max_avg = max2(std::fabs(sum[0]), max2(std::fabs(sum[1]), std::fabs(sum[2]))) * inv;
        if (max_avg < threshold) {
            if (run < static_count) {
                run++;
            }
        } else {
            run = 0;
        }
        is_static = run >= static_count;
        return is_static;
    }
};

// robust's stillness, in seconds (any rate, irregular dt): gyroMaxAvg from a
// first-order low-pass of the (bias-corrected) rate with time constant tau_s,
// static once it has stayed below the threshold for min_s.
struct StillnessTime {
    double lp[3];
    double below_s;     // time below the threshold so far (capped at min_s)
    double tau_s, min_s, threshold;
    double max_avg;     // last gyroMaxAvg, rad/s
    bool started;
    bool is_static;

    void init(double tau, double min_time, double threshold_rad_s)
    {
        std::memset(this, 0, sizeof *this);
        tau_s = tau;
        min_s = min_time;
        threshold = threshold_rad_s;
    }
    bool push(const double g[3], double dt)
    {
        if (!started) {
            for (int j = 0; j < 3; j++) {
                lp[j] = g[j];
            }
            started = true;
        } else {
            const double k = 1.0 - std::exp(-dt / tau_s);
            for (int j = 0; j < 3; j++) {
                lp[j] += k * (g[j] - lp[j]);
            }
        }
        max_avg = max2(std::fabs(lp[0]), max2(std::fabs(lp[1]), std::fabs(lp[2])));
        if (max_avg < threshold) {
            below_s = below_s + dt < min_s ? below_s + dt : min_s;
        } else {
            below_s = 0.0;
        }
        // the first sample below counts as dt; static once min_s is covered (1e-9: rounding)
        is_static = below_s >= min_s * (1.0 - 1e-9);
        return is_static;
    }
};

} // namespace ht
