#include "bias.hpp"

#include <cmath>
#include <cstring>

namespace ht {

void BiasRegression::init(double forget_tau, double min_span, bool extrap, double max_extrap)
{
    std::memset(this, 0, sizeof *this);
    forget_tau_s = forget_tau;
    min_span_s = min_span;
    extrapolate = extrap;
    max_extrapolate_s = max_extrap;
}

void BiasRegression::add(double t_abs_s, const double b[3])
{
    if (n == 0) {
        t_origin_s = t_abs_s;
    }
    const double t = t_abs_s - t_origin_s;
    if (forget_tau_s > 0.0 && n > 0) {
        const double decay = std::exp(-(t - last_t_s) / forget_tau_s);
        W *= decay;
        S_tt *= decay;
        for (int j = 0; j < 3; j++) {
            S_tb[j] *= decay;
        }
    }
    const double W_new = W + 1.0;
    const double dt = t - t_mean;
    t_mean += dt / W_new;
    for (int j = 0; j < 3; j++) {
        const double db = b[j] - b_mean[j];
        b_mean[j] += db / W_new;
        S_tb[j] += dt * (b[j] - b_mean[j]);
    }
    S_tt += dt * (t - t_mean);
    W = W_new;
    last_t_s = t;
    n++;
    const bool spans = W > 1.0 && S_tt > 0.0 && S_tt / W >= min_span_s * min_span_s;
    for (int j = 0; j < 3; j++) {
        beta1[j] = spans ? S_tb[j] / S_tt : 0.0;
    }
}

} // namespace ht
