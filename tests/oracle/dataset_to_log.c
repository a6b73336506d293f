/* dataset_to_log: the first N rows of a BROAD or FIUMARGDB CSV as IMU_<SENSOR>
 * events of an LCM log, built exactly as ht-filter-offline builds its samples
 * from a CSV (tools/datasets reader, same fields), so that the C++ filter
 * (ht-filter-offline on this log) and the NumPy oracle (reading this log)
 * see bit-identical inputs.
 * usage: dataset_to_log IN.csv OUT.lcm MAX_ROWS [SENSOR] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_args.h"
#include "ht_dataset.h"
#include "ht_dataset_imu.h"
#include "ht_evlog.h"
#include "ht_imu_t.h"

int main(int argc, char **argv)
{
    ht_args_positional(argc, argv, "IN.csv OUT.lcm MAX_ROWS [SENSOR]");
    if (argc < 4 || argc > 5) {
        fprintf(stderr, "usage: dataset_to_log IN.csv OUT.lcm MAX_ROWS [SENSOR]\n");
        return 2;
    }
    char *end;
    long long max_rows = strtoll(argv[3], &end, 10);
    if (*end || max_rows <= 0) {
        fprintf(stderr, "dataset_to_log: MAX_ROWS '%s' is not a count > 0\n", argv[3]);
        return 2;
    }
    char sensor[64];
    snprintf(sensor, sizeof sensor, "%s", argc == 5 ? argv[4] : "HAND");
    struct ht_dataset_row *rows;
    int64_t n;
    char msg[512];
    if (ht_dataset_load(argv[1], -1, &rows, &n, msg, sizeof msg) != HT_DATASET_OK) {
        fprintf(stderr, "dataset_to_log: %s\n", msg);
        return 1;
    }
    struct ht_evlog *log = ht_evlog_open(argv[2], "w");
    if (!log) {
        fprintf(stderr, "dataset_to_log: cannot write %s\n", argv[2]);
        free(rows);
        return 1;
    }
    char chan[96];
    snprintf(chan, sizeof chan, "IMU_%s", sensor);
    int rc = 0;
    for (int64_t i = 0; i < n && i < max_rows; i++) {
        ht_imu_t m; /* as ht-filter-offline builds it */
        ht_dataset_row_to_imu(&rows[i], sensor, &m);
        uint8_t buf[1024];
        int len = ht_imu_t_encode(buf, 0, sizeof buf, &m);
        if (len <= 0 || ht_evlog_write(log, rows[i].t_us, chan, buf, len) != 0) {
            fprintf(stderr, "dataset_to_log: cannot write event %lld\n", (long long)i);
            rc = 1;
            break;
        }
    }
    ht_evlog_close(log);
    free(rows);
    return rc;
}
