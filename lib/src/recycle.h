/*
 * recycle.h — bins of freed blocks that writers take back instead of
 * calling malloc: the blocks a commit copies every time (full id-list
 * nodes, node versions), which the reclaimer frees in its own thread.
 *
 * Why not malloc alone: glibc serves these sizes from the writer's arena
 * (a 1.3 KB list node is past its per-thread cache), and free() from the
 * reclaimer's thread takes that arena's lock.  Writer and reclaimer then
 * meet on the lock at every commit: perf put a quarter of a sustained
 * edit loop's cycles in futex wakes and waits, and as much again in
 * malloc's chunk splitting and merging.  A bin is a lock-free stack that
 * any thread pushes onto and one thread at a time pops from, so neither
 * side ever waits for the other.
 *
 * A bin holds at most SGI_RECYCLE_CAP blocks (past that, put frees), so
 * it keeps what one burst of commits releases, not a heap of its own; the
 * bins are the process's, shared by every scene, and sg_scene_destroy
 * empties them.  The exception is the bin of node versions: it is the free
 * list of their arena (slab.h), holds without a cap, and empties only
 * when no version is live, when the arena unmaps its chunks.
 */
#ifndef SGI_RECYCLE_H
#define SGI_RECYCLE_H

#include <stddef.h>

enum sgi_bin {
	SGI_BIN_IDS_LEAF,        /* full id-list nodes, by shape (ids.c) */
	SGI_BIN_IDS_INNER,
	SGI_BIN_IDS_LEAF_BOXED,
	SGI_BIN_IDS_INNER_BOXED,
	SGI_BIN_NODE_VER,        /* node versions (ver.c), on cache lines */
	SGI_BIN_COUNT
};

#define SGI_RECYCLE_CAP 256

/* A block of bin b's size (bytes, the same on every call for one bin):
 * one the bin holds, or a new one.  Counts as an allocation for the fault
 * injector either way; NULL when out of memory. */
void *sgi_recycle_get(enum sgi_bin b, size_t bytes);
/* Gives p, a block of bin b of bytes (as got), back: into the bin, or to
 * free() if full (never for node versions: the arena's). */
void sgi_recycle_put(enum sgi_bin b, void *p, size_t bytes);
/* Frees every block the bins hold; the node versions' bin and arena go
 * only when no version is live (slab.h). */
void sgi_recycle_drain(void);
/* How many blocks bin b holds (exact when no thread is using it, never
 * above SGI_RECYCLE_CAP but for node versions): for tests. */
long sgi_recycle_held(enum sgi_bin b);

#endif
