/* ht_filter: orientation filter core of handtrack (C API over a C++17/Eigen core).
 *
 * Pure and deterministic: no I/O, no clocks, no globals, no allocation in
 * ht_filter_step(). One ht_filter per sensor. The same inputs give
 * bit-identical outputs; a run split in two with the state copied across
 * (ht_filter_get_state / ht_filter_set_state) equals the unsplit run.
 *
 * Conventions (docs/design.md): quaternions are Hamilton, scalar first
 * (w, x, y, z), and map sensor-frame vectors into the reference frame
 * (v_ref = q (x) v_sensor (x) q*). Sensor frame right-handed; SI units.
 * Modes:
 *   gmv     - the seed paper (O-larnnithipong et al., HCII 2018), Eqs. 1-20:
 *             bias regression at rest, q_G, full gravity and full magnetic
 *             corrections, q_OUT = SLERP(q_GM, q_GA, alpha).
 *   gmv-d   - the authors' double SLERP (HCII 2022) with mu (seed-followups 3.1).
 *   gmvdmk  - GMVD-muK (Micromachines 2024): accel-derived alpha, mu_K (3.2).
 *   gyro    - bias-corrected gyro integration only (a baseline).
 *   robust  - handtrack's own mode: the accelerometer low-passed in the
 *             reference frame levels the estimate; heading-only magnetic
 *             correction whose trust fades as the field's norm or dip leave
 *             the reference (tolerances that follow the sensor's own scatter)
 *             or its heading leaves what the gyro can have drifted (a field whose
 *             norm and dip stay steady becomes a second reference: mag_new_s); gyro bias
 *             from rests and, in motion, from the heading corrections. Every
 *             window in seconds (60 Hz - 1 kHz, irregular dt). One parameter
 *             set (the defaults below) for every dataset, chosen by
 *             cross-validation (docs/accuracy.md).
 */
#ifndef HT_FILTER_H
#define HT_FILTER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The one error enum of this library. */
typedef enum ht_filter_err {
    HT_FILTER_OK = 0,
    HT_FILTER_ERR_ARG = 1,      /* NULL pointer or wrong buffer size: a caller bug */
    HT_FILTER_ERR_PARAM = 2,    /* invalid parameter (message says which) */
    HT_FILTER_ERR_NOMEM = 3,    /* allocation failed (only in ht_filter_create) */
    HT_FILTER_ERR_STATE = 4,    /* state blob from another version or other parameters */
    HT_FILTER_REJECTED = 5,     /* step: sample rejected (NaN/Inf/absurd); state untouched */
} ht_filter_err;

const char *ht_filter_strerror(ht_filter_err err);

typedef enum ht_filter_mode {
    HT_MODE_GMV = 0,
    HT_MODE_GMV_D = 1,
    HT_MODE_GMVDMK = 2,
    HT_MODE_GYRO = 3,
    HT_MODE_ROBUST = 4,
    HT_MODE_COUNT_ = 5
} ht_filter_mode;

/* "gmv", "gmv-d", "gmvdmk", "gyro", "robust". */
const char *ht_filter_mode_name(ht_filter_mode mode);
/* Returns 0 and sets *mode, or -1 for an unknown name. */
int ht_filter_mode_parse(const char *name, ht_filter_mode *mode);

/* Where alpha (accelerometer trust, "stillness") comes from. */
typedef enum ht_alpha_source {
    HT_ALPHA_AUTO = 0,       /* the sensor's confidence factor when the sample has one, else ACCEL */
    HT_ALPHA_CONFIDENCE = 1, /* the sensor's confidence factor only (alpha = 0 without it) */
    HT_ALPHA_ACCEL = 2,      /* from the accelerometer (GMVD-muK "Accel_MTNLNS", seed-followups 2.4) */
} ht_alpha_source;

/* Tuning. Units in the names; defaults from ht_filter_params_default(). */
typedef struct ht_filter_params {
    ht_filter_mode mode;
    ht_alpha_source alpha_source;   /* default AUTO */

    /* Stillness (paper Fig. 5). */
    int gyro_avg_window;            /* samples in the gyro moving average; default 50 */
    int static_count;               /* consecutive samples below threshold to be static; default 25 */
    double gyro_threshold_rad_s;    /* gyroMaxAvg threshold; default 0.0232 (the authors' y-axis value) */

    /* Bias regression (paper Eqs. 1-3). */
    double bias_forget_tau_s;       /* exponential forgetting of old static samples, s; 0 = never
                                       (the paper: every static sample since start); default 0 */
    double bias_min_span_s;         /* the slope beta1 is used only once the static samples span
                                       at least this time (rms spread), s; default 2.0 */
    int bias_extrapolate;           /* 1: b(t) = beta0 + beta1 t also outside static periods (Eq. 1);
                                       0: hold the last static-period prediction; default 1 */
    double bias_max_extrapolate_s;  /* extrapolation in time is capped at this distance from the last
                                       static sample, s; default 60 */

    /* Reference vectors A_int, M_int. */
    int ref_init_samples;           /* samples averaged (in the reference frame) for A_int and M_int;
                                       default 25 */

    /* Time base and hostile input. */
    double nominal_dt_s;            /* dt for the first sample and after a fault, s; default 0.01 */
    double max_dt_s;                /* larger dt = a gap (counted, integrated with the last good dt); 0.25 */
    double clock_jump_s;            /* larger forward step = a clock jump; default 5.0 */
    double max_gyro_rad_s;          /* |gyro| above = rejected; default 70 (4000 deg/s) */
    double max_accel_m_s2;          /* |accel| above = rejected; default 500 (51 g) */
    double max_mag_ut;              /* |mag| above = rejected; default 5000 */

    /* robust mode (ignored by the others). */
    double tilt_tau_s;              /* low-pass time constant of the accelerometer in the reference frame
                                       (the tilt correction follows it), s; default 2.0 */
    int tilt_lp_order;              /* 1: first-order low-pass; 2: second-order Butterworth (cut-off
                                       sqrt(2)/(2 pi tilt_tau_s)); default 2 */
    double heading_tau_s;           /* magnetometer heading correction time constant (at full trust), s;
                                       default 5.0 */
    double acc_reject_m_s2;         /* | |a| - |A_int| | above = sample left out of the tilt filter (shocks
                                       only: rejecting moderate accelerations biases the filter); 100 */
    double mag_norm_tol;            /* magnetometer trust falls linearly to 0 when |m|/|M_int| - 1 reaches
                                       this; default 0.08 */
    double mag_dip_tol_rad;         /* ... and when the dip differs from the reference's by this, rad;
                                       default 0.15 (8.6 deg) */
    double mag_norm_tol_max;        /* the norm and dip tolerances grow to mag_tol_sigmas times the RMS
                                       deviation of the trusted samples (time constant mag_adapt_tau_s), from
                                       mag_norm_tol / mag_dip_tol_rad up to these; default 0.3 */
    double mag_dip_tol_max_rad;     /* default 0.4 */
    double mag_tol_sigmas;          /* default 4 */
    double mag_adapt_tau_s;         /* default 30 */
    double mag_heading_tol_rad;     /* ... and when the heading the field asks for differs from the estimate's
                                       by more than 2 (this + its drift bound) (full trust within this + the
                                       bound), rad; default 0.2 */
    double heading_drift_rad_s;     /* how fast that drift bound grows while the field is not trusted, rad/s,
                                       times the in-motion bias gain (at least 0.1: slower after a rest);
                                       default 0.05 */
    double mag_new_s;               /* a second norm and dip reference: a field the start's norm or dip
                                       reject, whose norm and dip stay steady for this long (RMS scatter
                                       within mag_norm_tol_max / mag_tol_sigmas and mag_dip_tol_max_rad /
                                       mag_tol_sigmas), is trusted as much as it agrees with them (a phone
                                       whose first quarter second saw another field; a new room). The start's
                                       reference stays (whichever agrees better is used); the field's
                                       direction is still checked against the heading, and through the second
                                       reference with a drift bound of its own that starts at 0 when its
                                       candidate begins and, once a rest has given the gyro bias, never
                                       exceeds mag_heading_tol_rad (full trust within 3x, none beyond 4x
                                       mag_heading_tol_rad: 46 deg, so a steady distorted field further away
                                       cannot pull the heading to itself; before any rest the bias is unknown
                                       and the heading may have drifted any angle: capped by pi, as the
                                       start's); its corrections do not shrink the start's bound; s; 0 = off;
                                       default 5 */
    double mag_reaccept_s;          /* a new, steady field is accepted as reference after this long
                                       disturbed, s; 0 = never; default 0 */
    double bias_motion_tau_s;       /* robust: the gyro bias is also estimated in motion, from the heading
                                       corrections (the bias about the vertical), with this time
                                       constant, s (0 = off); default 20 */
    double bias_tilt_tau_s;         /* ... and from the tilt corrections (the horizontal axes), s (0 = off);
                                       default 0 */
    double bias_motion_rest_s;      /* ... with a gain t/(t + this) where t is the time since the last rest
                                       (right after a rest the rests' bias is trusted), s; default 30 */
    double bias_motion_max_rad_s;   /* ... each axis of the bias estimate bounded to +- this, rad/s;
                                       default 0.15 (8.6 deg/s) */
    /* robust's windows are times, not sample counts (the same behaviour at 60 Hz and 1 kHz; irregular dt):
       it ignores gyro_avg_window, static_count and ref_init_samples and uses these. */
    double still_avg_tau_s;         /* time constant of the low-passed gyro rate that is compared with
                                       gyro_threshold_rad_s, s; default 0.05 */
    double still_min_s;             /* static once below the threshold this long, s; default 0.5 (0.25 zeroed
                                       the in-motion bias on brief pauses: FIUMARGDB 6.2 -> 5.8 deg, chosen by
                                       cross-validation, docs/accuracy.md) */
    double ref_init_s;              /* A_int and M_int averaged over the first ref_init_s, s; default 0.25 */
} ht_filter_params;

/* Fills *p with the documented defaults for mode. */
void ht_filter_params_default(ht_filter_params *p, ht_filter_mode mode);
/* Set one field by its name (as in this header) from text, e.g.
 * ("tilt_tau_s", "2.5"); "mode" and "alpha_source" take their names.
 * HT_FILTER_ERR_PARAM for an unknown key or a value that does not parse
 * (the range is checked by ht_filter_params_validate). */
ht_filter_err ht_filter_params_set(ht_filter_params *p, const char *key, const char *value, char *msg, size_t msglen);

/* HT_FILTER_OK, or HT_FILTER_ERR_PARAM with a message naming the field. */
ht_filter_err ht_filter_params_validate(const ht_filter_params *p, char *msg, size_t msglen);

typedef struct ht_filter_sample {
    int64_t t_us;                /* sample time, microseconds (device time preferred) */
    double gyro_rad_s[3];
    double accel_m_s2[3];
    double mag_ut[3];
    int has_mag;                 /* 0: mag_ut ignored */
    int has_confidence;          /* 0: confidence ignored */
    double confidence;           /* sensor confidence factor in [0,1] */
} ht_filter_sample;

/* Flags (same bits as ht_orient_t FLAG_*). */
enum {
    HT_FILTER_FLAG_VALID = 1,
    HT_FILTER_FLAG_INITIALIZING = 2,
    HT_FILTER_FLAG_STATIC = 4,
    HT_FILTER_FLAG_MAG_DISTURBED = 8,
    HT_FILTER_FLAG_ACC_REJECTED = 16,
    HT_FILTER_FLAG_SAMPLE_REJECTED = 32,
    HT_FILTER_FLAG_DT_FAULT = 64,
};

typedef struct ht_filter_output {
    double q_wxyz[4];            /* always finite and unit norm */
    uint32_t flags;
} ht_filter_output;

typedef struct ht_filter_diag {
    double gyro_bias_rad_s[3];
    double gyro_bias_slope_rad_s2[3];
    int64_t bias_n_samples;
    double gyro_max_avg_rad_s;
    int is_static;
    double alpha;
    double mu;
    double acc_corr_angle_rad;
    double mag_corr_angle_rad;
    double mag_norm_ut;
    double mag_dip_rad;
    double dt_s;
    int64_t n_samples;
    int64_t n_rejected_nonfinite;
    int64_t n_rejected_range;
    int64_t n_dt_nonpositive;
    int64_t n_gaps;
    int64_t n_clock_jumps;
} ht_filter_diag;

typedef struct ht_filter ht_filter;

/* Validates params (nothing is created when they are invalid: *err and msg
 * say why) and allocates one filter. err and msg may be NULL. */
ht_filter *ht_filter_create(const ht_filter_params *params, ht_filter_err *err, char *msg, size_t msglen);
void ht_filter_destroy(ht_filter *f);

/* One sample in, one estimate out. diag may be NULL. On HT_FILTER_REJECTED
 * the state is untouched, out holds the previous estimate with
 * HT_FILTER_FLAG_SAMPLE_REJECTED, and diag counts the rejection. */
ht_filter_err ht_filter_step(ht_filter *f, const ht_filter_sample *s, ht_filter_output *out, ht_filter_diag *diag);

/* Back to the state right after create (same params). */
void ht_filter_reset(ht_filter *f);

/* The whole state as an opaque blob of ht_filter_state_size() bytes. */
size_t ht_filter_state_size(void);
ht_filter_err ht_filter_get_state(const ht_filter *f, void *buf, size_t len);
ht_filter_err ht_filter_set_state(ht_filter *f, const void *buf, size_t len);

const ht_filter_params *ht_filter_get_params(const ht_filter *f);

/* The rotation from the filter's reference frame (the sensor frame at start
 * for every mode) to a local ENU frame: z up along the reference gravity
 * A_int, y along the horizontal part of the reference field M_int (magnetic
 * north), x east. q_enu = r (x) q. Before initialisation, or without a
 * usable field, r levels only (heading of the start frame kept).
 * Returns HT_FILTER_OK, or HT_FILTER_ERR_STATE while still initialising. */
ht_filter_err ht_filter_ref_to_enu(const ht_filter *f, double r_wxyz[4]);

#ifdef __cplusplus
}
#endif
#endif
