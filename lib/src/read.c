/*
 * read.c — reader sections and the getters' access (read.h).  See sync.h
 * for why a snapshot taken here sees every commit before it and none
 * after.
 */
#include "write.h"

uint64_t sgi_core_read_begin(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	if (t->rdepth++ == 0) {
		t->rscene = s;
		sgi_sync_read_lock(s->sync);
		/* Acquire: pairs with the commit's store-release (sync.h). */
		t->rsnap = atomic_load_explicit(&s->seq, memory_order_acquire);
	}
	return t->rsnap;
}

void sgi_core_read_end(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	if (--t->rdepth == 0) {
		sgi_sync_read_unlock(s->sync);
		t->rscene = NULL;
	}
}

sg_status sg_read_begin(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	if (!s)
		return sgi_err(SG_EINVAL, "sg_read_begin: scene is NULL");
	if (t->txn)
		return sgi_err(SG_ESTATE, "sg_read_begin: inside a transaction");
	if (t->rdepth && t->rscene != s)
		return sgi_err(SG_ESTATE, "sg_read_begin: a reader section is open on another scene");
	sgi_core_read_begin(s);
	return SG_OK;
}

sg_status sg_read_end(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	if (!s)
		return sgi_err(SG_EINVAL, "sg_read_end: scene is NULL");
	if (!t->rdepth || t->rscene != s)
		return sgi_err(SG_ESTATE, "sg_read_end: no reader section open on this scene");
	sgi_core_read_end(s);
	return SG_OK;
}

uint64_t sg_read_seq(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	if (s && t->rdepth && t->rscene == s)
		return t->rsnap;
	return s ? atomic_load_explicit(&s->seq, memory_order_acquire) : 0;
}

sg_status sgi_r_enter(sg_scene *s, const char *fn, struct sgi_rd *rd)
{
	struct sgi_thread *t = sgi_self();
	memset(rd, 0, sizeof *rd);
	if (!s)
		return sgi_err(SG_EINVAL, "%s: scene is NULL", fn);
	rd->s = s;
	if (t->txn) {
		if (t->txn->s != s)
			return sgi_err(SG_ESTATE, "%s: a transaction is open on another scene", fn);
		rd->tx = t->txn;
		return SG_OK;
	}
	if (t->rdepth && t->rscene != s)
		return sgi_err(SG_ESTATE, "%s: a reader section is open on another scene", fn);
	rd->opened = 1;
	rd->snap = sgi_core_read_begin(s);
	return SG_OK;
}

void sgi_r_leave(struct sgi_rd *rd)
{
	if (rd->opened)
		sgi_core_read_end(rd->s);
}

const struct sgi_ver *sgi_r_idx(struct sgi_rd *rd, int kind, uint32_t idx)
{
	if (rd->tx)
		return sgi_w_peek(rd->tx, kind, idx);
	return sgi_read_ver(rd->s, kind, idx, rd->snap);
}

uint64_t sgi_r_handle(struct sgi_rd *rd, int kind, uint32_t idx)
{
	const struct sgi_ver *v = sgi_r_idx(rd, kind, idx);
	return v ? sgi_handle_make(idx, v->gen ? v->gen
	                                      : atomic_load_explicit(&sgi_pool_slot(&rd->s->pools[kind], idx)->gen,
	                                                             memory_order_relaxed))
	         : 0;
}

sg_status sgi_r_get(struct sgi_rd *rd, int kind, uint64_t h, const char *fn, const struct sgi_ver **out)
{
	const struct sgi_ver *v;
	sg_status st;
	if (rd->tx) {
		uint32_t idx;
		if ((st = sgi_w_check(rd->tx, kind, h, fn, &idx)))
			return st;
		*out = sgi_w_peek(rd->tx, kind, idx);
		return SG_OK;
	}
	v = h ? sgi_read_ver(rd->s, kind, sgi_handle_idx(h), rd->snap) : NULL;
	if ((st = sgi_r_check(v, kind, h, fn)))
		return st;
	*out = v;
	return SG_OK;
}
