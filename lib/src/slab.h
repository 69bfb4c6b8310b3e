/*
 * slab.h — the arena node versions live in: chunks of 2 MiB, aligned to
 * 2 MiB and advised as transparent huge pages, carved into blocks of
 * SGI_SLAB_BLOCK bytes.  The recycle bin of node versions (recycle.h) is
 * its free list: a block is carved once and from then on goes between the
 * bin and its user, never to free().
 *
 * Why not malloc: a 128-byte version from aligned_alloc(64) costs malloc
 * 144 bytes (its header) and sits 128-192 bytes after the one allocated
 * before it (the alignment's gap), so a view of a million leaves strides
 * up to 1.5x the memory it reads, over 4 KiB pages whose TLB misses it
 * pays every few leaves.  Blocks of a chunk are 128 bytes apart in
 * allocation order, which for a built scene is traversal order, and a
 * chunk is one huge page where the kernel grants it.  Measured (rcu,
 * 1M leaves of the benchmark scene, side by side with malloc's versions):
 * view 27 ns per visible leaf against 45-49, build 1.5 s against 2.8
 * (fewer page faults); docs/design.md "Memory per node".
 *
 * Chunks are the process's, like the bins, and go back to the kernel only
 * when no block is live (sg_scene_destroy of the last scene, through
 * sgi_recycle_drain): until then the arena keeps its peak, as a malloc
 * arena with the library's trim threshold does.
 */
#ifndef SGI_SLAB_H
#define SGI_SLAB_H

#include <stddef.h>

#define SGI_SLAB_BLOCK 128u
#define SGI_SLAB_CHUNK (2u << 20)

/* A block never handed out before (zeroed, on 128 bytes), counted live;
 * NULL when the kernel gives no chunk or the fault injector fails it. */
void *sgi_slab_carve(void);
/* Counts a block taken from the bin live again; the caller holds the
 * bin's pop lock. */
void sgi_slab_hold(void);
/* Counts a block given back to the bin not live; after its push. */
void sgi_slab_drop(void);
/* With the bin's pop lock held: when no block is live, calls forget(arg)
 * (the bin lets go of its blocks), unmaps every chunk and returns 1;
 * otherwise changes nothing and returns 0. */
int sgi_slab_release_idle(void (*forget)(void *), void *arg);
/* Bytes mapped for chunks now, and in live blocks (sg_arena_stats_get). */
size_t sgi_slab_mapped(void);
size_t sgi_slab_used(void);

#endif
