// Parameter defaults and validation.
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstdio>
#include <cstring>

#include "ht_filter.h"
#include "stillness.hpp"

static const char *const kModeNames[HT_MODE_COUNT_] = {"gmv", "gmv-d", "gmvdmk", "gyro", "robust"};

extern "C" const char *ht_filter_mode_name(ht_filter_mode mode)
{
    if ((int)mode < 0 || mode >= HT_MODE_COUNT_) {
        return "unknown";
    }
    return kModeNames[mode];
}

extern "C" int ht_filter_mode_parse(const char *name, ht_filter_mode *mode)
{
    if (!name || !mode) {
        return -1;
    }
    for (int i = 0; i < HT_MODE_COUNT_; i++) {
        if (std::strcmp(name, kModeNames[i]) == 0) {
            *mode = (ht_filter_mode)i;
            return 0;
        }
    }
    if (std::strcmp(name, "gmvd") == 0) {
        *mode = HT_MODE_GMV_D;
        return 0;
    }
    return -1;
}

extern "C" const char *ht_filter_strerror(ht_filter_err err)
{
    switch (err) {
    case HT_FILTER_OK: return "ok";
    case HT_FILTER_ERR_ARG: return "invalid argument";
    case HT_FILTER_ERR_PARAM: return "invalid parameter";
    case HT_FILTER_ERR_NOMEM: return "out of memory";
    case HT_FILTER_ERR_STATE: return "state blob does not match this filter";
    case HT_FILTER_REJECTED: return "sample rejected";
    }
    return "unknown error";
}

extern "C" void ht_filter_params_default(ht_filter_params *p, ht_filter_mode mode)
{
    if (!p) {
        return;
    }
    std::memset(p, 0, sizeof *p);
    p->mode = mode;
    p->alpha_source = HT_ALPHA_AUTO;
    p->gyro_avg_window = 50;
    p->static_count = 25;
    p->gyro_threshold_rad_s = 0.0232;
    p->bias_forget_tau_s = 0.0;
    p->bias_min_span_s = 2.0;
    p->bias_extrapolate = 1;
    p->bias_max_extrapolate_s = 60.0;
    p->ref_init_samples = 25;
    p->nominal_dt_s = 0.01;
    p->max_dt_s = 0.25;
    p->clock_jump_s = 5.0;
    p->max_gyro_rad_s = 70.0;
    p->max_accel_m_s2 = 500.0;
    p->max_mag_ut = 5000.0;
    p->tilt_tau_s = 2.0;
    p->tilt_lp_order = 2;
    p->heading_tau_s = 5.0;
    p->acc_reject_m_s2 = 100.0;
    p->mag_norm_tol = 0.08;
    p->mag_dip_tol_rad = 0.15;
    p->mag_norm_tol_max = 0.3;
    p->mag_dip_tol_max_rad = 0.4;
    p->mag_tol_sigmas = 4.0;
    p->mag_adapt_tau_s = 30.0;
    p->mag_heading_tol_rad = 0.2;
    p->heading_drift_rad_s = 0.05;
    p->mag_reaccept_s = 0.0;
    p->mag_new_s = 5.0;
    p->bias_motion_tau_s = 0.0;
    p->bias_motion_max_rad_s = 0.15;
    p->bias_motion_rest_s = 30.0;
    p->bias_tilt_tau_s = 0.0;
    p->still_avg_tau_s = 0.05;
    p->still_min_s = 0.5;
    p->ref_init_s = 0.25;
    if (mode == HT_MODE_ROBUST) {
        // Robust mode: bias from recent rests only, held (not extrapolated) in motion.
        p->bias_forget_tau_s = 120.0;
        p->bias_extrapolate = 0;
        p->bias_motion_tau_s = 20.0;
    }
}

#define CHECK(cond, ...)                                                                                   \
    do {                                                                                                   \
        if (!(cond)) {                                                                                     \
            if (msg && msglen) {                                                                           \
                std::snprintf(msg, msglen, __VA_ARGS__);                                                   \
            }                                                                                              \
            return HT_FILTER_ERR_PARAM;                                                                    \
        }                                                                                                  \
    } while (0)

static bool pos(double v) { return std::isfinite(v) && v > 0.0; }
static bool nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

extern "C" ht_filter_err ht_filter_params_validate(const ht_filter_params *p, char *msg, size_t msglen)
{
    if (!p) {
        return HT_FILTER_ERR_ARG;
    }
    // read the enums as integers: a C caller may store any int there
    int mode_i, alpha_i;
    static_assert(sizeof(mode_i) == sizeof(p->mode) && sizeof(alpha_i) == sizeof(p->alpha_source), "enum size");
    std::memcpy(&mode_i, &p->mode, sizeof mode_i);
    std::memcpy(&alpha_i, &p->alpha_source, sizeof alpha_i);
    CHECK(mode_i >= 0 && mode_i < HT_MODE_COUNT_, "mode: unknown value %d", mode_i);
    CHECK(alpha_i >= 0 && alpha_i <= HT_ALPHA_ACCEL, "alpha_source: unknown value %d", alpha_i);
    CHECK(p->gyro_avg_window >= 1 && p->gyro_avg_window <= ht::kMaxAvgWindow,
          "gyro_avg_window: %d not in [1, %d] samples", p->gyro_avg_window, ht::kMaxAvgWindow);
    CHECK(p->static_count >= 1 && p->static_count <= 1000000, "static_count: %d not in [1, 1e6] samples",
          p->static_count);
    CHECK(pos(p->gyro_threshold_rad_s), "gyro_threshold_rad_s: %g must be > 0", p->gyro_threshold_rad_s);
    CHECK(nonneg(p->bias_forget_tau_s), "bias_forget_tau_s: %g must be >= 0 (0 = never forget)",
          p->bias_forget_tau_s);
    CHECK(nonneg(p->bias_min_span_s), "bias_min_span_s: %g must be >= 0", p->bias_min_span_s);
    CHECK(p->bias_extrapolate == 0 || p->bias_extrapolate == 1, "bias_extrapolate: must be 0 or 1");
    CHECK(nonneg(p->bias_max_extrapolate_s), "bias_max_extrapolate_s: %g must be >= 0", p->bias_max_extrapolate_s);
    CHECK(p->ref_init_samples >= 1 && p->ref_init_samples <= 100000, "ref_init_samples: %d not in [1, 100000]",
          p->ref_init_samples);
    CHECK(pos(p->nominal_dt_s) && p->nominal_dt_s <= 1.0, "nominal_dt_s: %g not in (0, 1] s", p->nominal_dt_s);
    CHECK(pos(p->max_dt_s) && p->max_dt_s >= p->nominal_dt_s, "max_dt_s: %g must be >= nominal_dt_s (%g)",
          p->max_dt_s, p->nominal_dt_s);
    CHECK(pos(p->clock_jump_s) && p->clock_jump_s >= p->max_dt_s, "clock_jump_s: %g must be >= max_dt_s (%g)",
          p->clock_jump_s, p->max_dt_s);
    CHECK(pos(p->max_gyro_rad_s), "max_gyro_rad_s: %g must be > 0", p->max_gyro_rad_s);
    CHECK(pos(p->max_accel_m_s2), "max_accel_m_s2: %g must be > 0", p->max_accel_m_s2);
    CHECK(pos(p->max_mag_ut), "max_mag_ut: %g must be > 0", p->max_mag_ut);
    CHECK(pos(p->tilt_tau_s), "tilt_tau_s: %g must be > 0", p->tilt_tau_s);
    CHECK(p->tilt_lp_order == 1 || p->tilt_lp_order == 2, "tilt_lp_order: %d is not 1 or 2", p->tilt_lp_order);
    CHECK(pos(p->heading_tau_s), "heading_tau_s: %g must be > 0", p->heading_tau_s);
    CHECK(pos(p->acc_reject_m_s2), "acc_reject_m_s2: %g must be > 0", p->acc_reject_m_s2);
    CHECK(pos(p->mag_norm_tol) && p->mag_norm_tol < 1.0, "mag_norm_tol: %g not in (0, 1)", p->mag_norm_tol);
    CHECK(pos(p->mag_dip_tol_rad) && p->mag_dip_tol_rad < 1.6, "mag_dip_tol_rad: %g not in (0, 1.6) rad",
          p->mag_dip_tol_rad);
    CHECK(p->mag_norm_tol_max >= p->mag_norm_tol && p->mag_norm_tol_max < 1.0,
          "mag_norm_tol_max: %g not in [mag_norm_tol, 1)", p->mag_norm_tol_max);
    CHECK(p->mag_dip_tol_max_rad >= p->mag_dip_tol_rad && p->mag_dip_tol_max_rad < 1.6,
          "mag_dip_tol_max_rad: %g not in [mag_dip_tol_rad, 1.6) rad", p->mag_dip_tol_max_rad);
    CHECK(nonneg(p->mag_tol_sigmas), "mag_tol_sigmas: %g must be >= 0", p->mag_tol_sigmas);
    CHECK(pos(p->mag_adapt_tau_s), "mag_adapt_tau_s: %g must be > 0", p->mag_adapt_tau_s);
    CHECK(pos(p->mag_heading_tol_rad) && p->mag_heading_tol_rad <= M_PI, "mag_heading_tol_rad: %g not in (0, pi] rad",
          p->mag_heading_tol_rad);
    CHECK(nonneg(p->heading_drift_rad_s), "heading_drift_rad_s: %g must be >= 0", p->heading_drift_rad_s);
    CHECK(nonneg(p->mag_new_s), "mag_new_s: %g must be >= 0", p->mag_new_s);
    CHECK(nonneg(p->mag_reaccept_s), "mag_reaccept_s: %g must be >= 0", p->mag_reaccept_s);
    CHECK(nonneg(p->bias_motion_tau_s), "bias_motion_tau_s: %g must be >= 0", p->bias_motion_tau_s);
    CHECK(nonneg(p->bias_tilt_tau_s), "bias_tilt_tau_s: %g must be >= 0", p->bias_tilt_tau_s);
    CHECK(pos(p->bias_motion_rest_s), "bias_motion_rest_s: %g must be > 0", p->bias_motion_rest_s);
    CHECK(pos(p->bias_motion_max_rad_s), "bias_motion_max_rad_s: %g must be > 0", p->bias_motion_max_rad_s);
    CHECK(pos(p->still_avg_tau_s) && p->still_avg_tau_s <= 60.0, "still_avg_tau_s: %g not in (0, 60] s",
          p->still_avg_tau_s);
    CHECK(pos(p->still_min_s) && p->still_min_s <= 60.0, "still_min_s: %g not in (0, 60] s", p->still_min_s);
    CHECK(pos(p->ref_init_s) && p->ref_init_s <= 60.0, "ref_init_s: %g not in (0, 60] s", p->ref_init_s);
    if (msg && msglen) {
        msg[0] = 0;
    }
    return HT_FILTER_OK;
}

namespace {
struct Field {
    const char *name;
    size_t offset;
    bool is_int;
};
#define D(f) {#f, offsetof(ht_filter_params, f), false}
#define I(f) {#f, offsetof(ht_filter_params, f), true}
const Field kFields[] = {
    I(gyro_avg_window), I(static_count), D(gyro_threshold_rad_s), D(bias_forget_tau_s), D(bias_min_span_s),
    I(bias_extrapolate), D(bias_max_extrapolate_s), I(ref_init_samples), D(nominal_dt_s), D(max_dt_s),
    D(clock_jump_s), D(max_gyro_rad_s), D(max_accel_m_s2), D(max_mag_ut), D(tilt_tau_s), I(tilt_lp_order), D(heading_tau_s),
    D(acc_reject_m_s2), D(mag_norm_tol), D(mag_dip_tol_rad), D(mag_reaccept_s), D(mag_new_s), D(bias_motion_tau_s), D(bias_motion_max_rad_s), D(bias_motion_rest_s), D(bias_tilt_tau_s), D(mag_heading_tol_rad), D(mag_norm_tol_max), D(mag_dip_tol_max_rad), D(mag_tol_sigmas), D(mag_adapt_tau_s), D(heading_drift_rad_s),
    D(still_avg_tau_s), D(still_min_s), D(ref_init_s),
};
#undef D
#undef I
} // namespace

extern "C" ht_filter_err ht_filter_params_set(ht_filter_params *p, const char *key, const char *value, char *msg,
                                              size_t msglen)
{
    if (!p || !key || !value) {
        return HT_FILTER_ERR_ARG;
    }
    if (std::strcmp(key, "mode") == 0) {
        ht_filter_mode m;
        CHECK(ht_filter_mode_parse(value, &m) == 0, "mode: unknown mode '%s'", value);
        p->mode = m;
        return HT_FILTER_OK;
    }
    if (std::strcmp(key, "alpha_source") == 0) {
        static const char *const names[] = {"auto", "confidence", "accel"};
        for (int i = 0; i < 3; i++) {
            if (std::strcmp(value, names[i]) == 0) {
                p->alpha_source = (ht_alpha_source)i;
                return HT_FILTER_OK;
            }
        }
        CHECK(false, "alpha_source: '%s' is not auto, confidence or accel", value);
    }
    for (const Field &f : kFields) {
        if (std::strcmp(key, f.name) != 0) {
            continue;
        }
        char *end = nullptr;
        const double v = std::strtod(value, &end);
        CHECK(end != value && *end == 0 && std::isfinite(v), "%s: '%s' is not a number", key, value);
        char *dst = reinterpret_cast<char *>(p) + f.offset;
        if (f.is_int) {
            CHECK(v == std::floor(v) && std::fabs(v) < 2e9, "%s: '%s' is not an integer", key, value);
            const int iv = (int)v;
            std::memcpy(dst, &iv, sizeof iv);
        } else {
            std::memcpy(dst, &v, sizeof v);
        }
        return HT_FILTER_OK;
    }
    CHECK(false, "unknown parameter '%s'", key);
}
