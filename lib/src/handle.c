/*
 * handle.c — the checks of handles, writer and reader side (handle.h).
 */
#include "kind.h"
#include "write.h"

sg_status sg_w_check(struct sg_txn *tx, int kind, uint64_t h, const char *fn, uint32_t *idx)
{
	struct sg_pool *p = &tx->s->pools[kind];
	uint32_t i = sg_handle_idx(h);
	struct sg_slot *sl;
	if (h == 0)
		return sg_err(SG_ESTALE, "%s: null %s handle", fn, sg_kinds[kind].name);
	if (i >= p->used)
		return sg_err(SG_ESTALE, "%s: %s handle names no slot", fn, sg_kinds[kind].name);
	sl = sg_pool_slot(p, i);
	/* Relaxed: only writers store generations, and we hold the write lock. */
	if (!sl->live || atomic_load_explicit(&sl->gen, memory_order_relaxed) != sg_handle_gen(h))
		return sg_err(SG_ESTALE, "%s: %s was destroyed", fn, sg_kinds[kind].name);
	*idx = i;
	return SG_OK;
}

uint64_t sg_w_handle(struct sg_txn *tx, int kind, uint32_t idx)
{
	struct sg_slot *sl = sg_pool_slot(&tx->s->pools[kind], idx);
	return sg_handle_make(idx, atomic_load_explicit(&sl->gen, memory_order_relaxed));
}

sg_status sg_r_check(const struct sg_ver *v, int kind, uint64_t h, const char *fn)
{
	if (h == 0)
		return sg_err(SG_ESTALE, "%s: null %s handle", fn, sg_kinds[kind].name);
	if (!v || v->dead || v->gen != sg_handle_gen(h))
		return sg_err(SG_ESTALE, "%s: %s handle is stale or invalid", fn, sg_kinds[kind].name);
	return SG_OK;
}
