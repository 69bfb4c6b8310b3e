/*
 * handle.c — the checks of handles, writer and reader side (handle.h).
 */
#include "kind.h"
#include "write.h"

sg_status sgi_w_check(struct sgi_txn *tx, int kind, uint64_t h, const char *fn, uint32_t *idx)
{
	struct sgi_pool *p = &tx->s->pools[kind];
	uint32_t i = sgi_handle_idx(h);
	struct sgi_slot *sl;
	if (h == 0)
		return sgi_err(SG_ESTALE, "%s: null %s handle", fn, sgi_kinds[kind].name);
	if (i >= p->used)
		return sgi_err(SG_ESTALE, "%s: %s handle names no slot", fn, sgi_kinds[kind].name);
	sl = sgi_pool_slot(p, i);
	/* Relaxed: only writers store generations, and we hold the write lock. */
	if (!sl->live || atomic_load_explicit(&sl->gen, memory_order_relaxed) != sgi_handle_gen(h))
		return sgi_err(SG_ESTALE, "%s: %s was destroyed", fn, sgi_kinds[kind].name);
	*idx = i;
	return SG_OK;
}

uint64_t sgi_w_handle(struct sgi_txn *tx, int kind, uint32_t idx)
{
	struct sgi_slot *sl = sgi_pool_slot(&tx->s->pools[kind], idx);
	return sgi_handle_make(idx, atomic_load_explicit(&sl->gen, memory_order_relaxed));
}

sg_status sgi_r_check(const struct sgi_ver *v, int kind, uint64_t h, const char *fn)
{
	if (h == 0)
		return sgi_err(SG_ESTALE, "%s: null %s handle", fn, sgi_kinds[kind].name);
	if (!v || v->dead || v->gen != sgi_handle_gen(h))
		return sgi_err(SG_ESTALE, "%s: %s handle is stale or invalid", fn, sgi_kinds[kind].name);
	return SG_OK;
}
