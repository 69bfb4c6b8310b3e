/*
 * read.h — how the manager's getters read (read.c).
 *
 * A getter reads the caller's own open transaction if there is one (its
 * writes are visible to it), else its open reader section's snapshot, else
 * a fresh snapshot in a reader section of its own.  The public reader
 * sections (sg_read_begin/end, sg/txn.h) and the core's own for the
 * renderer (sg_core_read_begin/end, internal.h) are defined there too.
 */
#ifndef SG_READ_H
#define SG_READ_H

#include "internal.h"

struct sg_txn;

struct sg_rd { sg_scene *s; struct sg_txn *tx; uint64_t snap; int opened; };
sg_status sg_r_enter(sg_scene *s, const char *fn, struct sg_rd *rd);
void sg_r_leave(struct sg_rd *rd);
/* The version handle h names, checked (handle.h), or SG_ESTALE. */
sg_status sg_r_get(struct sg_rd *rd, int kind, uint64_t h, const char *fn, const struct sg_ver **out);
const struct sg_ver *sg_r_idx(struct sg_rd *rd, int kind, uint32_t idx);
uint64_t sg_r_handle(struct sg_rd *rd, int kind, uint32_t idx);

#endif
