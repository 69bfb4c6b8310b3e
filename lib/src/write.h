/*
 * write.h — how the manager's calls read and write (txn.c).
 *
 * Writer calls follow one shape, so that a refused call changes nothing:
 *
 *   1. validate every handle and argument (sg_w_check in handle.c,
 *      sg_w_lockcheck in lock.c);
 *   2. get writable versions (sg_w_edit: a copy-on-write clone, identical
 *      to what readers see until changed) and allocate everything else;
 *   3. only then change the writable versions; nothing can fail here.
 *
 * A failure in 2 leaves clones that equal the published state, so
 * publishing or dropping them is the same to readers.
 */
#ifndef SG_WRITE_H
#define SG_WRITE_H

#include "internal.h"
#include "read.h"
#include "repl.h"

/* Internal status: the call waited for a node lock and must start over. */
#define SG__RETRY ((sg_status)1000)

struct sg_touch { uint8_t kind; uint32_t idx; };

struct sg_txn {
	sg_scene *s;
	int implicit;
	int replay;       /* applying another process's change set (repl.c) */
	struct sg_cs cs;  /* replicated scenes: what release() hands on */
	struct sg_touch *t;
	size_t n, cap;
};

sg_status sg_w_enter(sg_scene *s, const char *fn, struct sg_txn **out);
sg_status sg_w_leave(struct sg_txn *tx, sg_status st);
/* Ends the transaction without committing (after a commit or an abort, or
 * an implicit one that touched nothing: sg_w_wait) and gives the write
 * lock back. */
void sg_w_close(struct sg_txn *tx);

/* Runs one writer call, as its own transaction unless one is open, and
 * starts it over if it had to wait for a node lock.  The body (variadic so
 * that it may hold commas) sees `tx` and sets `st_`. */
#define SG_WRITER_BODY(s, ...)                                              \
	do {                                                                \
		struct sg_txn *tx;                                          \
		sg_status st_;                                              \
		for (;;) {                                                  \
			if ((st_ = sg_w_enter((s), __func__, &tx)) != SG_OK) \
				return st_;                                 \
			__VA_ARGS__;                                        \
			if (st_ != SG__RETRY)                               \
				return sg_w_leave(tx, st_);                 \
		}                                                           \
	} while (0)
#define SG_WRITER(s, call) SG_WRITER_BODY(s, st_ = (call))

const struct sg_ver *sg_w_peek(struct sg_txn *tx, int kind, uint32_t idx);
struct sg_ver *sg_w_edit(struct sg_txn *tx, int kind, uint32_t idx);
sg_status sg_w_create(struct sg_txn *tx, int kind, uint32_t *idx, struct sg_ver **v);
/* Replaces the writable version by a tombstone; the slot is destroyed at
 * commit.  Fails only with SG_ENOMEM. */
sg_status sg_w_kill(struct sg_txn *tx, int kind, uint32_t idx);
void sg_w_flag(struct sg_txn *tx, int kind, uint32_t idx, uint32_t flags);
/* SG_OK if no other thread holds the node's lock; otherwise SG_EBUSY in an
 * explicit transaction, or waits and answers SG__RETRY. */
sg_status sg_w_lockcheck(struct sg_txn *tx, uint32_t idx, const char *fn);
/* The subtree part alone: no other thread's subtree lock covers node idx
 * (any ancestor-or-self).  Primitive edits check it for every owner. */
sg_status sg_w_subcheck(struct sg_txn *tx, uint32_t idx, const char *fn);
/* Whether the calling thread holds node idx's lock or a subtree lock on it. */
int sg_w_holds_lock(struct sg_txn *tx, uint32_t idx);
/*
 * (lock.c) A conflict with another thread's lock whose owner field is *field (now
 * `value`).  Waits for it to change, or for its owner's thread to end
 * (`owner`, may be NULL), and answers SG__RETRY — only in an
 * implicit transaction that has touched nothing, by a thread that holds no
 * lock itself (no hold-and-wait, so no deadlock); SG_EBUSY otherwise.
 */
sg_status sg_w_wait(struct sg_txn *tx, _Atomic uint64_t *field, uint64_t value, struct sg_life *owner,
                    const char *fn, const char *what);
/* A key for a new relation: above every key any list holds (ids.c). */
static inline uint64_t sg_w_key(struct sg_txn *tx) { return ++tx->s->keys; }

/* Replicas (repl.c): a transaction that applies a change set.  install
 * takes the slot (created: at generation gen) with version v (NULL: a
 * tombstone) and change bits; it owns v whatever it answers. */
sg_status sg_w_replay_open(sg_scene *s, struct sg_txn **out);
sg_status sg_w_install(struct sg_txn *tx, int kind, uint32_t idx, int created, uint32_t gen, uint32_t flags,
                       struct sg_ver *v);
sg_status sg_w_replay_end(struct sg_txn *tx, int commit);

#endif
