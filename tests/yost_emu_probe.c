/* yost_emu_probe: what the protocol library's command table says, and what
 * the emulator does, for commands and parameter lengths given on stdin (one
 * "CMD PARAM_LEN" per line, e.g. from Yost's API: tests/vectors/
 * api_lengths_test.py). For each, a fresh emulator (header 0x45: success,
 * echo, length; committed) gets
 *   F9 CMD <PARAM_LEN bytes F9 ED ED F9 ED ED ...> CHK  F9 ED ED
 * (a parameter byte the emulator leaves unread starts an F9 ED ED, the
 * serial number, of its own; one too many eats the real one), then, fresh
 * again, the same command with F7. Output per line:
 *   CMD table: PARAM REPLY UNITS | F9: ECHO:STATUS:LEN,... | F7: NBYTES
 * (table: "- - -" when the library has no entry). 0xDD's parameter is 0x45 (the
 * header stays what the probe reads). */
#include <stdio.h>
#include <string.h>

#include "yost_emu.h"
#include "yost_proto.h"

static void fresh(struct ht_yost_emu *e)
{
    uint8_t out[64], p[4];
    ht_yost_emu_init(e, 0x01020304u);
    ht_yost_put_u32(p, 0x45);
    uint8_t pkt[16];
    size_t n = ht_yost_encode_command(pkt, sizeof pkt, 0xF7, 0, HT_YOST_CMD_SET_HEADER, p, 4);
    ht_yost_emu_input(e, pkt, n, 0, out, sizeof out);
    n = ht_yost_encode_command(pkt, sizeof pkt, 0xF7, 0, HT_YOST_CMD_COMMIT, NULL, 0);
    ht_yost_emu_input(e, pkt, n, 0, out, sizeof out);
}

int main(int argc, char **argv)
{
    if (argc > 1) {
        if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
            printf("usage: yost_emu_probe < LINES\n"
                   "Lines 'CMD PARAM_LEN' (hex, decimal) on stdin: the protocol library's table entry and\n"
                   "the emulator's replies for each (tests/vectors/api_lengths_test.py).\n");
            return 0;
        }
        fprintf(stderr, "yost_emu_probe: unknown option '%s' (try --help)\n", argv[1]);
        return 2;
    }
    unsigned cmd, plen;
    while (scanf("%x %u", &cmd, &plen) == 2) {
        if (cmd > 255 || plen > 200)
            return 2;
        uint8_t params[256], pkt[300], out[2048];
        static const uint8_t pattern[3] = {0xF9, 0xED, 0xED};
        for (unsigned i = 0; i < plen; i++)
            params[i] = pattern[i % 3];
        if (cmd == HT_YOST_CMD_SET_HEADER && plen == 4) /* keep the header this probe reads */
            ht_yost_put_u32(params, 0x45);
        const struct ht_yost_cmd_info *c = ht_yost_cmd_info((uint8_t)cmd);
        if (c)
            printf("%02X table: %u %d %u |", cmd, c->param_len, c->reply_len, c->units);
        else
            printf("%02X table: - - - |", cmd);
        struct ht_yost_emu e;
        fresh(&e);
        size_t n = ht_yost_encode_command(pkt, sizeof pkt, 0xF9, 0, (uint8_t)cmd, params, plen);
        memcpy(pkt + n, "\xF9\xED\xED", 3);
        size_t k = ht_yost_emu_input(&e, pkt, n + 3, 1000, out, sizeof out);
        printf(" F9:");
        /* frames: success u8, echo u8, length u8, data */
        const char *sep = " ";
        for (size_t off = 0; off + 3 <= k;) {
            printf("%s%02X:%u:%u", sep, out[off + 1], out[off], out[off + 2]);
            sep = ",";
            off += 3 + out[off + 2];
        }
        if (!k)
            printf(" none");
        fresh(&e);
        n = ht_yost_encode_command(pkt, sizeof pkt, 0xF7, 0, (uint8_t)cmd, params, plen);
        k = ht_yost_emu_input(&e, pkt, n, 1000, out, sizeof out);
        printf(" | F7: %zu\n", k);
    }
    return 0;
}
