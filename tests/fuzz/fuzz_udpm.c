/* libFuzzer target: the LCM datagram parser and the udpm URL parser of
 * common/ht_udpm_wire.c on arbitrary bytes (what any host on the group can
 * send the filter). A parsed message must lie inside the datagram and
 * re-encode to the same bytes. */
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
    char url[256];
    size_t k = size < sizeof url - 1 ? size : sizeof url - 1;
    memcpy(url, data, k);
    url[k] = '\0';
    struct ht_udpm_url u;
    char msg[128];
    ht_udpm_parse_url(url, &u, msg, sizeof msg);
    return 0;
}
