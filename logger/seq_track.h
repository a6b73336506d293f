/* seq_track: the loss on the bus, counted exactly from one stream's seq numbers (pure, no I/O).
 *
 * A stream's seqs arrive in order, with gaps (lost before the logger), late (a datagram overtaken
 * by a later one: it closes the gap it was counted in), repeated, or with a jump no loss explains
 * (the publisher restarted and counts from 0 again, or a datagram from another host says
 * anything). The gap count is exact for seqs that arrive at most HT_SEQ_WINDOW behind the highest
 * one. A jump of more than HT_SEQ_WINDOW either way is held until the next seq says what it was:
 * if the next seq follows it (within the window), a forward jump of at most HT_SEQ_MAX_JUMP was a
 * loss (counted then), anything else a restart of the stream there (nothing counted); if the next
 * seq follows the stream instead, the held one was a straggler or a forgery and is ignored. Any
 * int64 seq is safe (no overflow, no shift by 64 or more). */
#ifndef HT_SEQ_TRACK_H
#define HT_SEQ_TRACK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HT_SEQ_WINDOW 64          /* how far behind the highest seq a late one still closes its gap */
#define HT_SEQ_MAX_JUMP 1000000   /* a larger forward jump is a new stream, not a loss */

struct ht_seq_track {
    int64_t hi;    /* the highest seq of this stream (since it started over) */
    uint64_t seen; /* bit k: seq hi - k has arrived (or was before the stream began) */
    int started;
    int has_cand;
    int64_t cand;       /* a jump no loss explains, held until the next seq says what it was */
    int64_t n_restarts; /* times the stream started over (a jump that the next seq confirmed) */
};

/* One seq of the stream: returns how the gap count changes (the seqs skipped, >= 0; -1 for a late
 * one that closes a gap; 0 for a repeat or when the stream starts over). */
int64_t ht_seq_track_push(struct ht_seq_track *t, int64_t seq);

#ifdef __cplusplus
}
#endif
#endif
