/*
 * stats.c — the scene's counters (sg_scene_stats_get), published by each
 * transaction's end so that a poller never waits for a writer.
 */
#include <string.h>

#include "internal.h"
#include "slab.h"

/* A sequence count around the values (each an atomic: no data race, so
 * nothing for TSan to see, and a torn read is caught by the count): a
 * writer bumps gen to odd, stores, bumps it to even. */
void sgi_stats_publish(sg_scene *s)
{
	uint64_t g = atomic_load_explicit(&s->pub.gen, memory_order_relaxed), v[SGI_STATS_PUB];
	int i;
	v[0] = s->pools[SGI_K_NODE].live;
	v[1] = s->pools[SGI_K_PRIM].live;
	v[2] = s->pools[SGI_K_TEX].live;
	v[3] = s->pools[SGI_K_NODE].cap;
	v[4] = s->pools[SGI_K_PRIM].cap;
	v[5] = s->pools[SGI_K_TEX].cap;
	v[6] = s->commits;
	v[7] = atomic_load_explicit(&s->seq, memory_order_relaxed);
	atomic_store_explicit(&s->pub.gen, g + 1, memory_order_relaxed);
	atomic_thread_fence(memory_order_release);
	for (i = 0; i < SGI_STATS_PUB; i++)
		atomic_store_explicit(&s->pub.v[i], v[i], memory_order_relaxed);
	atomic_store_explicit(&s->pub.gen, g + 2, memory_order_release);
}

sg_status sg_scene_stats_get(sg_scene *s, sg_scene_stats *out)
{
	uint64_t g0, g1, v[SGI_STATS_PUB];
	int i;
	if (!s || !out)
		return sgi_err(SG_EINVAL, "sg_scene_stats_get: NULL argument");
	/* Kept from when the counters were read under the write lock (which a
	 * transaction of this thread already holds): the documented contract. */
	if (sgi_self()->txn || sgi_self()->rdepth)
		return sgi_err(SG_ESTATE, "sg_scene_stats_get: inside a transaction or reader section");
	/* The counters as of the last transaction's end, read without the write
	 * lock: a poller never waits behind an open transaction (nor, on mutex,
	 * behind frames).  A writer holds gen odd for eight stores: retry. */
	do {
		g0 = atomic_load_explicit(&s->pub.gen, memory_order_acquire);
		for (i = 0; i < SGI_STATS_PUB; i++)
			v[i] = atomic_load_explicit(&s->pub.v[i], memory_order_relaxed);
		atomic_thread_fence(memory_order_acquire);
		g1 = atomic_load_explicit(&s->pub.gen, memory_order_relaxed);
	} while ((g0 & 1) || g0 != g1);
	/* Only now: a refused call leaves the caller's out-parameter as it was
	 * (status.h); clearing it before the check broke that. */
	memset(out, 0, sizeof *out);
	out->nodes = v[0];
	out->prims = v[1];
	out->textures = v[2];
	out->node_slots = v[3];
	out->prim_slots = v[4];
	out->texture_slots = v[5];
	out->commits = v[6];
	out->seq = v[7];
	out->versions_live = atomic_load_explicit(&s->versions_live, memory_order_relaxed);
	pthread_mutex_lock(&s->rc.mtx);
	out->retired_pending = s->rc.retired - s->rc.processed;
	pthread_mutex_unlock(&s->rc.mtx);
	return SG_OK;
}

void sg_arena_stats_get(sg_arena_stats *out)
{
	if (!out)
		return;
	out->mapped = sgi_slab_mapped();
	out->used = sgi_slab_used();
}
