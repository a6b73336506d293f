/* Writes one C-encoded ht_imu_t to stdout (for the Python binding test). */
#include <stdio.h>
#include <stdlib.h>

#include "ht_args.h"
#include "ht_imu_t.h"

int main(int argc, char **argv)
{
    ht_args_positional(argc, argv, "(no arguments: writes one encoded ht_imu_t to stdout)");
    if (argc > 1) {
        fprintf(stderr, "%s: error: no arguments expected\n", argv[0]);
        return 2;
    }
    ht_imu_t m = {0};
    m.sensor = "PYTEST";
    m.seq = 42;
    m.gyro_rad_s[2] = -1.5;
    m.has_confidence = 1;
    m.confidence = 0.25f;
    int n = ht_imu_t_encoded_size(&m);
    char *buf = malloc((size_t)n);
    if (!buf || ht_imu_t_encode(buf, 0, n, &m) != n)
        return 1;
    fwrite(buf, 1, (size_t)n, stdout);
    free(buf);
    return 0;
}
