/*
 * internal.h — the core's data model, shared by every file of the core.
 *
 * Identity and state are apart (see sync.h for the full argument):
 *
 *   struct sgi_slot  identity: preallocated in pools, never moves, never
 *                    freed before the scene.  A handle names a slot and a
 *                    generation.
 *   struct sgi_ver   state: an immutable version, newest first in a chain
 *                    hung from the slot's head, tagged with the commit
 *                    number (seq) that published it.
 *
 * Names: sg_ and SG_ are the API (lib/include/sg/, exported); everything
 * of the library's inside is sgi_ and SGI_, so that a reader of any file
 * sees at a glance what a user can call.
 *
 * Writer-private fields (marked W) are touched only under the write lock.
 * Fields marked R are read by readers and written only before publication.
 */
#ifndef SGI_INTERNAL_H
#define SGI_INTERNAL_H

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <sys/types.h>

#include "sg/sg.h"
#include "cache_key.h"
#include "handle.h"
#include "sync.h"

/* ---------------------------------------------------------- allocation */
/* Every allocation of the library goes through these (alloc.c), so that a
 * test build can fail the N-th one. */
void *sgi_malloc(size_t n);
void *sgi_calloc(size_t m, size_t n);
/* n bytes starting on a cache line (freed with sgi_free). */
void *sgi_malloc_lines(size_t n);
void *sgi_realloc(void *p, size_t n);
void sgi_free(void *p);
/* img (empty, or owning its pixels) made a w x h image: kept as it is if
 * it is one already (its pixels not cleared), else freed and allocated
 * (image.c).  On failure img is left empty.  Why it keeps: an image of a
 * frame's size is a fresh mapping of pages each time it is allocated
 * (the library's trim threshold fixes glibc's mmap threshold, render/
 * malloc_tune.c), and a copy into it faults every page in again. */
sg_status sgi_image_fit(sg_image *img, int w, int h);

/* -------------------------------------------------------------- errors */
/* Records a detailed message for sg_errmsg() and returns code. */
sg_status sgi_err(sg_status code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Sets this thread's message to one another thread recorded (whole, as
 * sg_errmsg() gave it there) and returns code: a wall's tile threads. */
sg_status sgi_err_relay(sg_status code, const char *msg);

/* -------------------------------------------------- blobs (heavy data) */
/*
 * Immutable, reference-counted arrays: vertex arrays, texels, id lists.
 * Versions share them; copy-on-write of a version only takes references.
 * Refcounts are atomic because the reclaimer thread drops references while
 * writers take them.
 */
struct sgi_blob {
	_Atomic uint32_t refs;
	uint32_t count; /* elements */
	uint32_t elem;  /* bytes per element */
	void *data;
	sg_free_fn free_fn; /* borrowed data: called at the last unref */
	void *free_arg;
	_Alignas(16) unsigned char inline_data[]; /* copied data lives here */
};

struct sgi_blob *sgi_blob_copy(const void *data, uint32_t count, uint32_t elem);
struct sgi_blob *sgi_blob_borrow(const void *data, uint32_t count, uint32_t elem, sg_free_fn fn,
                               void *arg);
static inline struct sgi_blob *sgi_blob_ref(struct sgi_blob *b)
{
	/* Relaxed: the caller already holds a reference, so b cannot die. */
	if (b)
		atomic_fetch_add_explicit(&b->refs, 1, memory_order_relaxed);
	return b;
}
void sgi_blob_unref(struct sgi_blob *b);

/* ------------------------------------------------ id lists (ids.c) */
/*
 * Children, parents, primitives and owners: persistent B+-trees of (id,
 * key) entries in key order, which is the order of the calls that added
 * them.  Versions share them; an edit copies one path.  NULL is the empty
 * list.  ids.c has the shape and the reclamation argument.
 */
struct sgi_box { float min[3], max[3]; int empty; };

#define SGI_IDS_DEPTH 10 /* levels at most (ids.c compacts before more) */
struct sgi_ids {
	_Atomic uint32_t refs;
	uint8_t level;     /* 0: a leaf of ids */
	uint8_t flags;     /* SGI_IDS_STALE: box not summed yet (only nodes an
	                      open transaction made); SGI_IDS_BOXED: sums boxes */
	uint16_t n;        /* entries here: ids (leaf) or subtrees */
	uint32_t total;    /* ids in this subtree */
	/* A leaf's uint32 ids[n] right after the 12-byte header, then
	 * (8-aligned) uint64 keys[n]; an inner node's subtree pointers[n] from
	 * byte 16, then their largest keys[n].  Then, in a children list, the
	 * boxes (ids.c).  No padding before the ids: a one-entry leaf (a
	 * list shrunk to one; one made with one entry is inline, below) is
	 * 24 bytes, a 32-byte malloc chunk instead of 48. */
	_Alignas(4) unsigned char data[];
};
enum { SGI_IDS_STALE = 1, SGI_IDS_BOXED = 2, SGI_IDS_ROOMY = 4 }; /* ROOMY: ids.c, "In place" */

/*
 * A list of one entry is no node at all: the pointer itself, odd, holds
 * the id and the key (ids.c, "One entry inline").  Most lists are a node's
 * one parent or one primitive, and a 32-byte node each was an eighth of
 * the heap of a scene of a million leaves.  Only the functions below read
 * a list; a leaf that the iterator hands out is always a real node (an
 * inline list's is built in the iterator).  Boxed lists are never inline.
 */
static inline int sgi_ids_inline(const struct sgi_ids *t) { return ((uintptr_t)t & 1) != 0; }
/* Room for an inline list read as a leaf of one: the 12-byte header, its
 * id, then its key 8-aligned. */
#define SGI_IDS_ONE_BYTES 24

struct sgi_ids *sgi_ids_ref(const struct sgi_ids *t);
void sgi_ids_unref(struct sgi_ids *t);
static inline uint32_t sgi_ids_count(const struct sgi_ids *t) { return !t ? 0 : sgi_ids_inline(t) ? 1 : t->total; }
static inline const uint32_t *sgi_ids_leaf(const struct sgi_ids *leaf) { return (const uint32_t *)leaf->data; }
const uint64_t *sgi_ids_leaf_keys(const struct sgi_ids *leaf);
/* New lists in *out (NULL: empty); 0, -1 when out of memory, 1 when key
 * is not there (remove).  The source list is unchanged.  append wants a
 * key above every key of the list (boxed: a new list sums its entries'
 * boxes, as children lists do). */
int sgi_ids_append(const struct sgi_ids *t, uint32_t id, uint64_t key, int boxed, struct sgi_ids **out);
/* Appends to the writable list *t: in place where only *t holds the nodes
 * it writes (ids.c, "In place"), else as sgi_ids_append, replacing *t.
 * 0, or -1 out of memory with *t unchanged. */
int sgi_ids_push(struct sgi_ids **t, uint32_t id, uint64_t key, int boxed);
int sgi_ids_remove(const struct sgi_ids *t, uint64_t key, struct sgi_ids **out);
/* Marks key's entry of the writable list *t for the box pass to sum
 * again: in place where only *t holds the path to it, else on a copy of
 * the path that replaces *t.  0, 1 (no such key) or -1 (out of memory),
 * *t unchanged unless 0. */
int sgi_ids_mark(struct sgi_ids **t, uint64_t key);
/* Linear: the first entry naming id (for short lists: the other end of a
 * relation is searched by key). */
int sgi_ids_find(const struct sgi_ids *t, uint32_t id, uint64_t *key);
/* Logarithmic, by key. */
int sgi_ids_find_key(const struct sgi_ids *t, uint64_t key, uint32_t *id);
uint32_t sgi_ids_at(const struct sgi_ids *t, uint32_t i); /* SGI_NIL past the end */
uint64_t sgi_ids_last_key(const struct sgi_ids *t);

/* Leaves in order: contiguous runs of ids for loops. */
struct sgi_ids_it {
	const struct sgi_ids *st[SGI_IDS_DEPTH + 1];
	uint16_t at[SGI_IDS_DEPTH + 1];
	int d;
	_Alignas(8) unsigned char one[SGI_IDS_ONE_BYTES]; /* an inline list's leaf */
};
void sgi_ids_it_init(struct sgi_ids_it *it, const struct sgi_ids *t);
const struct sgi_ids *sgi_ids_it_next(struct sgi_ids_it *it);
/* for (each id x of list t) body — x in scope of body. */
#define SGI_IDS_EACH(t, x, body)                                                   \
	do {                                                                      \
		struct sgi_ids_it it_;                                             \
		const struct sgi_ids *l_;                                          \
		sgi_ids_it_init(&it_, (t));                                        \
		while ((l_ = sgi_ids_it_next(&it_)))                               \
			for (uint32_t j_ = 0; j_ < l_->n; j_++) {                 \
				uint32_t x = sgi_ids_leaf(l_)[j_];                 \
				body;                                             \
			}                                                         \
	} while (0)

/* Sums the stale nodes' boxes: fn adds entry id's bounds to acc (called
 * for the entries added or touched since the last pass only).  sgi_ids_box
 * is the union (a children list's, after a pass; NULL for none). */
typedef void (*sgi_ids_box_fn)(void *arg, uint32_t id, struct sgi_box *acc);
void sgi_ids_fix(struct sgi_ids *t, sgi_ids_box_fn fn, void *arg);
const struct sgi_box *sgi_ids_box(const struct sgi_ids *t);
/* What turns `from` into `to`: removed keys, then appended entries, in key
 * order; leaves both share are skipped.  Stops at a callback's nonzero. */
typedef int (*sgi_ids_rm_fn)(void *arg, uint64_t key);
typedef int (*sgi_ids_add_fn)(void *arg, uint32_t id, uint64_t key);
int sgi_ids_diff(const struct sgi_ids *from, const struct sgi_ids *to, sgi_ids_rm_fn rm, sgi_ids_add_fn add, void *arg);

/* ------------------------------------------------------------ versions */
enum sgi_kind { SGI_K_NODE = 0, SGI_K_PRIM, SGI_K_TEX, SGI_K_COUNT };

struct sgi_ver {
	struct sgi_ver *older; /* R: next older version; never followed once
	                         this version's seq <= every live snapshot */
	uint64_t seq;         /* R: commit that published it */
	uint32_t gen;         /* R: generation of the object it belongs to */
	uint8_t kind;
	uint8_t dead;         /* R: tombstone of a destroyed object */
};

struct sgi_params { /* scene parameters, shared between versions */
	_Atomic uint32_t refs;
	uint32_t has; /* SGI_HAS_* */
	sg_camera3d cam3d;
	sg_camera2d cam2d;
	uint8_t light_on[SG_MAX_LIGHTS];
	sg_light lights[SG_MAX_LIGHTS];
	float background[4];
	sg_fog fog;
	uint8_t clip_on[SG_MAX_CLIP_PLANES];
	float clip[SG_MAX_CLIP_PLANES][4];
};
enum { SGI_HAS_CAM3D = 1, SGI_HAS_CAM2D = 2, SGI_HAS_LIGHTS = 4, SGI_HAS_BG = 8, SGI_HAS_FOG = 16,
       SGI_HAS_CLIP = 32 };

/*
 * Lines by reader: versions are blocks of the arena (slab.h), so they
 * start on a cache line, and are two lines long (docs/design.md, "Memory
 * per node").
 * - Line 0 is all the view stage reads of the common leaf (a translation
 *   over one primitive, drawn whole inside the frustum): header, mask, the
 *   sealed summary of the rest, its properties' block (whose packing goes
 *   into the draw list by address, render/dlist.h) and the translation
 *   column.
 * - Line 1: what groups and culled leaves read: children, parameters, the
 *   primitive list past one, the bounds (the bounding sphere is theirs:
 *   sgi_node_sphere), the out-of-line block (whose first line is the
 *   local matrix of a node that does more than translate), the parents.
 * The properties are interned (props_intern.h): nodes that set the same
 * ones share one block, as a scene's leaves share a few materials.
 * The local matrix is not in the version: with no block it is the
 * translation by col (every other factor is at its default, see
 * sgi_node_ext), and a node with a block keeps it there (sgi_node_local).
 * A plain leaf so spends no line on a matrix it does not need.
 * The sealed fields summarise colder ones, so that the common case never
 * touches those; names, transform components, LOD ranges and the user
 * value are writers' and getters' (sgi_node_ext).
 */
struct sgi_props_blk;
struct sgi_node_ver {
	struct sgi_ver v;
	uint32_t mask;
	uint8_t kind;            /* sg_node_kind */
	uint8_t identity;        /* the local matrix is the identity (skip it when drawing) */
	uint8_t psets;           /* sealed: SGI_PSETS_* (props' set mask, summarised) */
	uint8_t lod_mode;
	/* The props as set, interned (NULL: none); sg_node_get_props
	 * unpacks them, a field not set reading as 0. */
	struct sgi_props_blk *props;
	uint8_t empty;           /* the bounds are empty (bmin, bmax unused) */
	uint8_t has_cb;          /* sealed: some callback is set */
	uint8_t nprim;           /* sealed: prims' count if <= 1, else SGI_NODE_PRIMS_OUT */
	uint8_t xlate;           /* sealed: SGI_XLATE: the local matrix only translates
	                            (by col) | SGI_XLATE_LEAF: and no children, params
	                            or callbacks, one primitive (the view's plain leaf) */
	uint32_t prim0;          /* sealed: prims' first id when nprim == 1 */
	float col[4];            /* the local matrix's last column, kept current by
	                            sgi_node_compose_local (with no block, the
	                            translation and a 1: the matrix itself);
	                            loaded whole (a column built from three
	                            floats and a 1 is a store-forwarding stall) */
	/* line 1 */
	struct sgi_ids *children;
	struct sgi_params *params; /* NULL when none */
	struct sgi_ids *prims;
	float bmin[3], bmax[3];  /* bounds, node frame, unless empty (sgi_node_box) */
	struct sgi_node_ext *ext; /* the rest; NULL: all defaults (sgi_node_ext) */
	struct sgi_ids *parents;
};
_Static_assert(sizeof(struct sgi_node_ver) == 128, "a node version is two lines");
/* What a node's own props set, sealed into line 0 (the view's tests). */
enum { SGI_PSETS_ANY = 1, SGI_PSETS_OPACITY = 2 };

/* n's bounds, node frame. */
static inline void sgi_node_box(const struct sgi_node_ver *n, struct sgi_box *out)
{
	memcpy(out->min, n->bmin, sizeof out->min);
	memcpy(out->max, n->bmax, sizeof out->max);
	out->empty = n->empty;
}
/* Sets n's bounds; empty ones as zeros, so that every replica's bytes
 * (and digest, kind.c) agree. */
static inline void sgi_node_box_set(struct sgi_node_ver *n, const struct sgi_box *b)
{
	n->empty = (uint8_t)(b->empty != 0);
	if (n->empty) {
		memset(n->bmin, 0, sizeof n->bmin);
		memset(n->bmax, 0, sizeof n->bmax);
		return;
	}
	memcpy(n->bmin, b->min, sizeof n->bmin);
	memcpy(n->bmax, b->max, sizeof n->bmax);
}
/* n's bounding sphere, node frame, returning its radius: the bounds'
 * centre and half diagonal (0 and 0 when empty).  Not kept: a reader
 * derives it in a few flops from the line it reads anyway. */
static inline float sgi_node_sphere(const struct sgi_node_ver *n, float c[3])
{
	float r2 = 0;
	if (n->empty) {
		c[0] = c[1] = c[2] = 0;
		return 0;
	}
	for (int i = 0; i < 3; i++) {
		float h = 0.5f * (n->bmax[i] - n->bmin[i]);
		c[i] = 0.5f * (n->bmax[i] + n->bmin[i]);
		r2 += h * h;
	}
	return sqrtf(r2);
}

/*
 * What few nodes set — callbacks, switch and LOD parameters, rotation,
 * scale, explicit matrix, name, user value — lives out of line, so that a
 * plain leaf's version is 128 bytes, not 704 (docs/design.md, "Memory per
 * node"); so do the translation and the local matrix of a node that has
 * such a block (a node without one only translates).
 * Versions share it as they share id lists (a counted reference of the
 * node kind's descriptor, kind.c): a clone takes a reference, and a
 * setter writes through sgi_node_ext_mut (ver.c).
 *
 * Reclamation invariant: a block is immutable once a published version
 * holds it.  sgi_node_ext_mut writes one in place only when the writable
 * version is its only holder (refs == 1, read with acquire after every
 * other holder's release), and a published version holding it would count;
 * otherwise it copies.  A block is freed with its last holder, so a reader
 * that reached a version reaches its block until that version's grace
 * period ends.
 */
struct sgi_node_ext {
	/* T*R*S*M, kept current (sgi_node_compose_local); first and
	 * line-aligned (blocks come from sgi_malloc_lines), so the view's
	 * one read of a block is one line. */
	_Alignas(64) float local[16];
	_Atomic uint32_t refs;
	int32_t switch_index;
	sg_view_cb_t view_pre, view_post;
	sg_render_cb_t render_pre, render_post;
	sg_switch_cb_t switch_cb;
	void *view_user, *render_user, *switch_user;
	float lod[SG_LOD_MAX];
	uint8_t lod_count;
	/* Translate: with no block, the version's col[0..2] instead (the
	 * local matrix is then the translation alone). */
	float t[3];
	float r[4], sc[3];       /* rotate (quaternion xyzw), scale */
	float m[16];             /* explicit matrix */
	uint64_t user;
	char name[SG_NAME_MAX];
};
extern const struct sgi_node_ext sgi_node_ext_none; /* the defaults (kind.c) */
static inline const struct sgi_node_ext *sgi_node_ext(const struct sgi_node_ver *n)
{
	return n->ext ? n->ext : &sgi_node_ext_none;
}
/* n's local matrix: its block's, or, with none, the translation by col
 * built in tmp. */
static inline const float *sgi_node_local(const struct sgi_node_ver *n, float tmp[16])
{
	if (n->ext)
		return n->ext->local;
	memset(tmp, 0, 12 * sizeof *tmp);
	tmp[0] = tmp[5] = tmp[10] = 1;
	memcpy(tmp + 12, n->col, sizeof n->col);
	return tmp;
}
/* Makes x, a copy of the defaults, the block of a node that had none:
 * every factor but T at its default, so its matrix is the translation by
 * col (sgi_node_ext_mut, and a replica's decode, repl.c). */
static inline void sgi_node_ext_take_col(struct sgi_node_ext *x, const float col[4])
{
	memcpy(x->t, col, sizeof x->t);
	memcpy(x->local + 12, col, 4 * sizeof *col);
}
/* W: n's block, writable (a private copy if shared); NULL when out of
 * memory, n unchanged.  Call before changing anything (write.h). */
struct sgi_node_ext *sgi_node_ext_mut(struct sgi_node_ver *n);
void sgi_node_ext_unref(struct sgi_node_ext *x);


/* What the view and render stages read (type, texture, key, positions)
 * is in the first cache line. */
struct sgi_prim_ver {
	struct sgi_ver v;
	uint8_t type;
	uint32_t tex;                     /* texture slot + 1, 0 for none */
	uint32_t tex_gen;
	sgi_cache_key key;                 /* context cache key (cache_key.h) */
	struct sgi_blob *a[SG_ATTR_COUNT]; /* arrays, NULL when absent */
	struct sgi_ids *owners;            /* nodes holding it */
	struct sgi_box box;
};

struct sgi_tex_ver {
	struct sgi_ver v;
	int width, height;
	struct sgi_blob *texels;
	sg_texture_params params;
	sgi_cache_key key_id, key_data; /* context cache keys (cache_key.h) */
	struct sgi_blob *owners; /* ids of prims using it (bounds-free, for destroy) */
};

/* xlate's bits (sgi_node_seal). */
enum { SGI_XLATE = 1, SGI_XLATE_LEAF = 2 };

/* nprim's value when the prims are in the list only (more than one). */
#define SGI_NODE_PRIMS_OUT 0xff

/* The node's prim ids: the sealed copy when there is one (a leaf's single
 * primitive costs no extra cache line), else the list's first leaf; *more
 * is the rest (sgi_ids_it) when the list has more than one leaf. */
static inline const uint32_t *sgi_node_prims(const struct sgi_node_ver *n, uint32_t *count, int *more)
{
	*more = 0;
	if (n->nprim != SGI_NODE_PRIMS_OUT) {
		*count = n->nprim;
		return &n->prim0;
	}
	if (n->prims->level) {
		*more = 1;
		*count = 0;
		return NULL;
	}
	*count = n->prims->n;
	return sgi_ids_leaf(n->prims);
}

/* Downcasts from a version to its kind's struct. */
#define SGI_NODE(v) ((struct sgi_node_ver *)(v))
#define SGI_PRIM(v) ((struct sgi_prim_ver *)(v))
#define SGI_TEX(v) ((struct sgi_tex_ver *)(v))
#define SGI_CNODE(v) ((const struct sgi_node_ver *)(v))
#define SGI_CPRIM(v) ((const struct sgi_prim_ver *)(v))
#define SGI_CTEX(v) ((const struct sgi_tex_ver *)(v))

/* ---------------------------------------------------------- slots/pools */
#define SGI_NIL UINT32_MAX
#define SGI_SLOT_BLOCK 1024u
/* The directory is flat (a reader's slot is two loads, blocks[i >> 10]
 * then the slot) and sits in the scene: 512 KB a pool, of which a scene
 * of N nodes writes N / 128 bytes.  The scene is calloc'd, which for a
 * block this size is usually fresh zero pages, so the rest costs no
 * memory; once glibc's mmap threshold has grown past it, calloc clears
 * it instead (a one-time 1.5 MB memset per scene). */
#define SGI_POOL_MAX_BLOCKS (SG_POOL_SLOT_LIMIT / SGI_SLOT_BLOCK)

/* A node's lock state (lock.c), out of the slot: few nodes are ever
 * locked, and every slot would carry it.  Made by the first lock of the
 * slot, kept for the pool's life (sgi_pool_fini frees it): a waiter reads
 * an owner field through a pointer taken under the write lock, after
 * letting go of it, so the record must outlive any one object. */
struct sgi_slot_lock {
	_Atomic uint64_t owner;        /* W (under write lock): node lock holder tid */
	_Atomic uint64_t sub_owner;    /* W (under write lock): subtree lock holder tid */
	uint32_t depth;                /* owner only */
	uint32_t sub_depth;            /* owner only */
};

/* The writer's bookkeeping of one object: 48 bytes, one per node of a
 * scene of millions (docs/design.md, "Memory per node"). */
struct sgi_slot {
	struct sgi_ver *pending;        /* W: this transaction's new version */
	_Atomic uint32_t gen;          /* W writes; anyone reads for handle checks */
	uint32_t flags;                /* W: per-transaction change bits */
	uint32_t next, prev;           /* W: allocated list; free/return lists use next */
	uint32_t stamp;                /* W: visit stamp for graph walks (sgi_w_stamp) */
	uint8_t live;                  /* W: allocated, not destroyed (writer view) */
	uint8_t touched;               /* W: in the open transaction's list */
	uint8_t created;               /* W: created by the open transaction */
	uint8_t was_live;              /* W: live before the transaction touched it */
	struct sgi_slot_lock *lk;      /* W: NULL until the slot's first lock (lock.c) */
	uint64_t freed;                /* W: commit that destroyed the last object here */
};
_Static_assert(sizeof(struct sgi_slot) == 48, "a slot is 48 bytes");
enum { SGI_CH_DATA = 1, SGI_CH_BOUNDS = 2, SGI_CH_XFORM = 4, SGI_CH_TEXID = 8 };

/* Readers load nothing of a slot but its head: heads live apart from the
 * writer's bookkeeping, so that a traversal reads 8 to a cache line (the
 * children of a node are mostly neighbours) instead of one 56-byte slot
 * each. */
struct sgi_block {
	_Atomic(struct sgi_ver *) head[SGI_SLOT_BLOCK];
	struct sgi_slot slot[SGI_SLOT_BLOCK];
};

struct sgi_pool {
	uint8_t kind;
	uint8_t tag;             /* the scene's, in every generation (pool.c) */
	sg_pool_config cfg;
	_Atomic(struct sgi_block *) blocks[SGI_POOL_MAX_BLOCKS];
	_Atomic uint32_t nslots; /* slots with storage; readers bound-check here */
	uint32_t cap;            /* W: logical capacity (<= nslots) */
	uint32_t used;           /* W: high-water mark of slots handed out */
	uint32_t free_head;      /* W: free list */
	uint32_t alloc_head;     /* W: allocated list */
	uint32_t live;           /* W */
	pthread_mutex_t ret_mtx; /* slots handed back by the reclaimer */
	uint32_t ret_head;       /* under ret_mtx */
	/* Replicated scenes: a slot freed by commit F is reused only once
	 * F <= gate, the smallest pin on every rank (cluster.c); UINT64_MAX
	 * otherwise.  Relaxed: a stale, smaller gate only delays reuse. */
	_Atomic uint64_t gate;
};

static inline struct sgi_slot *sgi_pool_slot(struct sgi_pool *p, uint32_t idx)
{
	/* Acquire: pairs with the release that published a new block. */
	struct sgi_block *b = atomic_load_explicit(&p->blocks[idx / SGI_SLOT_BLOCK], memory_order_acquire);
	return &b->slot[idx % SGI_SLOT_BLOCK];
}

/* The slot's newest published version, or NULL. */
static inline _Atomic(struct sgi_ver *) *sgi_pool_head(struct sgi_pool *p, uint32_t idx)
{
	/* Acquire: as above. */
	struct sgi_block *b = atomic_load_explicit(&p->blocks[idx / SGI_SLOT_BLOCK], memory_order_acquire);
	return &b->head[idx % SGI_SLOT_BLOCK];
}

/* ----------------------------------------------------------- reclaim */
#define SGI_MAX_PINS 256
struct sgi_retired {
	struct sgi_retired *next;
	uint64_t seq; /* free once every pin >= seq (and after a grace period) */
	uint8_t op;   /* SGI_RT_* */
	uint8_t kind;
	uint32_t idx, gen;
	struct sgi_ver *ver;
};
enum { SGI_RT_VER = 0, SGI_RT_UNLINK, SGI_RT_SLOT };

typedef void (*sgi_slot_free_cb)(void *arg, int kind, uint32_t idx, uint32_t gen);
struct sgi_listener { struct sgi_listener *next; sgi_slot_free_cb fn; void *arg; };

struct sgi_reclaim {
	pthread_t thread;
	int running;               /* under mtx */
	pthread_mutex_t mtx;
	pthread_cond_t cond;       /* new work / stop */
	pthread_cond_t idle_cond;  /* quiesce waiters */
	struct sgi_retired *queue;  /* under mtx: handed over by writers */
	struct sgi_retired *queue_tail;
	uint64_t retired, processed; /* under mtx */
	int sleeping;              /* under mtx: waiting for work, wants a signal */
	int hurry;                 /* under mtx: quiesce waiters (no batching) */
	int started;               /* under mtx: the thread is inside the fork gate */
	_Atomic uint64_t pins[SGI_MAX_PINS]; /* UINT64_MAX: idle */
	uint8_t pin_used[SGI_MAX_PINS];      /* under mtx */
	struct sgi_listener *listeners;      /* under mtx */
};

/* ------------------------------------------------------------- scene */
/* Published counters: nodes, prims, textures, their slots, commits, seq. */
#define SGI_STATS_PUB 8
struct sgi_txn;
struct sgi_repl_ops;

struct sg_scene {
	struct sgi_sync *sync;
	struct sgi_pool pools[SGI_K_COUNT];
	_Atomic uint64_t seq;   /* last committed version number */
	uint64_t commits;       /* W */
	uint32_t stamp;         /* W: graph-walk stamps (sgi_w_stamp) */
	uint64_t keys;          /* W: last relation key handed out (sgi_w_key) */
	_Atomic uint64_t versions_live;
	struct sgi_reclaim rc;
	pthread_mutex_t lock_mtx; /* node-lock waits */
	pthread_cond_t lock_cond;
	_Atomic int pipes;        /* pipes attached (scene_destroy refuses) */
	/* Locks held now (node and subtree), W: lock.c. */
	struct sgi_held { uint32_t idx; uint8_t subtree; uint64_t owner; struct sgi_life *life; } *held;
	uint32_t nheld, capheld, nsub;
	uint64_t lock_visits;     /* W: nodes visited by lock checks (tests: cost) */
	/* A replica of a graph held by several processes (repl.h); set before
	 * any writer, then read-only. */
	const struct sgi_repl_ops *repl;
	void *repl_arg;
	/* sg_scene_stats_get's counters as of the last transaction's end,
	 * published by the writer under a sequence count (odd: being written),
	 * so that a reader of them waits for no writer (scene.c). */
	struct {
		_Atomic uint64_t gen;
		_Atomic uint64_t v[SGI_STATS_PUB];
	} pub;
};

/* Per-thread state. */
struct sgi_thread {
	uint64_t tid;        /* nonzero, unique per thread */
	struct sgi_txn *txn;  /* open transaction (explicit or implicit) */
	sg_scene *rscene;    /* scene of the open reader section */
	int rdepth;
	uint64_t rsnap;
	int locks_held;      /* node and subtree locks this thread holds */
};
struct sgi_thread *sgi_self(void);

/*
 * A thread's liveness, for locks that outlive their owner (lock.c): made
 * on a thread's first lock, cleared by a pthread key destructor when the
 * thread ends, freed when the thread and every held-table entry that
 * names it have let go.
 */
struct sgi_life {
	_Atomic int alive;
	_Atomic uint32_t refs;
};
struct sgi_life *sgi_self_life(void); /* NULL when out of memory */
void sgi_life_ref(struct sgi_life *l);
void sgi_life_unref(struct sgi_life *l); /* NULL is accepted */
static inline int sgi_life_dead(struct sgi_life *l)
{
	/* Acquire: pairs with the destructor's release, after the thread's
	 * last write call. */
	return l && !atomic_load_explicit(&l->alive, memory_order_acquire);
}

/* ------------------------------------------------------ core functions */
/* p: zeroed memory. */
int sgi_pool_init(struct sgi_pool *p, int kind, const sg_pool_config *cfg, uint8_t tag);
void sgi_pool_fini(struct sgi_pool *p);
sg_status sgi_pool_alloc(struct sgi_pool *p, uint32_t *idx); /* W */
void sgi_pool_unalloc(struct sgi_pool *p, uint32_t idx);     /* W: never-published slot */
/* W: SG_OK if slot idx can be taken now (growing the pool if needed),
 * SG_EBUSY while the reclaimer still has it; then takes it with gen. */
sg_status sgi_pool_free_at(struct sgi_pool *p, uint32_t idx);
sg_status sgi_pool_alloc_at(struct sgi_pool *p, uint32_t idx, uint32_t gen);
void sgi_pool_release(struct sgi_pool *p, uint32_t idx);     /* W: destroy committed */
void sgi_pool_return(struct sgi_pool *p, uint32_t idx);      /* reclaimer */

/* Version lifecycle (ver.c). */
/* Uninitialized room for a version of kind (its descriptor's size,
 * kind.h; freed by sgi_ver_free once it holds a version). */
struct sgi_ver *sgi_ver_alloc(int kind);
struct sgi_ver *sgi_ver_new(int kind);
struct sgi_ver *sgi_ver_clone(const struct sgi_ver *v);
void sgi_ver_free(struct sgi_ver *v);
void sgi_params_unref(struct sgi_params *p);

/*
 * Reader path: the newest version of slot idx visible at snapshot `snap`,
 * or NULL (slot unused then).  Safe only inside a reader section or while
 * holding a pin <= snap.
 */
static inline const struct sgi_ver *sgi_read_ver(sg_scene *s, int kind, uint32_t idx, uint64_t snap)
{
	struct sgi_pool *p = &s->pools[kind];
	const struct sgi_ver *v;
	if (idx >= atomic_load_explicit(&p->nslots, memory_order_acquire))
		return NULL;
	/* Acquire: pairs with the writer's store-release of the head, so the
	 * version's contents are visible; older links were set before that. */
	v = atomic_load_explicit(sgi_pool_head(p, idx), memory_order_acquire);
	while (v && v->seq > snap)
		v = v->older;
	return v;
}

/* Fork gate (fork_gate.c): a library thread on its own schedule allocates
 * only between enter and leave, and leaves only to block; sgi_fork forks
 * with no such thread inside the allocator. */
void sgi_fork_gate_enter(void);
void sgi_fork_gate_leave(void);
pid_t sgi_fork(void);

/* Reclaimer (reclaim.c). */
int sgi_reclaim_start(sg_scene *s);
void sgi_reclaim_stop(sg_scene *s);
void sgi_reclaim_hand(sg_scene *s, struct sgi_retired *list, uint64_t n); /* writer */
/* W (or before the scene is shared): publishes the counters that
 * sg_scene_stats_get reads. */
void sgi_stats_publish(sg_scene *s);
sg_status sgi_pin_acquire(sg_scene *s, int *pin);
/* The smallest pin (UINT64_MAX when none is set). */
uint64_t sgi_pins_min(sg_scene *s);
void sgi_pin_release(sg_scene *s, int pin);
static inline void sgi_pin_set(sg_scene *s, int pin, uint64_t snap)
{
	/* Release: the reclaimer reads pins with acquire after a grace period;
	 * see reclaim.c for why a pin set inside a reader section is seen. */
	atomic_store_explicit(&s->rc.pins[pin], snap, memory_order_release);
}
static inline void sgi_pin_clear(sg_scene *s, int pin)
{
	/* Release: every read of pinned versions happens before the reclaimer
	 * sees the pin move and frees them. */
	atomic_store_explicit(&s->rc.pins[pin], UINT64_MAX, memory_order_release);
}
sg_status sgi_listener_add(sg_scene *s, sgi_slot_free_cb fn, void *arg);
void sgi_listener_remove(sg_scene *s, sgi_slot_free_cb fn, void *arg);

/* Reader sections for the core's own callers (renderer): returns the snapshot. */
uint64_t sgi_core_read_begin(sg_scene *s);
void sgi_core_read_end(sg_scene *s);

/* Geometry helpers (bounds.c).  The empty box is inline: the kinds'
 * defaults (kind.c) start from it, and bounds.c reads those defaults, so
 * a call would tie the two files into a circle. */
static inline void sgi_box_empty(struct sgi_box *b)
{
	b->min[0] = b->min[1] = b->min[2] = FLT_MAX;
	b->max[0] = b->max[1] = b->max[2] = -FLT_MAX;
	b->empty = 1;
}
void sgi_box_add_point(struct sgi_box *b, const float p[3]);
void sgi_box_add_box(struct sgi_box *b, const struct sgi_box *o);
void sgi_box_add_transformed(struct sgi_box *b, const struct sgi_box *o, const float m[16]);
/* Column-major a * b and m * v, taken in double and saturated at +-FLT_MAX
 * (bounds.c: the non-finite rule).  out may alias an input. */
void sgi_mat4_mul_sat(const float *a, const float *b, float *out);
void sgi_mat4_mulv_sat(const float *m, const float *v, float *out);
void sgi_node_compose_local(struct sgi_node_ver *n);

#endif
