/* libFuzzer target: the Yost framer + decoders (driver side) and the
 * emulator's command parser (sensor side) on arbitrary bytes. The first
 * byte picks the read chunk size, so split reads are explored too. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "yost_emu.h"
#include "yost_proto.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    size_t chunk = (size_t)(data[0] % 64) + 1;
    data++;
    size--;
    struct ht_yost_slots slots;
    ht_yost_slots_driver(&slots);
    struct ht_yost_framer f;
    int mode = size ? data[0] & 1 : 0;
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, mode ? ht_yost_slots_data_len(&slots) : -1);
    for (size_t off = 0; off < size;) {
        size_t k = chunk < size - off ? chunk : size - off;
        off += ht_yost_framer_feed(&f, data + off, k);
        struct ht_yost_frame fr;
        while (ht_yost_framer_next(&f, &fr)) {
            struct ht_yost_data d;
            if (ht_yost_decode_slots(&slots, fr.data, fr.len, &d) == HT_YOST_OK && ht_yost_data_plausible(&d)) {
                double g[3], a[3], m[3], q[4];
                ht_yost_to_si_rh(&d, g, a, m, q);
            }
        }
    }
    struct ht_yost_header h;
    if (size >= 13)
        ht_yost_header_decode(0x7F, data, size, &h);
    struct ht_yost_emu e;
    ht_yost_emu_init(&e, 1);
    uint8_t out[4096];
    for (size_t off = 0; off < size; off += chunk)
        ht_yost_emu_input(&e, data + off, chunk < size - off ? chunk : size - off, 0, out, sizeof out);
    return 0;
}
