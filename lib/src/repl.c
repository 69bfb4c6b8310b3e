/*
 * repl.c — change sets on a replica: applying one, and the digest that
 * tells whether replicas are equal.  repl.h has the argument, changeset.h
 * the format; the encoding is cs_encode.c's.
 */
#include <stdlib.h>

#include "changeset.h"
#include "kind.h"
#include "props_intern.h"
#include "write.h"

sg_status sgi_repl_attach(sg_scene *s, const struct sgi_repl_ops *ops, void *arg, uint8_t tag)
{
	int k;
	if (!s)
		return sgi_err(SG_EINVAL, "sgi_repl_attach: scene is NULL");
	if (ops) {
		for (k = 0; k < SGI_K_COUNT; k++)
			if (s->pools[k].used)
				return sgi_err(SG_ESTATE, "sgi_repl_attach: the scene has objects already; "
				                         "attach a new scene, before any writer call");
		if (!tag)
			return sgi_err(SG_EINVAL, "sgi_repl_attach: tag 0 is no scene's");
		for (k = 0; k < SGI_K_COUNT; k++)
			s->pools[k].tag = tag;
	}
	s->repl = ops;
	s->repl_arg = arg;
	return SG_OK;
}

/* ------------------------------------------------------------- decoding */
struct rd { const unsigned char *p, *end; int bad; uint64_t maxkey; };

static const void *get(struct rd *r, size_t n)
{
	const void *p = r->p;
	if (r->bad || (size_t)(r->end - r->p) < n) {
		r->bad = 1;
		return NULL;
	}
	r->p += n;
	return p;
}

static uint32_t get_u32(struct rd *r)
{
	const void *p = get(r, 4);
	uint32_t v = 0;
	if (p)
		memcpy(&v, p, 4);
	return v;
}

static uint8_t get_u8(struct rd *r)
{
	const uint8_t *p = get(r, 1);
	return p ? *p : 0;
}

/* 0 on success; -1 malformed; -2 out of memory. */
static int get_blob(struct rd *r, struct sgi_blob **out, struct sgi_blob *cur)
{
	uint8_t code = get_u8(r);
	uint32_t count, elem;
	const void *data;
	*out = NULL;
	if (code == REF_NONE)
		return r->bad ? -1 : 0;
	if (code == REF_SAME) {
		if (!cur)
			return -1;
		*out = sgi_blob_ref(cur);
		return 0;
	}
	if (code != REF_INLINE)
		return -1;
	count = get_u32(r);
	elem = get_u32(r);
	if (r->bad || elem == 0 || elem > 64 || (uint64_t)count * elem > (uint64_t)(r->end - r->p))
		return -1;
	data = get(r, (size_t)count * elem);
	return (*out = sgi_blob_copy(data, count, elem)) ? 0 : -2;
}

static uint64_t get_u64(struct rd *r)
{
	const void *p = get(r, 8);
	uint64_t v = 0;
	if (p)
		memcpy(&v, p, 8);
	return v;
}

/* An id list: the current version's with the change applied (put_ids).
 * Removed keys must be there and appended ones above every key. */
static int get_ids(struct rd *r, struct sgi_ids **out, struct sgi_ids *cur, int boxed)
{
	uint8_t code = get_u8(r);
	uint32_t n, i, id;
	struct sgi_ids *t, *nt;
	uint64_t key;
	*out = NULL;
	if (code == REF_NONE)
		return r->bad ? -1 : 0;
	if (code == REF_SAME) {
		if (!cur)
			return -1;
		*out = sgi_ids_ref(cur);
		return 0;
	}
	if (code != REF_DIFF)
		return -1;
	t = sgi_ids_ref(cur);
	n = get_u32(r);
	for (i = 0; i < n && !r->bad; i++) {
		int e = sgi_ids_remove(t, get_u64(r), &nt);
		if (e || r->bad) {
			sgi_ids_unref(t);
			return e < 0 ? -2 : -1;
		}
		sgi_ids_unref(t);
		t = nt;
	}
	n = get_u32(r);
	for (i = 0; i < n && !r->bad; i++) {
		id = get_u32(r);
		key = get_u64(r);
		if (r->bad || (t && key <= sgi_ids_last_key(t))) {
			sgi_ids_unref(t);
			return -1;
		}
		if (sgi_ids_append(t, id, key, boxed, &nt)) {
			sgi_ids_unref(t);
			return -2;
		}
		sgi_ids_unref(t);
		t = nt;
		if (key > r->maxkey)
			r->maxkey = key;
	}
	if (r->bad) {
		sgi_ids_unref(t);
		return -1;
	}
	*out = t;
	return 0;
}

static int get_params(struct rd *r, struct sgi_params **out, struct sgi_params *cur)
{
	uint8_t code = get_u8(r);
	const void *data;
	*out = NULL;
	if (code == REF_NONE)
		return r->bad ? -1 : 0;
	if (code == REF_SAME) {
		if (!cur)
			return -1;
		atomic_fetch_add_explicit(&cur->refs, 1, memory_order_relaxed);
		*out = cur;
		return 0;
	}
	if (code != REF_INLINE || !(data = get(r, sizeof **out)))
		return -1;
	if (!(*out = sgi_malloc(sizeof **out)))
		return -2;
	memcpy(*out, data, sizeof **out);
	atomic_init(&(*out)->refs, 1);
	return 0;
}

/* A node's out-of-line block (cs_encode.c), with the replica's own
 * per-process fields: those of cur, its current version's block (NULL:
 * none).  n is the version being decoded: where a block must be made for
 * those fields alone, its translation comes from n's col (internal.h). */
static int get_node_ext(struct rd *r, struct sgi_node_ext **out, struct sgi_node_ext *cur,
                        const struct sgi_node_ver *n)
{
	const struct sgi_kind_desc *d = &sgi_node_ext_desc;
	const struct sgi_node_ext *own = cur ? cur : &sgi_node_ext_none;
	uint8_t code = get_u8(r);
	const void *data;
	struct sgi_node_ext *x;
	int i, mine = 0;
	*out = NULL;
	for (i = 0; i < d->nlocal; i++)
		mine |= *(void *const *)((const char *)own + d->local[i]) != NULL;
	if (code == REF_NONE) {
		if (!mine)
			return r->bad ? -1 : 0;
		data = &sgi_node_ext_none; /* defaults, and this process's callbacks */
	} else if (code == REF_SAME) {
		if (!cur)
			return -1;
		atomic_fetch_add_explicit(&cur->refs, 1, memory_order_relaxed);
		*out = cur;
		return 0;
	} else if (code != REF_INLINE || !(data = get(r, d->size)))
		return -1;
	if (!(x = sgi_malloc_lines(d->size)))
		return -2;
	memcpy(x, data, d->size);
	atomic_init(&x->refs, 1);
	if (code == REF_NONE) /* the defaults, but T */
		sgi_node_ext_take_col(x, n->col);
	for (i = 0; i < d->nlocal; i++)
		memcpy((char *)x + d->local[i], (const char *)own + d->local[i], sizeof(void *));
	*out = x;
	return 0;
}

/* A packing's set mask as a change set may carry it: some bit, and none
 * past SG_PROP_ALL (no setter makes others). */
static int props_mask_ok(uint32_t set) { return set && !(set & ~(uint32_t)SG_PROP_ALL); }

/* A node's props (cs_encode.c): a packing, interned here. */
static int get_props(struct rd *r, struct sgi_props_blk **out, struct sgi_props_blk *cur)
{
	uint8_t code = get_u8(r);
	const unsigned char *p;
	uint32_t set, len;
	*out = NULL;
	if (code == REF_NONE)
		return r->bad ? -1 : 0;
	if (code == REF_SAME) {
		if (!cur)
			return -1;
		sgi_props_ref(cur);
		*out = cur;
		return 0;
	}
	if (code != REF_INLINE || !(p = get(r, 4)))
		return -1;
	memcpy(&set, p, 4);
	if (!props_mask_ok(set) || !get(r, (len = sgi_props_packed_len(set)) - 4))
		return -1;
	return (*out = sgi_props_intern_packed(p, len)) ? 0 : -2;
}

static int get_ref(struct rd *r, const struct sgi_ref_field *f, void **out, void *cur, const struct sgi_ver *v)
{
	if (f->type == SGI_REF_PROPS)
		return get_props(r, (struct sgi_props_blk **)out, cur);
	if (f->type == SGI_REF_BLOB)
		return get_blob(r, (struct sgi_blob **)out, cur);
	if (f->type == SGI_REF_PARAMS)
		return get_params(r, (struct sgi_params **)out, cur);
	if (f->type == SGI_REF_NODE_EXT)
		return get_node_ext(r, (struct sgi_node_ext **)out, cur, SGI_CNODE(v));
	return get_ids(r, (struct sgi_ids **)out, cur, f->type == SGI_REF_IDS_BOXED);
}

_Static_assert(sizeof(void *) == sizeof(sg_view_cb_t) && sizeof(void *) == sizeof(sg_render_cb_t) &&
                       sizeof(void *) == sizeof(sg_switch_cb_t),
               "per-process fields are pointer-sized (kind.h)");

/* A version from its bytes; every pointer either decoded or the replica's
 * own (callbacks).  On failure *out is NULL and nothing is left behind. */
static int get_body(struct rd *r, int kind, const struct sgi_ver *cur, struct sgi_ver **out)
{
	const struct sgi_kind_desc *d = &sgi_kinds[kind];
	const unsigned char *raw = get(r, d->size);
	struct sgi_ver *v;
	int e = 0, i;
	*out = NULL;
	/* Bytes in a message are not aligned: read the kind as a byte. */
	if (!raw || raw[offsetof(struct sgi_ver, kind)] != kind)
		return -1;
	if (!(v = sgi_ver_alloc(kind)))
		return -2;
	memcpy(v, raw, d->size);
	v->older = NULL;
	v->dead = 0; /* tombstones travel as records, never as bodies */
	for (i = 0; i < d->nrefs; i++)
		*sgi_ref_at(v, &d->refs[i]) = NULL;
	for (i = 0; i < d->nlocal; i++) {
		if (cur)
			memcpy((char *)v + d->local[i], (const char *)cur + d->local[i], sizeof(void *));
		else
			memset((char *)v + d->local[i], 0, sizeof(void *));
	}
	for (i = 0; i < d->nrefs && !e; i++)
		e = get_ref(r, &d->refs[i], sgi_ref_at(v, &d->refs[i]), cur ? sgi_ref_get(cur, &d->refs[i]) : NULL, v);
	if (e) {
		sgi_ver_free(v);
		return e;
	}
	*out = v;
	return 0;
}

struct rec { uint8_t kind, created, dead; uint32_t idx, gen, flags; };

static int get_rec(struct rd *r, struct rec *x)
{
	x->kind = get_u8(r);
	x->created = get_u8(r);
	x->dead = get_u8(r);
	(void)get_u8(r);
	x->idx = get_u32(r);
	x->gen = get_u32(r);
	x->flags = get_u32(r);
	return r->bad || x->kind >= SGI_K_COUNT || x->created > 1 || x->dead > 1 ? -1 : 0;
}

/* Skips one reference of a body (skip_body). */
static int skip_ref(struct rd *r, int type)
{
	uint8_t code = get_u8(r);
	if (type == SGI_REF_IDS || type == SGI_REF_IDS_BOXED) {
		uint32_t n;
		if (code == REF_DIFF) {
			n = get_u32(r);
			if ((uint64_t)n * 8 > (uint64_t)(r->end - r->p) || !get(r, (size_t)n * 8))
				return -1;
			n = get_u32(r);
			if ((uint64_t)n * 12 > (uint64_t)(r->end - r->p) || !get(r, (size_t)n * 12))
				return -1;
		} else if (code > REF_SAME)
			return -1;
	} else if (type == SGI_REF_PROPS) {
		const unsigned char *p;
		uint32_t set;
		if (code == REF_INLINE) {
			if (!(p = get(r, 4)))
				return -1;
			memcpy(&set, p, 4);
			if (!props_mask_ok(set) || !get(r, sgi_props_packed_len(set) - 4))
				return -1;
		} else if (code > REF_INLINE)
			return -1;
	} else if (type == SGI_REF_PARAMS || type == SGI_REF_NODE_EXT) {
		size_t n = type == SGI_REF_PARAMS ? sizeof(struct sgi_params) : sgi_node_ext_desc.size;
		if (code == REF_INLINE && !get(r, n))
			return -1;
		if (code > REF_INLINE)
			return -1;
	} else if (code == REF_INLINE) {
		uint32_t count = get_u32(r), elem = get_u32(r);
		if ((uint64_t)count * elem > (uint64_t)(r->end - r->p) || !get(r, (size_t)count * elem))
			return -1;
	} else if (code > REF_INLINE)
		return -1;
	return 0;
}

/* Skips a record's body without building it (the availability scan). */
static int skip_body(struct rd *r, int kind)
{
	const struct sgi_kind_desc *d = &sgi_kinds[kind];
	int i;
	if (!get(r, d->size))
		return -1;
	for (i = 0; i < d->nrefs; i++)
		if (skip_ref(r, d->refs[i].type))
			return -1;
	return r->bad ? -1 : 0;
}

static sg_status malformed(const char *why)
{
	return sgi_err(SG_EREMOTE, "change set does not apply: %s", why);
}

/* Every slot the change set creates must be free here; they may still be
 * with the reclaimer (SG_EBUSY).  Also checks the whole format once. */
static sg_status scan(sg_scene *s, const unsigned char *buf, size_t len, uint32_t *committed, uint32_t *nrec)
{
	struct rd r = {buf, buf + len, 0, 0};
	struct rec x;
	uint32_t i;
	sg_status st = SG_OK;
	if (get_u32(&r) != SGI_CS_MAGIC)
		return malformed("bad magic");
	*committed = get_u32(&r);
	*nrec = get_u32(&r);
	if (r.bad || *committed > 1)
		return malformed("bad header");
	for (i = 0; i < *nrec; i++) {
		if (get_rec(&r, &x) || (!x.dead && skip_body(&r, x.kind)))
			return malformed("truncated or bad record");
		if (x.created && st == SG_OK) {
			struct sgi_pool *p = &s->pools[x.kind];
			sg_status a = sgi_pool_free_at(p, x.idx);
			if (a == SG_EFULL)
				return malformed("a created slot is beyond this replica's pool");
			if (a)
				st = a;
		}
	}
	if (r.p != r.end)
		return malformed("trailing bytes");
	return st;
}

sg_status sgi_repl_apply(sg_scene *s, const void *buf, size_t len, uint64_t *seq)
{
	struct sgi_txn *tx;
	struct rd r = {buf, (const unsigned char *)buf + len, 0, 0};
	uint32_t committed = 0, nrec = 0, i;
	sg_status st;
	if (!s || !buf)
		return sgi_err(SG_EINVAL, "sgi_repl_apply: NULL argument");
	if ((st = sgi_w_replay_open(s, &tx)) != SG_OK)
		return st;
	if ((st = scan(s, buf, len, &committed, &nrec)) != SG_OK)
		goto fail;
	(void)get(&r, 12);
	for (i = 0; i < nrec; i++) {
		struct rec x;
		struct sgi_ver *v = NULL;
		const struct sgi_ver *cur = NULL;
		struct sgi_slot *sl;
		int e;
		get_rec(&r, &x);
		sl = sgi_pool_slot(&s->pools[x.kind], x.idx);
		if (!committed) { /* burnt: take and give back, as the origin did */
			if ((st = sgi_pool_alloc_at(&s->pools[x.kind], x.idx, x.gen)) != SG_OK)
				goto fail;
			sgi_pool_unalloc(&s->pools[x.kind], x.idx);
			continue;
		}
		if (!x.created) {
			if (x.idx >= s->pools[x.kind].used || !sl->live || sl->touched ||
			    atomic_load_explicit(&sl->gen, memory_order_relaxed) != x.gen) {
				st = malformed("it edits an object this replica does not have");
				goto fail;
			}
			cur = atomic_load_explicit(sgi_pool_head(&s->pools[x.kind], x.idx), memory_order_relaxed);
		}
		if (!x.dead && (e = get_body(&r, x.kind, cur, &v)) != 0) {
			st = e == -2 ? sgi_err(SG_ENOMEM, "sgi_repl_apply: no memory") : malformed("bad reference");
			goto fail;
		}
		if ((st = sgi_w_install(tx, x.kind, x.idx, x.created, x.gen, x.flags, v)) != SG_OK)
			goto fail; /* install took v, or freed it */
	}
	if (!committed) {
		sgi_w_replay_end(tx, 0);
		*seq = atomic_load_explicit(&s->seq, memory_order_relaxed);
		return SG_OK;
	}
	/* Keys this replica hands out later stay above the origin's. */
	if (r.maxkey > s->keys)
		s->keys = r.maxkey;
	st = sgi_w_replay_end(tx, 1);
	*seq = atomic_load_explicit(&s->seq, memory_order_relaxed);
	return st;
fail:
	sgi_w_replay_end(tx, 0);
	return st;
}

/* --------------------------------------------------------------- digest */
struct fnv { uint64_t h; };
static void mix(struct fnv *f, const void *p, size_t n)
{
	const unsigned char *b = p;
	size_t i;
	for (i = 0; i < n; i++)
		f->h = (f->h ^ b[i]) * 0x100000001b3ull;
}
#define MIX(f, x) mix((f), &(x), sizeof(x))

static void mix_ids(struct fnv *f, const struct sgi_ids *t)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	uint32_t c = sgi_ids_count(t);
	MIX(f, c);
	sgi_ids_it_init(&it, t);
	while ((l = sgi_ids_it_next(&it))) {
		mix(f, sgi_ids_leaf(l), (size_t)l->n * sizeof(uint32_t));
		mix(f, sgi_ids_leaf_keys(l), (size_t)l->n * sizeof(uint64_t));
	}
}

static void mix_blob(struct fnv *f, const struct sgi_blob *b)
{
	uint32_t c = b ? b->count : 0;
	MIX(f, c);
	if (b)
		mix(f, b->data, (size_t)b->count * b->elem);
}

/* A node's out-of-line fields, the defaults when it has no block, so
 * that a replica holding a block for its own callbacks alone agrees; the
 * translation from wherever it lives (internal.h). */
static void mix_node_ext(struct fnv *f, const struct sgi_node_ver *n, const struct sgi_node_ext *x)
{
	const struct sgi_kind_desc *d = &sgi_node_ext_desc;
	int i;
	for (i = 0; i < d->ndigest; i++)
		mix(f, (const char *)sgi_node_ext(n) + d->digest[i].off, d->digest[i].size);
	mix(f, x ? x->t : n->col, sizeof x->t);
}

/* The generation, the kind's digest fields, then every reference
 * (kind.h); a parameter block from its first field, past the count. */
static void mix_ver(struct fnv *f, const struct sgi_ver *v)
{
	const struct sgi_kind_desc *d = &sgi_kinds[v->kind];
	int i;
	MIX(f, v->gen);
	for (i = 0; i < d->ndigest; i++)
		mix(f, (const char *)v + d->digest[i].off, d->digest[i].size);
	for (i = 0; i < d->nrefs; i++) {
		const void *x = sgi_ref_get(v, &d->refs[i]);
		if (d->refs[i].type == SGI_REF_BLOB)
			mix_blob(f, x);
		else if (d->refs[i].type == SGI_REF_PARAMS) {
			const struct sgi_params *p = x;
			if (p)
				mix(f, &p->has, sizeof *p - offsetof(struct sgi_params, has));
		} else if (d->refs[i].type == SGI_REF_NODE_EXT)
			mix_node_ext(f, SGI_CNODE(v), x);
		else if (d->refs[i].type == SGI_REF_PROPS) {
			const struct sgi_props_blk *b = x;
			if (b)
				mix(f, &b->p, b->len);
		}
		else
			mix_ids(f, x);
	}
}

uint64_t sgi_repl_digest(sg_scene *s)
{
	struct fnv f = {0xcbf29ce484222325ull};
	uint64_t snap = sgi_core_read_begin(s);
	int k;
	MIX(&f, snap);
	for (k = 0; k < SGI_K_COUNT; k++) {
		uint32_t i, n = atomic_load_explicit(&s->pools[k].nslots, memory_order_acquire);
		for (i = 0; i < n; i++) {
			const struct sgi_ver *v = sgi_read_ver(s, k, i, snap);
			if (!v || v->dead)
				continue;
			MIX(&f, i);
			mix_ver(&f, v);
		}
	}
	sgi_core_read_end(s);
	return f.h;
}
