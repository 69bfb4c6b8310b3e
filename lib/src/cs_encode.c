/*
 * cs_encode.c — a transaction as a change set (the format: changeset.h).
 * txn.c calls it at commit and abort; it calls nothing of the writer API.
 */
#include <stdlib.h>

#include "changeset.h"
#include "kind.h"
#include "props_intern.h"
#include "write.h"

static int put(struct sgi_cs *cs, const void *p, size_t n)
{
	if (cs->failed)
		return -1;
	if (cs->len + n > cs->cap) {
		size_t nc = cs->cap ? cs->cap : 256;
		unsigned char *nb;
		while (nc < cs->len + n)
			nc *= 2;
		if (!(nb = sgi_realloc(cs->buf, nc))) {
			cs->failed = 1;
			return -1;
		}
		cs->buf = nb;
		cs->cap = nc;
	}
	if (n && p)
		memcpy(cs->buf + cs->len, p, n);
	else if (n) /* p NULL: n zeros */
		memset(cs->buf + cs->len, 0, n);
	cs->len += n;
	return 0;
}

static int put_u32(struct sgi_cs *cs, uint32_t v) { return put(cs, &v, sizeof v); }
static int put_u8(struct sgi_cs *cs, uint8_t v) { return put(cs, &v, 1); }

static int put_blob(struct sgi_cs *cs, const struct sgi_blob *b, const struct sgi_blob *cur)
{
	if (!b)
		return put_u8(cs, REF_NONE);
	if (b == cur)
		return put_u8(cs, REF_SAME);
	return put_u8(cs, REF_INLINE) | put_u32(cs, b->count) | put_u32(cs, b->elem) |
	       put(cs, b->data, (size_t)b->count * b->elem);
}

/* An id list travels as what changed (ids.c's diff: the leaves both
 * versions share are skipped), so adding a child to a group of 100k sends
 * one entry, not the list. */
struct diffw { struct sgi_cs *cs; uint32_t n; int pass; };
static int diff_rm(void *arg, uint64_t key)
{
	struct diffw *d = arg;
	if (d->pass)
		return 0;
	d->n++;
	return put(d->cs, &key, sizeof key);
}
static int diff_add(void *arg, uint32_t id, uint64_t key)
{
	struct diffw *d = arg;
	if (!d->pass)
		return 0;
	d->n++;
	return put_u32(d->cs, id) | put(d->cs, &key, sizeof key);
}

static int put_ids(struct sgi_cs *cs, const struct sgi_ids *t, const struct sgi_ids *cur)
{
	int pass;
	if (!t)
		return put_u8(cs, REF_NONE);
	if (t == cur)
		return put_u8(cs, REF_SAME);
	if (put_u8(cs, REF_DIFF))
		return -1;
	/* Removed keys, then appended entries: two walks, one count each. */
	for (pass = 0; pass < 2; pass++) {
		struct diffw d = {cs, 0, pass};
		size_t at = cs->len;
		if (put_u32(cs, 0) || sgi_ids_diff(cur, t, diff_rm, diff_add, &d) || cs->failed)
			return -1;
		memcpy(cs->buf + at, &d.n, sizeof d.n);
	}
	return 0;
}

static int put_params(struct sgi_cs *cs, const struct sgi_params *p, const struct sgi_params *cur)
{
	if (!p)
		return put_u8(cs, REF_NONE);
	if (p == cur)
		return put_u8(cs, REF_SAME);
	return put_u8(cs, REF_INLINE) | put(cs, p, sizeof *p);
}

/* A node's out-of-line block as a parameter block travels; its
 * callbacks' bytes are sent but never used (repl.c keeps the replica's). */
static int put_node_ext(struct sgi_cs *cs, const struct sgi_node_ext *x, const struct sgi_node_ext *cur)
{
	if (!x)
		return put_u8(cs, REF_NONE);
	if (x == cur)
		return put_u8(cs, REF_SAME);
	return put_u8(cs, REF_INLINE) | put(cs, x, sgi_node_ext_desc.size);
}

/* A node's props: the packing, which the replica interns (repl.c). */
static int put_props(struct sgi_cs *cs, const struct sgi_props_blk *b, const struct sgi_props_blk *cur)
{
	if (!b)
		return put_u8(cs, REF_NONE);
	if (b == cur) /* interned: the same props are the same block */
		return put_u8(cs, REF_SAME);
	return put_u8(cs, REF_INLINE) | put(cs, &b->p, b->len);
}

/* The version's bytes, its kind's size (the reader needs no length
 * before it), then each reference in its kind's order (kind.h). */
static int put_body(struct sgi_cs *cs, const struct sgi_ver *v, const struct sgi_ver *cur)
{
	const struct sgi_kind_desc *d = &sgi_kinds[v->kind];
	int r = put(cs, v, d->size), i;
	for (i = 0; i < d->nrefs; i++) {
		const struct sgi_ref_field *f = &d->refs[i];
		const void *x = sgi_ref_get(v, f), *c = cur ? sgi_ref_get(cur, f) : NULL;
		if (f->type == SGI_REF_BLOB)
			r |= put_blob(cs, x, c);
		else if (f->type == SGI_REF_PARAMS)
			r |= put_params(cs, x, c);
		else if (f->type == SGI_REF_NODE_EXT)
			r |= put_node_ext(cs, x, c);
		else if (f->type == SGI_REF_PROPS)
			r |= put_props(cs, x, c);
		else
			r |= put_ids(cs, x, c);
	}
	return r;
}

/* A record's head (changeset.h): kind, created, dead, a pad byte, the
 * slot's index, its generation now, its flags. */
static void put_head(struct sgi_cs *cs, uint8_t kind, uint8_t created, uint8_t dead, uint32_t idx,
                     struct sgi_slot *sl, uint32_t flags)
{
	put_u8(cs, kind);
	put_u8(cs, created);
	put_u8(cs, dead);
	put_u8(cs, 0);
	put_u32(cs, idx);
	put_u32(cs, atomic_load_explicit(&sl->gen, memory_order_relaxed));
	put_u32(cs, flags);
}

static void cs_begin(struct sgi_cs *cs, int committed)
{
	sgi_cs_free(cs);
	cs->committed = committed;
	put_u32(cs, SGI_CS_MAGIC);
	put_u32(cs, (uint32_t)committed);
	put_u32(cs, 0);
}

static void cs_count(struct sgi_cs *cs, uint32_t n)
{
	if (!cs->failed)
		memcpy(cs->buf + 8, &n, sizeof n);
}

int sgi_cs_encode_commit(struct sgi_txn *tx, struct sgi_cs *cs)
{
	uint32_t n = 0;
	size_t i;
	cs_begin(cs, 1);
	for (i = 0; i < tx->n; i++) {
		struct sgi_slot *sl = sgi_pool_slot(&tx->s->pools[tx->t[i].kind], tx->t[i].idx);
		const struct sgi_ver *v = sl->pending;
		const struct sgi_ver *cur =
			sl->created ? NULL
			            : atomic_load_explicit(sgi_pool_head(&tx->s->pools[tx->t[i].kind], tx->t[i].idx),
			                                   memory_order_relaxed);
		if (!v)
			continue;
		put_head(cs, tx->t[i].kind, sl->created, v->dead, tx->t[i].idx, sl, sl->flags);
		if (!v->dead)
			put_body(cs, v, cur);
		n++;
	}
	cs_count(cs, n);
	return cs->failed ? -1 : 0;
}

/* An aborted transaction changed one thing other processes must know: the
 * generations of the slots it created and gave back.  Burnt generations
 * keep a handle from an aborted transaction stale on every replica. */
void sgi_cs_encode_abort(struct sgi_txn *tx, struct sgi_cs *cs)
{
	uint32_t n = 0;
	size_t i;
	cs_begin(cs, 0);
	for (i = 0; i < tx->n; i++) {
		struct sgi_slot *sl = sgi_pool_slot(&tx->s->pools[tx->t[i].kind], tx->t[i].idx);
		if (!sl->created)
			continue;
		put_head(cs, tx->t[i].kind, 1, 1, tx->t[i].idx, sl, 0);
		n++;
	}
	cs_count(cs, n);
	if (!n)
		sgi_cs_free(cs);
}

void sgi_cs_free(struct sgi_cs *cs)
{
	sgi_free(cs->buf);
	memset(cs, 0, sizeof *cs);
}

