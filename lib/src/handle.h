/*
 * handle.h — handles (sg_node, sg_prim, sg_texture ids): their encoding,
 * the generations that make them values, and the checks every call makes.
 *
 * A handle names a slot and a generation.  A slot's generation changes each
 * time the slot is handed out again, so a handle to a destroyed object
 * never matches its slot's next tenant and answers SG_ESTALE (sg/scene.h).
 */
#ifndef SGI_HANDLE_H
#define SGI_HANDLE_H

#include <stdint.h>

#include "sg/status.h"

/* Encoding: low 32 bits slot+1, high 32 bits generation, so that the
 * all-zero handle is the null one. */
static inline uint64_t sgi_handle_make(uint32_t idx, uint32_t gen)
{
	return ((uint64_t)gen << 32) | (uint64_t)(idx + 1);
}
static inline uint32_t sgi_handle_idx(uint64_t h) { return (uint32_t)h - 1; }
static inline uint32_t sgi_handle_gen(uint64_t h) { return (uint32_t)(h >> 32); }

/* The generation a slot takes when handed out again (pool.c): the scene's
 * tag (high 8 bits, never 0) and a reuse count (low 24).  A handle from
 * another scene answers SG_ESTALE instead of reaching this scene's object
 * in the same slot (unless 256 scenes apart), and generation 0 — the
 * all-zero handle — never exists.  Replicas share a tag (repl.h), so their
 * handles are equal. */
static inline uint32_t sgi_handle_next_gen(uint32_t gen, uint8_t tag)
{
	return (uint32_t)tag << 24 | ((gen + 1) & 0xFFFFFFu);
}

struct sgi_txn;
struct sgi_ver;

/* Writer side: SG_OK and the slot if h names a live object of `kind` as
 * the open transaction sees it; SG_ESTALE with a message naming fn
 * otherwise. */
sg_status sgi_w_check(struct sgi_txn *tx, int kind, uint64_t h, const char *fn, uint32_t *idx);
/* The handle of slot idx's object as the transaction sees it. */
uint64_t sgi_w_handle(struct sgi_txn *tx, int kind, uint32_t idx);

/* Reader side: SG_OK if v — what a snapshot holds at h's slot, or NULL —
 * is the live object h names; SG_ESTALE with a message otherwise. */
sg_status sgi_r_check(const struct sgi_ver *v, int kind, uint64_t h, const char *fn);

#endif
