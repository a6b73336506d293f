// Stillness detector of the seed paper (Fig. 5): gyroMaxAvg = max over the
// three axes of |moving average of the gyro over the last W samples|; the
// sensor is static once gyroMaxAvg < gyroThreshold for N consecutive samples.
#pragma once

#include <cstdint>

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
    double max_avg;     // last gyroMaxAvg, rad/s
    bool is_static;

    void init(int window_samples, int static_samples, double threshold_rad_s);
    // Push one gyro reading (rad/s); returns is_static.
    bool push(const double g[3]);
};

} // namespace ht
