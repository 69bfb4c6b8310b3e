/*
 * read.h — how the manager's getters read (read.c).
 *
 * A getter reads the caller's own open transaction if there is one (its
 * writes are visible to it), else its open reader section's snapshot, else
 * a fresh snapshot in a reader section of its own.  The public reader
 * sections (sg_read_begin/end, sg/txn.h) and the core's own for the
 * renderer (sgi_core_read_begin/end, internal.h) are defined there too.
 */
#ifndef SGI_READ_H
#define SGI_READ_H

#include "internal.h"

struct sgi_txn;

struct sgi_rd { sg_scene *s; struct sgi_txn *tx; uint64_t snap; int opened; };
sg_status sgi_r_enter(sg_scene *s, const char *fn, struct sgi_rd *rd);
void sgi_r_leave(struct sgi_rd *rd);
/* The version handle h names, checked (handle.h), or SG_ESTALE. */
sg_status sgi_r_get(struct sgi_rd *rd, int kind, uint64_t h, const char *fn, const struct sgi_ver **out);
const struct sgi_ver *sgi_r_idx(struct sgi_rd *rd, int kind, uint32_t idx);
uint64_t sgi_r_handle(struct sgi_rd *rd, int kind, uint32_t idx);

#endif
