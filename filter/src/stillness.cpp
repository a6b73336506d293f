#include "stillness.hpp"

#include <cstring>

namespace ht {

void Stillness::init(int window_samples, int static_samples, double threshold_rad_s)
{
    std::memset(this, 0, sizeof *this);
    window = window_samples;
    static_count = static_samples;
    threshold = threshold_rad_s;
    inv_window = 1.0 / window_samples;
}

} // namespace ht
