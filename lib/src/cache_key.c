/*
 * cache_key.c — generation and assignment of context cache keys (see
 * cache_key.h for the whole concept).
 */
#include <stdatomic.h>

#include "cache_key.h"
#include "internal.h"

/*
 * One counter for every backend.  The paper guards its counter with a
 * mutex because any thread may ask for a key; here only commit() asks,
 * under its scene's write lock, but writers of different scenes commit at
 * once, so the counter must still be safe across threads.  A relaxed
 * fetch_add is unique and increasing without a lock, which is all a key
 * promises; no other order is needed, because a key reaches a pipe only
 * inside a version, whose store-release publishes it.  The baseline
 * (mutex) backend used to keep the paper's mutex-protected counter; it was
 * the same promise at the price of a lock per key, and measured nothing of
 * the reader/writer policy that backend exists to show, so every backend
 * now shares this one.
 */
static _Atomic uint64_t key_counter;

sgi_cache_key sgi_cache_key_next(void)
{
	return atomic_fetch_add_explicit(&key_counter, 1, memory_order_relaxed) + 1;
}

void sgi_cache_key_assign(int kind, struct sgi_ver *v, uint32_t flags)
{
	if (kind == SGI_K_PRIM && (flags & SGI_CH_DATA))
		SGI_PRIM(v)->key = sgi_cache_key_next();
	if (kind == SGI_K_TEX) {
		if (flags & SGI_CH_TEXID)
			SGI_TEX(v)->key_id = sgi_cache_key_next();
		if (flags & SGI_CH_DATA)
			SGI_TEX(v)->key_data = sgi_cache_key_next();
	}
}
