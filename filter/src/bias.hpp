// Gyro bias by per-axis linear regression over the static samples
// (paper Eqs. 1-3): b(t) = beta0 + beta1 t, beta1 = S_tb / S_tt,
// beta0 = mean(b) - beta1 mean(t).
//
// O(1) per sample: weighted running means and co-moments (West's update),
// in double, with time measured from the first static sample, so long runs
// lose no precision. Regression window: every static sample since start
// (the paper), or exponentially forgotten with time constant tau
// (bias_forget_tau_s > 0).
#pragma once

#include <cstdint>

namespace ht {

struct BiasRegression {
    double t_origin_s;   // filter time of the first static sample
    double W;            // total weight (= n without forgetting)
    double t_mean;       // centred time, s
    double b_mean[3];
    double S_tt;
    double S_tb[3];
    double last_t_s;     // filter time of the last static sample
    int64_t n;
    double forget_tau_s;
    double min_span_s;
    double max_extrapolate_s;
    bool extrapolate;
    double beta1[3];     // slope, recomputed when a sample is added

    void init(double forget_tau, double min_span, bool extrap, double max_extrap);
    void add(double t_s, const double b[3]);
    // beta1 per axis (0 until the samples span min_span_s).
    void slope(double out[3]) const
    {
        for (int j = 0; j < 3; j++) {
            out[j] = beta1[j];
        }
    }
    // Predicted bias at filter time t_s (0 before any static sample).
    void predict(double t_abs_s, double out[3]) const
    {
        if (n == 0) {
            out[0] = out[1] = out[2] = 0.0;
            return;
        }
        double t = t_abs_s - t_origin_s;
        if (!extrapolate) {
            t = last_t_s; // hold the last static-period prediction
        } else if (t > last_t_s + max_extrapolate_s) {
            t = last_t_s + max_extrapolate_s;
        }
        for (int j = 0; j < 3; j++) {
            out[j] = b_mean[j] + beta1[j] * (t - t_mean); // = beta0 + beta1 t
        }
    }
};

} // namespace ht
