/*
 * scene.c — the component manager's life cycle (paper 4.2).
 */
#include <stdlib.h>

#include "internal.h"
#include "recycle.h"

void sg_scene_config_default(sg_scene_config *cfg)
{
	sg_pool_config d = {.initial = 1024, .block = 1024, .max = SG_POOL_SLOT_LIMIT, .grow = 1};
	if (!cfg)
		return;
	cfg->nodes = cfg->prims = cfg->textures = d;
}

const char *sg_backend_name(void) { return sgi_sync_name(); }

/* The one promise backends differ in today: the renderer asks the same
 * question (pipe.c) before it renders a frame. */
unsigned sg_backend_caps(void) { return sgi_sync_frame_exclusive() ? 0u : SG_CAP_WRITERS_OVERLAP_READERS; }

static sg_status check_pool(const sg_pool_config *p, const char *what)
{
	if (p->max == 0 || p->initial > p->max ||
	    p->max > (uint64_t)SGI_SLOT_BLOCK * SGI_POOL_MAX_BLOCKS || (p->grow && p->block == 0))
		return sgi_err(SG_EINVAL, "sg_scene_create: bad %s pool configuration", what);
	return SG_OK;
}

sg_status sg_scene_create(const sg_scene_config *cfg, sg_scene **out)
{
	static _Atomic unsigned next_tag;
	sg_scene_config d;
	sg_scene *s;
	sg_status st;
	uint8_t tag;
	int k;
	if (!out)
		return sgi_err(SG_EINVAL, "sg_scene_create: out is NULL");
	if (!cfg) {
		sg_scene_config_default(&d);
		cfg = &d;
	}
	if ((st = check_pool(&cfg->nodes, "node")) || (st = check_pool(&cfg->prims, "primitive")) ||
	    (st = check_pool(&cfg->textures, "texture")))
		return st;
	s = sgi_calloc(1, sizeof *s);
	if (!s)
		return sgi_err(SG_ENOMEM, "sg_scene_create");
	atomic_init(&s->seq, 1);
	tag = (uint8_t)(atomic_fetch_add(&next_tag, 1) % 255 + 1); /* 1..255 */
	atomic_init(&s->versions_live, 0);
	atomic_init(&s->pipes, 0);
	if (sgi_sync_create(&s->sync) != 0)
		goto fail_free;
	for (k = 0; k < SGI_K_COUNT; k++) {
		const sg_pool_config *pc = k == SGI_K_NODE ? &cfg->nodes : k == SGI_K_PRIM ? &cfg->prims : &cfg->textures;
		if (sgi_pool_init(&s->pools[k], k, pc, tag) != 0)
			goto fail_pools;
	}
	if (pthread_mutex_init(&s->lock_mtx, NULL) != 0)
		goto fail_pools;
	if (pthread_cond_init(&s->lock_cond, NULL) != 0)
		goto fail_lock;
	if (sgi_reclaim_start(s) != 0)
		goto fail_cond;
	sgi_stats_publish(s);
	*out = s;
	return SG_OK;
fail_cond:
	pthread_cond_destroy(&s->lock_cond);
fail_lock:
	pthread_mutex_destroy(&s->lock_mtx);
fail_pools:
	while (k-- > 0)
		sgi_pool_fini(&s->pools[k]);
	sgi_sync_destroy(s->sync);
fail_free:
	sgi_free(s);
	return sgi_err(SG_ENOMEM, "sg_scene_create: out of memory or threads");
}

sg_status sg_scene_destroy(sg_scene *s)
{
	int k;
	uint32_t i;
	if (!s)
		return SG_OK;
	if (atomic_load(&s->pipes) != 0)
		return sgi_err(SG_EBUSY, "sg_scene_destroy: pipes are still attached");
	if (sgi_self()->txn || sgi_self()->rdepth)
		return sgi_err(SG_ESTATE, "sg_scene_destroy: inside a transaction or reader section");
	/* The reclaimer drains everything retired before it stops (no pins can
	 * be held: pipes are gone). */
	sgi_reclaim_stop(s);
	for (k = 0; k < SGI_K_COUNT; k++) {
		struct sgi_pool *p = &s->pools[k];
		/* Every superseded version was retired and is freed; only heads
		 * remain, and their older links dangle: free heads alone. */
		for (i = 0; i < p->used; i++) {
			sgi_ver_free(atomic_load_explicit(sgi_pool_head(p, i), memory_order_relaxed));
		}
		sgi_pool_fini(p);
	}
	pthread_cond_destroy(&s->lock_cond);
	pthread_mutex_destroy(&s->lock_mtx);
	sgi_sync_destroy(s->sync);
	for (i = 0; i < s->nheld; i++)
		sgi_life_unref(s->held[i].life);
	sgi_free(s->held);
	sgi_free(s);
	/* The bins are the process's: what this scene's commits left there
	 * goes back to malloc, as its versions did (another scene's writer
	 * only misses once). */
	sgi_recycle_drain();
	return SG_OK;
}
