#include "stillness.hpp"

#include <cmath>
#include <cstring>

namespace ht {

void Stillness::init(int window_samples, int static_samples, double threshold_rad_s)
{
    std::memset(this, 0, sizeof *this);
    window = window_samples;
    static_count = static_samples;
    threshold = threshold_rad_s;
}

bool Stillness::push(const double g[3])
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
    const double inv = 1.0 / count;
    max_avg = std::fmax(std::fabs(sum[0]), std::fmax(std::fabs(sum[1]), std::fabs(sum[2]))) * inv;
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

} // namespace ht
