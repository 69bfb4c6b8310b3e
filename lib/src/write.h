/*
 * write.h — how the manager's calls read and write (txn.c).
 *
 * Writer calls follow one shape, so that a refused call changes nothing:
 *
 *   1. validate every handle and argument (sgi_w_check in handle.c,
 *      sgi_w_lockcheck in lock.c);
 *   2. get writable versions (sgi_w_edit: a copy-on-write clone, identical
 *      to what readers see until changed) and allocate everything else;
 *   3. only then change the writable versions; nothing can fail here.
 *
 * A failure in 2 leaves clones that equal the published state, so
 * publishing or dropping them is the same to readers.
 */
#ifndef SGI_WRITE_H
#define SGI_WRITE_H

#include "internal.h"
#include "read.h"
#include "repl.h"

/* Internal status: the call waited for a node lock and must start over. */
#define SGI__RETRY ((sg_status)1000)

struct sgi_touch { uint8_t kind; uint32_t idx; };

struct sgi_txn {
	sg_scene *s;
	int implicit;
	int replay;       /* applying another process's change set (repl.c) */
	struct sgi_cs cs;  /* replicated scenes: what release() hands on */
	struct sgi_touch *t;
	size_t n, cap;
};

sg_status sgi_w_enter(sg_scene *s, const char *fn, struct sgi_txn **out);
sg_status sgi_w_leave(struct sgi_txn *tx, sg_status st);
/* Ends the transaction without committing (after a commit or an abort, or
 * an implicit one that touched nothing: sgi_w_wait) and gives the write
 * lock back. */
void sgi_w_close(struct sgi_txn *tx);

/* Runs one writer call, as its own transaction unless one is open, and
 * starts it over if it had to wait for a node lock.  The body (variadic so
 * that it may hold commas) sees `tx` and sets `st_`. */
#define SGI_WRITER_BODY(s, ...)                                              \
	do {                                                                \
		struct sgi_txn *tx;                                          \
		sg_status st_;                                              \
		for (;;) {                                                  \
			if ((st_ = sgi_w_enter((s), __func__, &tx)) != SG_OK) \
				return st_;                                 \
			__VA_ARGS__;                                        \
			if (st_ != SGI__RETRY)                               \
				return sgi_w_leave(tx, st_);                 \
		}                                                           \
	} while (0)
#define SGI_WRITER(s, call) SGI_WRITER_BODY(s, st_ = (call))

const struct sgi_ver *sgi_w_peek(struct sgi_txn *tx, int kind, uint32_t idx);
struct sgi_ver *sgi_w_edit(struct sgi_txn *tx, int kind, uint32_t idx);
sg_status sgi_w_create(struct sgi_txn *tx, int kind, uint32_t *idx, struct sgi_ver **v);
/* Replaces the writable version by a tombstone; the slot is destroyed at
 * commit.  Fails only with SG_ENOMEM. */
sg_status sgi_w_kill(struct sgi_txn *tx, int kind, uint32_t idx);
void sgi_w_flag(struct sgi_txn *tx, int kind, uint32_t idx, uint32_t flags);
/* SG_OK if no other thread holds the node's lock; otherwise SG_EBUSY in an
 * explicit transaction, or waits and answers SGI__RETRY. */
sg_status sgi_w_lockcheck(struct sgi_txn *tx, uint32_t idx, const char *fn);
/* The subtree part alone: no other thread's subtree lock covers node idx
 * (any ancestor-or-self).  Primitive edits check it for every owner. */
sg_status sgi_w_subcheck(struct sgi_txn *tx, uint32_t idx, const char *fn);
/* Whether the calling thread holds node idx's lock or a subtree lock on it. */
int sgi_w_holds_lock(struct sgi_txn *tx, uint32_t idx);
/* A graph walk's mark, held by no node slot yet (txn.c). */
uint32_t sgi_w_stamp(sg_scene *s);
/*
 * (lock.c) A conflict with another thread's lock whose owner field is *field (now
 * `value`).  Waits for it to change, or for its owner's thread to end
 * (`owner`, may be NULL), and answers SGI__RETRY — only in an
 * implicit transaction that has touched nothing, by a thread that holds no
 * lock itself (no hold-and-wait, so no deadlock); SG_EBUSY otherwise.
 */
sg_status sgi_w_wait(struct sgi_txn *tx, _Atomic uint64_t *field, uint64_t value, struct sgi_life *owner,
                    const char *fn, const char *what);
/* A key for a new relation: above every key any list holds (ids.c). */
static inline uint64_t sgi_w_key(struct sgi_txn *tx) { return ++tx->s->keys; }

/* Replicas (repl.c): a transaction that applies a change set.  install
 * takes the slot (created: at generation gen) with version v (NULL: a
 * tombstone) and change bits; it owns v whatever it answers. */
sg_status sgi_w_replay_open(sg_scene *s, struct sgi_txn **out);
sg_status sgi_w_install(struct sgi_txn *tx, int kind, uint32_t idx, int created, uint32_t gen, uint32_t flags,
                       struct sgi_ver *v);
sg_status sgi_w_replay_end(struct sgi_txn *tx, int commit);

#endif
