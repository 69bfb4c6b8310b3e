/*
 * ids.c — id lists as persistent B+-trees (children, parents, primitives,
 * owners).
 *
 * A list is an ordered sequence of (id, key) entries, keys increasing.
 * A key names one relation (a parent-child edge, a node-primitive use) and
 * both ends store it: the scene hands out keys from one counter that only
 * grows (sgi_w_key), so appending in call order keeps a list sorted by key,
 * and removing an edge from a list of 100k is a search by the key that the
 * other end's — short — list holds, not a scan.
 *
 * Shape: leaves of at most IDS_LEAF entries, inner nodes of at most
 * IDS_INNER subtrees, each inner entry keyed by its subtree's largest key;
 * a children list's nodes also keep boxes (see "Boxed nodes" below).
 * Every operation copies the path it changes (a leaf, and one inner node
 * per level) and shares the rest: an edit costs O(log K) nodes whatever the
 * list's length.  Nodes never shrink below one entry but are not merged;
 * when a root would pass IDS_DEPTH levels the tree is built again compact
 * (rare: height only grows by filling a whole rightmost path).
 *
 * Reclamation invariant (the argument that old versions stay readable):
 *   1. A node is immutable once it is reachable from a published version.
 *      Operations write nodes they allocated in the same call, or (push,
 *      mark: "In place" below) nodes that the writable list they are given
 *      alone holds, a count of 1 on each from its root, which no published
 *      version can reach; and the box pass (sgi_ids_fix) only writes boxed
 *      nodes still marked stale, which are exactly ones made by the open
 *      transaction: the commit sums every children list it changed before
 *      it publishes (txn.c's propagate_bounds pushes each node whose list
 *      differs from its head's).  Other lists have no boxes; their stale
 *      mark is never read.
 *   2. refs counts the versions and inner nodes that point at a node.
 *      Sharing a subtree takes a reference; a node is freed when the last
 *      holder goes, and then drops its subtrees' references.
 *   3. Versions are freed only after the grace period that follows their
 *      unpublication (reclaim.c), so a reader that reached a version reaches
 *      only nodes that version holds, directly or through other nodes:
 *      none is freed before the reader is done.  A writer that drops its
 *      own unpublished copy frees only nodes no published version holds
 *      (their count would not reach zero otherwise).
 * Counts are atomic because the reclaimer drops references while writers
 * take them (as for blobs).
 */
#include <stddef.h>
#include <stdlib.h>

#include "internal.h"
#include "recycle.h"

#define IDS_LEAF 32
#define IDS_INNER 32

struct ebox { float min[3], max[3]; }; /* an entry's box; empty: as sgi_box_empty */

/* Offsets from data (byte 12 of a node, which malloc aligns to 16). */
#define IDS_HDR offsetof(struct sgi_ids, data)
static size_t leaf_keys_off(uint32_t n) { return ((IDS_HDR + (size_t)n * 4 + 7) & ~(size_t)7) - IDS_HDR; }
#define IDS_KIDS_OFF (((IDS_HDR + 7) & ~(size_t)7) - IDS_HDR)

/* Entries a node has room for: its count, or all of a node's (a roomy
 * node, on the right edge of a long list, see "In place" below). */
static uint32_t room(const struct sgi_ids *t)
{
	return t->flags & SGI_IDS_ROOMY ? (t->level ? IDS_INNER : IDS_LEAF) : t->n;
}

static uint64_t *keys(struct sgi_ids *t)
{
	return (uint64_t *)(t->data + (t->level ? IDS_KIDS_OFF + (size_t)room(t) * sizeof(struct sgi_ids *)
	                                        : leaf_keys_off(room(t))));
}
static const uint64_t *ckeys(const struct sgi_ids *t) { return keys((struct sgi_ids *)t); }
static uint32_t *ids(struct sgi_ids *t) { return (uint32_t *)t->data; }
static struct sgi_ids **kids(const struct sgi_ids *t) { return (struct sgi_ids **)(t->data + IDS_KIDS_OFF); }
/*
 * Boxed nodes (children lists) have, after the keys, the union of their
 * entries' boxes, then each entry's box — a leaf's child, an inner node's
 * subtree — and the dirty mask (bit i: entry i's box to sum again).  Inner
 * nodes keep their subtrees' boxes so that summing a copied path reads one
 * node per level, not every sibling.  A leaf of up to IDS_SMALL entries
 * keeps the union alone and sums all its entries again (cheaper than the
 * room per entry: most groups are small, and the view stage reads their
 * lists).
 */
#define IDS_SMALL 8
static int boxed(const struct sgi_ids *t) { return (t->flags & SGI_IDS_BOXED) != 0; }
static int eboxed(const struct sgi_ids *t) { return boxed(t) && (t->level || room(t) > IDS_SMALL); }
static struct sgi_box *bbox(const struct sgi_ids *t) { return (struct sgi_box *)(ckeys(t) + room(t)); }
static struct ebox *eboxes(const struct sgi_ids *t) { return (struct ebox *)(bbox(t) + 1); }
static uint64_t *dirty(const struct sgi_ids *t)
{
	uintptr_t p = (uintptr_t)(eboxes(t) + room(t));
	return (uint64_t *)((p + 7) & ~(uintptr_t)7);
}
static uint64_t all_bits(uint32_t n) { return n < 64 ? ((uint64_t)1 << n) - 1 : ~(uint64_t)0; }

static uint8_t boxed_of(const struct sgi_ids *t) { return (uint8_t)((t->flags & SGI_IDS_BOXED) != 0); }

/*
 * One entry inline.  A list of one unboxed entry whose key is below 2^31
 * is the odd pointer (key << 33 | id << 1 | 1): no node, no count, nothing
 * to free, and nothing a reader can see change, as the value is the list.
 * It is made only where a list is made from nothing (append, push); a
 * list that grows from it becomes a node of two, and one that shrinks to
 * one entry stays a node.  Every function here takes it, most by reading
 * it through a leaf of one built on the stack (one_leaf; the iterator
 * builds its own), which they never keep: a leaf of one entry is copied,
 * never shared.  A larger key, a boxed list or a 32-bit pointer gets a
 * node, as before.
 */
#define ONE_KEY_LIMIT ((uint64_t)1 << 31)
static int one_fits(uint64_t key, int boxed) { return !boxed && key < ONE_KEY_LIMIT && UINTPTR_MAX == UINT64_MAX; }
static struct sgi_ids *one_make(uint32_t id, uint64_t key)
{
	return (struct sgi_ids *)(uintptr_t)(key << 33 | (uint64_t)id << 1 | 1);
}
static uint32_t one_id(const struct sgi_ids *t) { return (uint32_t)((uint64_t)(uintptr_t)t >> 1); }
static uint64_t one_key(const struct sgi_ids *t) { return (uint64_t)(uintptr_t)t >> 33; }

/* The bytes of a node of room r. */
static size_t node_bytes(uint8_t level, uint32_t r, uint8_t box)
{
	size_t bytes = IDS_HDR + (level ? IDS_KIDS_OFF + (size_t)r * (sizeof(struct sgi_ids *) + 8)
	                                : leaf_keys_off(r) + (size_t)r * 8);
	if (box)
		bytes += sizeof(struct sgi_box);
	if (box && (level || r > IDS_SMALL))
		bytes += (size_t)r * sizeof(struct ebox) + 8 + 8;
	return bytes;
}

/* Full nodes come from and go back to the recycle bins: they are what a
 * path copy makes at every commit on a long list (recycle.h).  Smaller
 * ones are a list's tail or a short list, made once and kept. */
static int node_bin(uint8_t level, uint32_t r, uint8_t box)
{
	_Static_assert(IDS_LEAF == IDS_INNER, "one full size for both");
	_Static_assert(SGI_BIN_IDS_LEAF_BOXED == SGI_BIN_IDS_LEAF + 2 && SGI_BIN_IDS_INNER_BOXED == SGI_BIN_IDS_INNER + 2,
	               "a boxed bin is its plain one's plus 2");
	if (r != IDS_LEAF)
		return -1;
	return (level ? SGI_BIN_IDS_INNER : SGI_BIN_IDS_LEAF) + (box ? 2 : 0);
}

/* A node of n entries, with room for all a node may have if roomy. */
static struct sgi_ids *node_alloc(uint8_t level, uint32_t n, uint8_t box, int roomy)
{
	uint32_t r = roomy ? (level ? IDS_INNER : IDS_LEAF) : n;
	size_t bytes = node_bytes(level, r, box);
	int bin = node_bin(level, r, box);
	struct sgi_ids *t;
	if (!(t = bin < 0 ? sgi_malloc(bytes) : sgi_recycle_get((enum sgi_bin)bin, bytes)))
		return NULL;
	atomic_init(&t->refs, 1);
	t->level = level;
	t->flags = (uint8_t)(SGI_IDS_STALE | (box ? SGI_IDS_BOXED : 0) | (roomy ? SGI_IDS_ROOMY : 0));
	t->n = (uint16_t)n;
	t->total = 0;
	if (box)
		sgi_box_empty(bbox(t));
	if (eboxed(t))
		*dirty(t) = 0;
	return t;
}

static void node_free(struct sgi_ids *t)
{
	uint8_t box = boxed_of(t);
	int bin = node_bin(t->level, room(t), box);
	if (bin < 0)
		sgi_free(t);
	else
		sgi_recycle_put((enum sgi_bin)bin, t, node_bytes(t->level, room(t), box));
}

static struct sgi_ids *node_new(uint8_t level, uint32_t n, uint8_t box) { return node_alloc(level, n, box, 0); }

const struct sgi_box *sgi_ids_box(const struct sgi_ids *t)
{
	return t && !sgi_ids_inline(t) && boxed(t) ? bbox(t) : NULL;
}

/* Entries [from, from + c) of src's boxes and dirty bits to [to, ...) of
 * dst's, if dst keeps them (from a small leaf: all to sum again). */
static void box_copy(struct sgi_ids *dst, uint32_t to, const struct sgi_ids *src, uint32_t from, uint32_t c)
{
	if (!c || !eboxed(dst))
		return;
	if (!eboxed(src)) {
		*dirty(dst) |= all_bits(c) << to;
		return;
	}
	memcpy(eboxes(dst) + to, eboxes(src) + from, c * sizeof(struct ebox));
	*dirty(dst) |= ((*dirty(src) >> from) & all_bits(c)) << to;
}

/* Copies leaf entries [from, from + c) of src to [to, ...) of dst, boxes
 * and dirty bits included. */
static void leaf_copy(struct sgi_ids *dst, uint32_t to, const struct sgi_ids *src, uint32_t from, uint32_t c)
{
	if (!c)
		return;
	memcpy(ids(dst) + to, sgi_ids_leaf(src) + from, c * sizeof(uint32_t));
	memcpy(keys(dst) + to, ckeys(src) + from, c * sizeof(uint64_t));
	box_copy(dst, to, src, from, c);
}

/* An inline list as a leaf of one in buf (SGI_IDS_ONE_BYTES, 8-aligned);
 * any other list, NULL included, as it is. */
static const struct sgi_ids *one_leaf(unsigned char *buf, const struct sgi_ids *t)
{
	struct sgi_ids *l = (struct sgi_ids *)(void *)buf;
	_Static_assert(IDS_HDR + 4 + 8 == SGI_IDS_ONE_BYTES && (IDS_HDR + 4) % 8 == 0, "a leaf of one: header, id, key");
	if (!sgi_ids_inline(t))
		return t;
	atomic_init(&l->refs, 1);
	l->level = 0;
	l->flags = 0;
	l->n = 1;
	l->total = 1;
	ids(l)[0] = one_id(t);
	keys(l)[0] = one_key(t);
	return l;
}

static void mark(struct sgi_ids *t, uint32_t i)
{
	if (eboxed(t))
		*dirty(t) |= (uint64_t)1 << i;
}

/*
 * Copying or freeing an inner node writes the count of each of its up to
 * 32 subtrees, each in its own allocation.  In a list of 100k those are
 * cold (3,125 leaves of a children list are 4 MB), and one locked add
 * waits for its line before the next starts: 32 misses in a row were most
 * of what a commit that moves one child of such a group adds to one of a
 * group of 100.  Asking for all the lines first lets the misses overlap.
 */
static void prefetch_kids(const struct sgi_ids *t)
{
	uint32_t j;
	for (j = 0; j < t->n; j++)
		__builtin_prefetch(kids(t)[j], 1, 3);
}

struct sgi_ids *sgi_ids_ref(const struct sgi_ids *t)
{
	/* Relaxed: the caller holds a reference, so t cannot die. */
	if (t && !sgi_ids_inline(t))
		atomic_fetch_add_explicit(&((struct sgi_ids *)t)->refs, 1, memory_order_relaxed);
	return (struct sgi_ids *)t;
}

void sgi_ids_unref(struct sgi_ids *t)
{
	uint32_t i;
	/* acq_rel: the last holder sees every other holder's reads done. */
	if (!t || sgi_ids_inline(t) || atomic_fetch_sub_explicit(&t->refs, 1, memory_order_acq_rel) != 1)
		return;
	if (t->level) {
		prefetch_kids(t);
		for (i = 0; i < t->n; i++)
			sgi_ids_unref(kids(t)[i]);
	}
	node_free(t);
}

/* An inner node like t with subtree i replaced by k (n kids), or with k
 * appended (n + 1); references taken on the shared subtrees, k's given. */
static struct sgi_ids *inner_with(const struct sgi_ids *t, uint32_t i, struct sgi_ids *k, uint32_t n, int roomy)
{
	struct sgi_ids *c = node_alloc(t->level, n, boxed_of(t), roomy);
	uint32_t j, m = t->n;
	if (!c)
		return NULL;
	prefetch_kids(t);
	for (j = 0; j < m && j < n; j++) {
		kids(c)[j] = j == i ? k : sgi_ids_ref(kids(t)[j]);
		keys(c)[j] = ckeys(t)[j];
		c->total += kids(c)[j]->total;
	}
	box_copy(c, 0, t, 0, m < n ? m : n);
	if (n > m) {
		kids(c)[m] = k;
		c->total += k->total;
	}
	if (k)
		keys(c)[i] = ckeys(k)[k->n - 1];
	mark(c, i);
	return c;
}

/* ------------------------------------------------------------- append */
static struct sgi_ids *leaf_one(uint32_t id, uint64_t key, uint8_t boxed, int roomy)
{
	struct sgi_ids *c = node_alloc(0, 1, boxed, roomy);
	if (!c)
		return NULL;
	ids(c)[0] = id;
	keys(c)[0] = key;
	c->total = 1;
	mark(c, 0);
	return c;
}

/* *out: t's new version (a reference), *split: a new right sibling at t's
 * level when t had no room (then *out is t itself).  roomy: the new nodes
 * get room for in-place appends. */
static int app(const struct sgi_ids *t, uint32_t id, uint64_t key, int roomy, struct sgi_ids **out,
               struct sgi_ids **split)
{
	struct sgi_ids *k, *s, *c;
	*split = NULL;
	if (t->level == 0) {
		uint32_t n = t->n;
		if (n == IDS_LEAF) {
			if (!(c = leaf_one(id, key, boxed_of(t), roomy)))
				return -1;
			*out = sgi_ids_ref(t);
			*split = c;
			return 0;
		}
		if (!(c = node_alloc(0, n + 1, boxed_of(t), roomy)))
			return -1;
		leaf_copy(c, 0, t, 0, n);
		ids(c)[n] = id;
		keys(c)[n] = key;
		mark(c, n);
		c->total = n + 1;
		*out = c;
		return 0;
	}
	if (app(kids(t)[t->n - 1], id, key, roomy, &k, &s))
		return -1;
	if (!s) {
		c = inner_with(t, t->n - 1, k, t->n, roomy);
	} else if (t->n < IDS_INNER) {
		sgi_ids_unref(k); /* t's own last subtree, unchanged */
		if ((c = inner_with(t, t->n, s, t->n + 1, roomy)))
			keys(c)[t->n] = key;
		k = s;
	} else {
		sgi_ids_unref(k);
		if (!(c = node_alloc(t->level, 1, boxed_of(t), roomy))) {
			sgi_ids_unref(s);
			return -1;
		}
		kids(c)[0] = s;
		keys(c)[0] = key;
		c->total = s->total;
		mark(c, 0);
		*out = sgi_ids_ref(t);
		*split = c;
		return 0;
	}
	if (!c) {
		sgi_ids_unref(k);
		return -1;
	}
	*out = c;
	return 0;
}

/* Bulk build of `n` entries, compact: leaves full, inner nodes full. */
static struct sgi_ids *build(const uint32_t *id, const uint64_t *key, uint32_t n, uint8_t boxed)
{
	struct sgi_ids **lv, *root = NULL;
	uint32_t m = (n + IDS_LEAF - 1) / IDS_LEAF, i, j;
	uint8_t level = 0;
	if (!n)
		return NULL;
	if (!(lv = sgi_calloc(m, sizeof *lv)))
		return NULL;
	for (i = 0; i < m; i++) {
		uint32_t c = n - i * IDS_LEAF < IDS_LEAF ? n - i * IDS_LEAF : IDS_LEAF;
		if (!(lv[i] = node_new(0, c, boxed)))
			goto fail;
		memcpy(ids(lv[i]), id + (size_t)i * IDS_LEAF, c * sizeof *id);
		memcpy(keys(lv[i]), key + (size_t)i * IDS_LEAF, c * sizeof *key);
		if (eboxed(lv[i])) /* every entry summed again: rare (sgi_ids_append) */
			*dirty(lv[i]) = all_bits(c);
		lv[i]->total = c;
	}
	while (m > 1) {
		uint32_t up = (m + IDS_INNER - 1) / IDS_INNER;
		level++;
		for (i = 0; i < up; i++) {
			uint32_t c = m - i * IDS_INNER < IDS_INNER ? m - i * IDS_INNER : IDS_INNER;
			struct sgi_ids *p = node_new(level, c, boxed);
			if (!p)
				goto fail_up;
			for (j = 0; j < c; j++) {
				struct sgi_ids *k = lv[i * IDS_INNER + j];
				kids(p)[j] = k;
				keys(p)[j] = ckeys(k)[k->n - 1];
				p->total += k->total;
				lv[i * IDS_INNER + j] = NULL;
			}
			if (eboxed(p))
				*dirty(p) = all_bits(c);
			lv[i] = p;
			continue;
		fail_up: /* below i: new parents; from i * IDS_INNER: unmoved subtrees */
			for (j = 0; j < i; j++)
				sgi_ids_unref(lv[j]), lv[j] = NULL;
			for (j = i * IDS_INNER; j < m; j++)
				sgi_ids_unref(lv[j]), lv[j] = NULL;
			m = 0;
			goto fail;
		}
		m = up;
	}
	root = lv[0];
	sgi_free(lv);
	return root;
fail:
	for (i = 0; i < m; i++)
		sgi_ids_unref(lv[i]);
	sgi_free(lv);
	return NULL;
}

static int rebuild(const struct sgi_ids *t, struct sgi_ids **out)
{
	uint32_t n = sgi_ids_count(t), i = 0, j;
	uint32_t *id = sgi_malloc((size_t)n * sizeof *id + 1);
	uint64_t *key = sgi_malloc((size_t)n * sizeof *key + 1);
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	int r = 0;
	if (!id || !key) {
		r = -1;
		goto out;
	}
	sgi_ids_it_init(&it, t);
	while ((l = sgi_ids_it_next(&it)))
		for (j = 0; j < l->n; j++, i++) {
			id[i] = sgi_ids_leaf(l)[j];
			key[i] = ckeys(l)[j];
		}
	if (!(*out = build(id, key, n, boxed_of(t))))
		r = -1;
out:
	sgi_free(id);
	sgi_free(key);
	return r;
}

/* A new root over an append's two halves: the old tree nt and the split s,
 * whose first key is `key`.  Takes both references (dropped on failure). */
static struct sgi_ids *root_of_two(uint8_t level, uint8_t boxed, int roomy, struct sgi_ids *nt, struct sgi_ids *s,
                                   uint64_t key)
{
	struct sgi_ids *r = node_alloc(level, 2, boxed, roomy);
	if (!r) {
		sgi_ids_unref(nt);
		sgi_ids_unref(s);
		return NULL;
	}
	kids(r)[0] = nt;
	kids(r)[1] = s;
	keys(r)[0] = ckeys(nt)[nt->n - 1];
	keys(r)[1] = key;
	r->total = nt->total + s->total;
	mark(r, 0);
	mark(r, 1);
	return r;
}

static int append(const struct sgi_ids *t, uint32_t id, uint64_t key, int boxed, int roomy, struct sgi_ids **out)
{
	struct sgi_ids *nt, *s, *r;
	if (!t && one_fits(key, boxed)) {
		*out = one_make(id, key);
		return 0;
	}
	if (!t)
		return (*out = leaf_one(id, key, (uint8_t)(boxed != 0), 0)) ? 0 : -1;
	if (app(t, id, key, roomy, &nt, &s))
		return -1;
	if (!s) {
		*out = nt;
		return 0;
	}
	if (t->level + 1 >= SGI_IDS_DEPTH) {
		/* Too tall after many removals: compact, then append. */
		struct sgi_ids *c;
		sgi_ids_unref(nt);
		sgi_ids_unref(s);
		if (rebuild(t, &c))
			return -1;
		r = NULL;
		if (app(c, id, key, roomy, &nt, &s) == 0 && !s) {
			r = nt;
		} else if (s) { /* c was built full on its right edge */
			r = root_of_two((uint8_t)(c->level + 1), boxed_of(t), roomy, nt, s, key);
		}
		sgi_ids_unref(c);
		if (!r)
			return -1;
		*out = r;
		return 0;
	}
	if (!(r = root_of_two((uint8_t)(t->level + 1), boxed_of(t), roomy, nt, s, key)))
		return -1;
	*out = r;
	return 0;
}

int sgi_ids_append(const struct sgi_ids *t, uint32_t id, uint64_t key, int boxed, struct sgi_ids **out)
{
	_Alignas(8) unsigned char one[SGI_IDS_ONE_BYTES];
	return append(one_leaf(one, t), id, key, boxed, 0, out);
}

/*
 * In place.  Building a scene appends to one list again and again in one
 * transaction (a primitive's owners: every leaf of the benchmark scene
 * uses the one box), and each append used to copy the path to the right
 * edge that the call before it had just made, only to free that copy: a
 * 1M-leaf build spent a sixth of its time there and a seventh in malloc's
 * merging of the freed chunks.  So the second append to a list of more
 * than one leaf in one transaction copies its right edge roomy (room for
 * all the entries a node may have; the layout above is laid out by room(),
 * not by n), and the appends after it write into those nodes instead of
 * copying them when nothing but the caller's list holds them: a count of 1
 * on every node from the root down, read with acquire (after every other
 * holder's release).  A lone edit copies exact nodes, as before.  That is
 * invariant 1 kept: a node that one unpublished list alone holds is
 * reachable from no published version (a version holds its list's root,
 * and a node's holders are its parents), so no reader can see the write;
 * such nodes were made by this transaction, still stale, and the write
 * marks the entries it adds for the box pass as a copy would.
 *
 * A failed call changes nothing: every node an in-place append needs (a
 * new leaf, and a node per level up to the lowest one with room) is
 * allocated before any is written.
 */
static int push_in_place(struct sgi_ids *t, uint32_t id, uint64_t key)
{
	struct sgi_ids *path[SGI_IDS_DEPTH + 1], *c = NULL, *up;
	int d, top, lv;
	for (d = 0;; d++) {
		if (!(t->flags & SGI_IDS_ROOMY) || atomic_load_explicit(&t->refs, memory_order_acquire) != 1)
			return 1;
		path[d] = t;
		if (!t->level)
			break;
		t = kids(t)[t->n - 1];
	}
	/* The lowest node on the path with room takes the entry (the leaf)
	 * or a new subtree of one entry (an inner node). */
	for (top = d; top >= 0 && path[top]->n == room(path[top]); top--)
		;
	if (top < 0)
		return 1; /* the root is full: a new root, as app() makes it */
	for (lv = 0; top < d && lv < path[top]->level; lv++) {
		if (!lv) {
			up = leaf_one(id, key, boxed_of(t), 1);
		} else if ((up = node_alloc((uint8_t)lv, 1, boxed_of(t), 1))) {
			kids(up)[0] = c;
			keys(up)[0] = key;
			up->total = c->total;
			mark(up, 0);
		}
		if (!up) {
			sgi_ids_unref(c);
			return -1;
		}
		c = up;
	}
	/* Nothing fails from here. */
	up = path[top];
	if (c) {
		kids(up)[up->n] = c;
	} else {
		ids(up)[up->n] = id;
	}
	keys(up)[up->n] = key;
	up->n++;
	for (d = top; d >= 0; d--) {
		t = path[d];
		keys(t)[t->n - 1] = key;
		t->total++;
		t->flags |= SGI_IDS_STALE;
		mark(t, t->n - 1u);
	}
	return 0;
}

int sgi_ids_push(struct sgi_ids **t, uint32_t id, uint64_t key, int boxed)
{
	struct sgi_ids *nt;
	_Alignas(8) unsigned char one[SGI_IDS_ONE_BYTES];
	const struct sgi_ids *src = one_leaf(one, *t);
	int r = src && src == *t ? push_in_place(*t, id, key) : 1;
	if (r <= 0)
		return r;
	/* The copy gets room when this list was copied before in the same
	 * transaction (its root is its own): a second append to it is
	 * likely a third.  A single edit copies exactly what it needs. */
	if (append(src, id, key, boxed,
	           src && src->total >= IDS_LEAF && atomic_load_explicit(&src->refs, memory_order_acquire) == 1, &nt))
		return -1;
	sgi_ids_unref(*t);
	*t = nt;
	return 0;
}

/* ------------------------------------------------- remove and touch */
/* Index of the first key >= key (n if none). */
static uint32_t lower(const uint64_t *k, uint32_t n, uint64_t key)
{
	uint32_t lo = 0, hi = n;
	while (lo < hi) {
		uint32_t mid = (lo + hi) / 2;
		if (k[mid] < key)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

/* *out: t's new version without `key` (remove) or with the path to it
 * copied (touch); NULL when removal empties t.  1: no such key. */
static int edit(const struct sgi_ids *t, uint64_t key, int remove, struct sgi_ids **out)
{
	uint32_t i = lower(ckeys(t), t->n, key), n = t->n;
	struct sgi_ids *k, *c;
	int r;
	if (i == n)
		return 1;
	if (t->level == 0) {
		if (ckeys(t)[i] != key)
			return 1;
		if (remove && n == 1) {
			*out = NULL;
			return 0;
		}
		if (!(c = node_new(0, remove ? n - 1 : n, boxed_of(t))))
			return -1;
		if (!remove) {
			leaf_copy(c, 0, t, 0, n);
			mark(c, i);
		} else {
			leaf_copy(c, 0, t, 0, i);
			leaf_copy(c, i, t, i + 1, n - i - 1);
		}
		c->total = c->n;
		*out = c;
		return 0;
	}
	if ((r = edit(kids(t)[i], key, remove, &k)))
		return r;
	if (k) {
		c = inner_with(t, i, k, n, 0);
	} else if (n == 1) {
		*out = NULL;
		return 0;
	} else if ((c = node_new(t->level, n - 1, boxed_of(t)))) {
		uint32_t j, o = 0;
		prefetch_kids(t);
		for (j = 0; j < n; j++) {
			if (j == i)
				continue;
			kids(c)[o] = sgi_ids_ref(kids(t)[j]);
			keys(c)[o] = ckeys(t)[j];
			c->total += kids(c)[o]->total;
			o++;
		}
		box_copy(c, 0, t, 0, i);
		box_copy(c, i, t, i + 1, n - i - 1);
	}
	if (!c) {
		sgi_ids_unref(k);
		return -1;
	}
	*out = c;
	return 0;
}

int sgi_ids_remove(const struct sgi_ids *t, uint64_t key, struct sgi_ids **out)
{
	struct sgi_ids *r;
	_Alignas(8) unsigned char one[SGI_IDS_ONE_BYTES];
	int e;
	if (!t)
		return 1;
	if ((e = edit(one_leaf(one, t), key, 1, &r)))
		return e;
	/* An inner root of one subtree is that subtree. */
	while (r && r->level && r->n == 1) {
		struct sgi_ids *k = sgi_ids_ref(kids(r)[0]);
		sgi_ids_unref(r);
		r = k;
	}
	*out = r;
	return 0;
}

/* Marks the path to key in place when only *t holds it (as push_in_place
 * decides; a commit touches each new child of a group once, and the
 * copies would make the right edge that appends write into unroomy);
 * 2 when it does not. */
static int touch_in_place(struct sgi_ids *t, uint64_t key)
{
	struct sgi_ids *path[SGI_IDS_DEPTH + 1];
	uint32_t at[SGI_IDS_DEPTH + 1], i;
	int d;
	for (d = 0;; d++) {
		if (atomic_load_explicit(&t->refs, memory_order_acquire) != 1)
			return 2;
		if ((i = lower(ckeys(t), t->n, key)) == t->n)
			return 1;
		path[d] = t;
		at[d] = i;
		if (!t->level)
			break;
		t = kids(t)[i];
	}
	if (ckeys(t)[i] != key)
		return 1;
	for (; d >= 0; d--) {
		mark(path[d], at[d]);
		path[d]->flags |= SGI_IDS_STALE;
	}
	return 0;
}

int sgi_ids_mark(struct sgi_ids **t, uint64_t key)
{
	struct sgi_ids *nt;
	int r;
	if (*t && sgi_ids_inline(*t)) /* unboxed: no box to sum */
		return one_key(*t) == key ? 0 : 1;
	r = *t ? touch_in_place(*t, key) : 1;
	if (r != 2)
		return r;
	if ((r = edit(*t, key, 0, &nt)))
		return r;
	sgi_ids_unref(*t);
	*t = nt;
	return 0;
}

/* ------------------------------------------------------------ reading */
void sgi_ids_it_init(struct sgi_ids_it *it, const struct sgi_ids *t)
{
	it->d = t ? 0 : -1;
	if (t) {
		it->st[0] = one_leaf(it->one, t);
		it->at[0] = 0;
	}
}

const struct sgi_ids *sgi_ids_it_next(struct sgi_ids_it *it)
{
	while (it->d >= 0) {
		const struct sgi_ids *t = it->st[it->d];
		if (t->level == 0) {
			it->d--;
			return t;
		}
		if (it->at[it->d] == t->n) {
			it->d--;
			continue;
		}
		it->st[it->d + 1] = kids(t)[it->at[it->d]++];
		it->at[++it->d] = 0;
	}
	return NULL;
}

const uint64_t *sgi_ids_leaf_keys(const struct sgi_ids *leaf) { return ckeys(leaf); }

int sgi_ids_find(const struct sgi_ids *t, uint32_t id, uint64_t *key)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	uint32_t i;
	sgi_ids_it_init(&it, t);
	while ((l = sgi_ids_it_next(&it)))
		for (i = 0; i < l->n; i++)
			if (sgi_ids_leaf(l)[i] == id) {
				if (key)
					*key = ckeys(l)[i];
				return 1;
			}
	return 0;
}

int sgi_ids_find_key(const struct sgi_ids *t, uint64_t key, uint32_t *id)
{
	_Alignas(8) unsigned char one[SGI_IDS_ONE_BYTES];
	t = one_leaf(one, t);
	while (t) {
		uint32_t i = lower(ckeys(t), t->n, key);
		if (i == t->n)
			return 0;
		if (t->level == 0) {
			if (ckeys(t)[i] != key)
				return 0;
			if (id)
				*id = sgi_ids_leaf(t)[i];
			return 1;
		}
		t = kids(t)[i];
	}
	return 0;
}

uint32_t sgi_ids_at(const struct sgi_ids *t, uint32_t i)
{
	_Alignas(8) unsigned char one[SGI_IDS_ONE_BYTES];
	t = one_leaf(one, t);
	while (t && t->level) {
		uint32_t j;
		for (j = 0; j < t->n && i >= kids(t)[j]->total; j++)
			i -= kids(t)[j]->total;
		if (j == t->n)
			return SGI_NIL;
		t = kids(t)[j];
	}
	return t && i < t->n ? sgi_ids_leaf(t)[i] : SGI_NIL;
}

uint64_t sgi_ids_last_key(const struct sgi_ids *t)
{
	return !t ? 0 : sgi_ids_inline(t) ? one_key(t) : ckeys(t)[t->n - 1];
}

/* --------------------------------------------------------------- boxes */
/* The union of n entry boxes into u, one min/max pass over the array: the
 * box pass sums every entry of each node it sums again, and two calls of
 * sgi_box_add_point per entry were half of the instructions of a commit
 * that moves one child of a group of 100k (callgrind).  An entry has
 * min <= max on every axis, or is empty with min FLT_MAX and max -FLT_MAX
 * (what sgi_box_empty leaves), which no min or max picks: the same floats
 * as adding both corners of every non-empty entry, without a branch. */
static void ebox_union(const struct ebox *e, uint32_t n, struct sgi_box *u)
{
	float lo[3], hi[3];
	uint32_t i;
	int a;
	memcpy(lo, u->min, sizeof lo);
	memcpy(hi, u->max, sizeof hi);
	for (i = 0; i < n; i++)
		for (a = 0; a < 3; a++) {
			lo[a] = e[i].min[a] < lo[a] ? e[i].min[a] : lo[a];
			hi[a] = e[i].max[a] > hi[a] ? e[i].max[a] : hi[a];
		}
	if (lo[0] <= hi[0]) {
		memcpy(u->min, lo, sizeof lo);
		memcpy(u->max, hi, sizeof hi);
		u->empty = 0;
	}
}

void sgi_ids_fix(struct sgi_ids *t, sgi_ids_box_fn fn, void *arg)
{
	struct sgi_box *u;
	uint32_t i;
	if (!t || sgi_ids_inline(t) || !(t->flags & SGI_IDS_STALE) || !boxed(t))
		return;
	u = bbox(t);
	sgi_box_empty(u);
	if (!eboxed(t)) { /* a small leaf: all of it */
		for (i = 0; i < t->n; i++)
			fn(arg, ids(t)[i], u);
	} else {
		/* Only the entries added or touched are summed again: a
		 * leaf costs one child's transform, an inner node one
		 * subtree's pass, whatever the list's length. */
		uint64_t m = *dirty(t) & all_bits(t->n);
		for (; m; m &= m - 1) {
			struct ebox *e = &eboxes(t)[i = (uint32_t)__builtin_ctzll(m)];
			struct sgi_box b;
			if (t->level) {
				sgi_ids_fix(kids(t)[i], fn, arg);
				b = *bbox(kids(t)[i]);
			} else {
				sgi_box_empty(&b);
				fn(arg, ids(t)[i], &b);
			}
			memcpy(e->min, b.min, sizeof e->min);
			memcpy(e->max, b.max, sizeof e->max);
		}
		ebox_union(eboxes(t), t->n, u);
		*dirty(t) = 0;
	}
	t->flags &= (uint8_t)~SGI_IDS_STALE;
}

/* ---------------------------------------------------------------- diff */
int sgi_ids_diff(const struct sgi_ids *from, const struct sgi_ids *to, sgi_ids_rm_fn rm, sgi_ids_add_fn add, void *arg)
{
	struct sgi_ids_it ia, ib;
	const struct sgi_ids *a, *b;
	uint32_t i = 0, j = 0;
	sgi_ids_it_init(&ia, from);
	sgi_ids_it_init(&ib, to);
	a = sgi_ids_it_next(&ia);
	b = sgi_ids_it_next(&ib);
	while (a || b) {
		if (a && b && a == b && !i && !j) { /* shared leaf: nothing changed here */
			a = sgi_ids_it_next(&ia);
			b = sgi_ids_it_next(&ib);
			continue;
		}
		if (a && i == a->n) {
			a = sgi_ids_it_next(&ia);
			i = 0;
			continue;
		}
		if (b && j == b->n) {
			b = sgi_ids_it_next(&ib);
			j = 0;
			continue;
		}
		if (a && (!b || ckeys(a)[i] < ckeys(b)[j])) {
			if (rm(arg, ckeys(a)[i]))
				return -1;
			i++;
		} else if (b && (!a || ckeys(b)[j] < ckeys(a)[i])) {
			if (add(arg, sgi_ids_leaf(b)[j], ckeys(b)[j]))
				return -1;
			j++;
		} else {
			i++;
			j++;
		}
	}
	return 0;
}
