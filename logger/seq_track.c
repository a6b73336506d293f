#include "seq_track.h"

static void start_over(struct ht_seq_track *t, int64_t seq)
{
    if (t->started)
        t->n_restarts++;
    t->started = 1;
    t->has_cand = 0;
    t->hi = seq;
    t->seen = ~(uint64_t)0; /* nothing before the start is counted, so nothing there can close a gap */
}

/* s in (base, base + HT_SEQ_WINDOW]: *d = s - base */
static int follows(int64_t s, int64_t base, int64_t *d)
{
    return !__builtin_sub_overflow(s, base, d) && *d > 0 && *d <= HT_SEQ_WINDOW;
}

int64_t ht_seq_track_push(struct ht_seq_track *t, int64_t seq)
{
    if (!t->started) {
        start_over(t, seq);
        return 0;
    }
    int64_t d;
    const int ok = !__builtin_sub_overflow(seq, t->hi, &d); /* else the two are 2^63 or more apart */
    if (!ok || d > HT_SEQ_MAX_JUMP || d <= -HT_SEQ_WINDOW) {
        int64_t dc;
        if (t->has_cand && follows(seq, t->cand, &dc)) { /* confirmed: the stream starts over */
            start_over(t, t->cand);
            t->seen = (t->seen << dc) | 1u;
            t->hi = seq;
            return dc - 1;
        }
        t->has_cand = 1;
        t->cand = seq;
        return 0;
    }
    t->has_cand = 0; /* the stream goes on: a held jump was a straggler or a forgery */
    if (d > 0) {
        t->seen = d >= HT_SEQ_WINDOW ? 1u : (t->seen << d) | 1u; /* the skipped ones: 0 bits */
        t->hi = seq;
        return d - 1;
    }
    if (d == 0)
        return 0;
    const uint64_t bit = (uint64_t)1 << (unsigned)(-d);
    if (t->seen & bit)
        return 0; /* a repeat */
    t->seen |= bit;
    return -1; /* late: it was counted as skipped */
}
