/* libFuzzer target: the LCM datagram parser and the udpm URL parser of
 * common/ht_udpm_wire.c on arbitrary bytes (what any host on the group can
 * send the filter or the logger). A parsed message must lie inside the
 * datagram and re-encode to the same bytes; fragments are fed to a
 * reassembler, whose messages must be whole and readable. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ht_udpm.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct ht_udpm_msg m;
    if (ht_udpm_parse_dgram(data, size, &m) == HT_UDPM_DGRAM_SHORT) {
        const uint8_t *end = data + size;
        if ((const uint8_t *)m.channel < data || m.payload + m.payload_len != end)
            abort();
        uint8_t *again = malloc(size + 1);
        int n = again ? ht_udpm_encode_short(again, size + 1, m.seqno, m.channel, m.payload, m.payload_len) : -1;
        if (n >= 0 && ((size_t)n != size || memcmp(again, data, size) != 0))
            abort();
        free(again);
    }
    /* the same bytes as a run of fragments from two senders (the first byte picks the sender of
     * each, the next two its length): a completed message lies within the reassembler's copy */
    static struct ht_udpm_reasm *r;
    if (!r)
        r = ht_udpm_reasm_new(1 << 20);
    for (size_t at = 0; r && at + 3 <= size;) {
        size_t n = (size_t)data[at + 1] << 8 | data[at + 2];
        const uint8_t *d = data + at + 3;
        if (n > size - at - 3)
            n = size - at - 3;
        struct ht_udpm_frag f;
        struct ht_udpm_msg out;
        if (ht_udpm_parse_fragment(d, n, &f) == HT_UDPM_DGRAM_FRAGMENT) {
            if ((f.channel && f.channel + strlen(f.channel) >= (const char *)d + n) || f.data + f.data_len > d + n ||
                f.offset + f.data_len > f.msg_size)
                abort();
            if (ht_udpm_reasm_add(r, data[at] & 1, &f, &out) == 1) {
                if (out.payload_len != f.msg_size || !out.channel[0] || strlen(out.channel) > HT_UDPM_MAX_CHANNEL)
                    abort();
                volatile uint8_t sum = 0; /* every byte of the message is readable (ASan) */
                for (uint32_t i = 0; i < out.payload_len; i++)
                    sum += out.payload[i];
                (void)sum;
            }
        }
        at += 3 + n;
    }
    char url[256];
    size_t k = size < sizeof url - 1 ? size : sizeof url - 1;
    memcpy(url, data, k);
    url[k] = '\0';
    struct ht_udpm_url u;
    char msg[128];
    ht_udpm_parse_url(url, &u, msg, sizeof msg);
    return 0;
}
