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

/* hi moves forward by d >= 1 to seq: the d - 1 seqs between are skipped (0 bits) */
static int64_t advance(struct ht_seq_track *t, int64_t seq, int64_t d)
{
    t->seen = d >= HT_SEQ_WINDOW ? 1u : (t->seen << d) | 1u;
    t->hi = seq;
    return d - 1;
}

int64_t ht_seq_track_push(struct ht_seq_track *t, int64_t seq)
{
    if (!t->started) {
        start_over(t, seq);
        return 0;
    }
    int64_t d;
    const int ok = !__builtin_sub_overflow(seq, t->hi, &d); /* else the two are 2^63 or more apart */
    if (!ok || d > HT_SEQ_WINDOW || d <= -HT_SEQ_WINDOW) {
        /* a jump: held until the next seq says what it was */
        int64_t dc;
        if (t->has_cand && follows(seq, t->cand, &dc)) {
            int64_t dj;
            int64_t gaps = 0;
            if (!__builtin_sub_overflow(t->cand, t->hi, &dj) && dj > 0 && dj <= HT_SEQ_MAX_JUMP) {
                gaps = advance(t, t->cand, dj); /* confirmed: a loss of dj - 1, then the stream goes on */
            } else {
                start_over(t, t->cand); /* confirmed: the stream starts over there */
            }
            t->has_cand = 0;
            return gaps + advance(t, seq, dc);
        }
        t->has_cand = 1;
        t->cand = seq;
        return 0;
    }
    t->has_cand = 0; /* the stream goes on: a held jump was a straggler or a forgery */
    if (d > 0)
        return advance(t, seq, d);
    if (d == 0)
        return 0;
    const uint64_t bit = (uint64_t)1 << (unsigned)(-d);
    if (t->seen & bit)
        return 0; /* a repeat */
    t->seen |= bit;
    return -1; /* late: it was counted as skipped */
}
