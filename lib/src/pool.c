/*
 * pool.c — preallocated object pools with free and allocated lists
 * (paper 4.2).
 *
 * Slots live in blocks of SGI_SLOT_BLOCK that are never moved or freed
 * before the scene, so a reader may index a slot while a writer grows the
 * pool: the block pointer is published with a store-release before
 * nslots grows past it (readers check nslots with acquire first).
 *
 * Lists: the free list and the allocated list are writer-private (write
 * lock).  A destroyed object's slot cannot go back on the free list at
 * once: readers with older snapshots may still reach it.  The reclaimer
 * hands it back through the return list, under its own small mutex, and
 * the writer drains that list when the free list is empty.
 */
#include <stdlib.h>

#include "internal.h"

static int add_block(struct sgi_pool *p)
{
	uint32_t n = atomic_load_explicit(&p->nslots, memory_order_relaxed);
	uint32_t bi = n / SGI_SLOT_BLOCK, i;
	struct sgi_block *b;
	if (bi >= SGI_POOL_MAX_BLOCKS)
		return -1;
	b = sgi_calloc(1, sizeof *b);
	if (!b)
		return -1;
	for (i = 0; i < SGI_SLOT_BLOCK; i++) {
		struct sgi_slot *sl = &b->slot[i];
		sl->next = sl->prev = SGI_NIL;
		atomic_init(&b->head[i], NULL);
		atomic_init(&sl->gen, 0);
	}
	/* Release: a reader that sees the new nslots sees the block. */
	atomic_store_explicit(&p->blocks[bi], b, memory_order_release);
	atomic_store_explicit(&p->nslots, n + SGI_SLOT_BLOCK, memory_order_release);
	return 0;
}

/* p is zeroed memory (the scene is calloc'd): clearing it again here
 * would write the whole block directory, 512 KB, where a small scene uses
 * a page of it (internal.h). */
int sgi_pool_init(struct sgi_pool *p, int kind, const sg_pool_config *cfg, uint8_t tag)
{
	p->kind = (uint8_t)kind;
	p->tag = tag;
	p->cfg = *cfg;
	p->free_head = p->alloc_head = p->ret_head = SGI_NIL;
	atomic_init(&p->nslots, 0);
	atomic_init(&p->gate, UINT64_MAX);
	if (pthread_mutex_init(&p->ret_mtx, NULL) != 0)
		return -1;
	p->cap = cfg->initial;
	while (atomic_load_explicit(&p->nslots, memory_order_relaxed) < p->cap)
		if (add_block(p) != 0) {
			sgi_pool_fini(p);
			return -1;
		}
	return 0;
}

void sgi_pool_fini(struct sgi_pool *p)
{
	uint32_t i;
	for (i = 0; i < SGI_POOL_MAX_BLOCKS; i++) {
		struct sgi_block *b = atomic_load_explicit(&p->blocks[i], memory_order_relaxed);
		if (!b)
			break;
		for (uint32_t j = 0; j < SGI_SLOT_BLOCK; j++)
			sgi_free(b->slot[j].lk);
		sgi_free(b);
		atomic_store_explicit(&p->blocks[i], NULL, memory_order_relaxed);
	}
	pthread_mutex_destroy(&p->ret_mtx);
}

static void link_alloc(struct sgi_pool *p, uint32_t idx)
{
	struct sgi_slot *sl = sgi_pool_slot(p, idx);
	sl->prev = SGI_NIL;
	sl->next = p->alloc_head;
	if (p->alloc_head != SGI_NIL)
		sgi_pool_slot(p, p->alloc_head)->prev = idx;
	p->alloc_head = idx;
}

static void unlink_alloc(struct sgi_pool *p, uint32_t idx)
{
	struct sgi_slot *sl = sgi_pool_slot(p, idx);
	if (sl->prev != SGI_NIL)
		sgi_pool_slot(p, sl->prev)->next = sl->next;
	else
		p->alloc_head = sl->next;
	if (sl->next != SGI_NIL)
		sgi_pool_slot(p, sl->next)->prev = sl->prev;
	sl->next = sl->prev = SGI_NIL;
}

static void drain_returns(struct sgi_pool *p)
{
	uint32_t idx;
	pthread_mutex_lock(&p->ret_mtx);
	idx = p->ret_head;
	p->ret_head = SGI_NIL;
	pthread_mutex_unlock(&p->ret_mtx);
	/* The return list links through next; splice it onto the free list. */
	while (idx != SGI_NIL) {
		struct sgi_slot *sl = sgi_pool_slot(p, idx);
		uint32_t nx = sl->next;
		sl->next = p->free_head;
		p->free_head = idx;
		idx = nx;
	}
}

static sg_status grow(struct sgi_pool *p, uint32_t need)
{
	while (p->cap < need) {
		uint32_t g = p->cfg.block ? p->cfg.block : SGI_SLOT_BLOCK;
		if (!p->cfg.grow || p->cap >= p->cfg.max)
			return SG_EFULL;
		if (g > p->cfg.max - p->cap)
			g = p->cfg.max - p->cap;
		while (atomic_load_explicit(&p->nslots, memory_order_relaxed) < p->cap + g)
			if (add_block(p) != 0)
				return SG_ENOMEM;
		p->cap += g;
	}
	return SG_OK;
}

/* The slot leaves the free state: its lock record (if any) unlocked, allocated list. */
static void take(struct sgi_pool *p, uint32_t idx)
{
	struct sgi_slot *sl = sgi_pool_slot(p, idx);
	sl->live = 1;
	sl->pending = NULL;
	sl->flags = 0;
	if (sl->lk) { /* kept for waiters still reading it (internal.h) */
		sl->lk->depth = sl->lk->sub_depth = 0;
		atomic_store_explicit(&sl->lk->owner, 0, memory_order_relaxed);
		atomic_store_explicit(&sl->lk->sub_owner, 0, memory_order_relaxed);
	}
	link_alloc(p, idx);
	p->live++;
}

/* The first free slot the gate allows, among the first `scan`; unlinked.
 * Without a gate that is the head, at once. */
static uint32_t pick_free(struct sgi_pool *p, uint32_t scan)
{
	uint64_t gate = atomic_load_explicit(&p->gate, memory_order_relaxed);
	uint32_t *link = &p->free_head;
	while (*link != SGI_NIL && scan--) {
		struct sgi_slot *sl = sgi_pool_slot(p, *link);
		if (sl->freed <= gate) {
			uint32_t idx = *link;
			*link = sl->next;
			return idx;
		}
		link = &sl->next;
	}
	return SGI_NIL;
}

sg_status sgi_pool_alloc(struct sgi_pool *p, uint32_t *out)
{
	uint32_t idx;
	struct sgi_slot *sl;
	sg_status st;
	if (p->free_head == SGI_NIL)
		drain_returns(p);
	if ((idx = pick_free(p, 64)) == SGI_NIL) {
		if (p->used >= p->cap && (st = grow(p, p->used + 1)) != SG_OK &&
		    (idx = pick_free(p, UINT32_MAX)) == SGI_NIL)
			return st;
		if (idx == SGI_NIL)
			idx = p->used++;
	}
	sl = sgi_pool_slot(p, idx);
	atomic_store_explicit(&sl->gen, sgi_handle_next_gen(atomic_load_explicit(&sl->gen, memory_order_relaxed), p->tag),
	                      memory_order_relaxed);
	take(p, idx);
	*out = idx;
	return SG_OK;
}

/* The free-list link that points at idx, or NULL: slot idx is not free
 * (yet); idx below used. */
static uint32_t *free_link(struct sgi_pool *p, uint32_t idx)
{
	uint32_t *link = &p->free_head;
	drain_returns(p);
	while (*link != SGI_NIL && *link != idx)
		link = &sgi_pool_slot(p, *link)->next;
	return *link == idx ? link : NULL;
}

/*
 * A replica takes the slot its origin chose (repl.c).  The slot is free in
 * the replicated state, but here it may still wait for the reclaimer: then
 * SG_EBUSY, and the caller comes back after the grace period.  The free
 * list is singly linked, so this is a scan; replicas only, one per create.
 */
sg_status sgi_pool_alloc_at(struct sgi_pool *p, uint32_t idx, uint32_t gen)
{
	sg_status st = SG_OK;
	uint32_t *link;
	if (idx >= p->used) {
		if (idx >= p->cap && (st = grow(p, idx + 1)) != SG_OK)
			return st;
		while (p->used < idx) { /* the skipped slots are free, in order */
			sgi_pool_slot(p, p->used)->next = p->free_head;
			p->free_head = p->used++;
		}
		p->used++;
	} else if ((link = free_link(p, idx)) != NULL)
		*link = sgi_pool_slot(p, idx)->next;
	else
		return SG_EBUSY;
	atomic_store_explicit(&sgi_pool_slot(p, idx)->gen, gen, memory_order_relaxed);
	take(p, idx);
	return SG_OK;
}

sg_status sgi_pool_free_at(struct sgi_pool *p, uint32_t idx)
{
	sg_status st;
	if (idx >= p->used)
		return idx >= p->cap && (st = grow(p, idx + 1)) != SG_OK ? st : SG_OK;
	return free_link(p, idx) ? SG_OK : SG_EBUSY;
}

void sgi_pool_unalloc(struct sgi_pool *p, uint32_t idx)
{
	struct sgi_slot *sl = sgi_pool_slot(p, idx);
	unlink_alloc(p, idx);
	sl->live = 0;
	sl->next = p->free_head;
	p->free_head = idx;
	p->live--;
}

/* Called by the writer when an object is destroyed: leaves the allocated
 * list now; the slot itself comes back through sgi_pool_return later. */
void sgi_pool_release(struct sgi_pool *p, uint32_t idx)
{
	unlink_alloc(p, idx);
	p->live--;
}

void sgi_pool_return(struct sgi_pool *p, uint32_t idx)
{
	struct sgi_slot *sl = sgi_pool_slot(p, idx);
	pthread_mutex_lock(&p->ret_mtx);
	sl->next = p->ret_head;
	p->ret_head = idx;
	pthread_mutex_unlock(&p->ret_mtx);
}
