/*
 * repl.h — change sets: a committed transaction as bytes, for replicas.
 *
 * A scene may be one replica of a graph held by several processes (the
 * MPI module, sg/cluster.h).  The core knows nothing of MPI: it calls the
 * hooks below around every writer transaction of a replicated scene, and
 * applies change sets handed to it.
 *
 * The argument for identical replicas:
 *   1. Writers are serialized cluster-wide: acquire() returns only when this
 *      process holds the one writer turn and has applied every change set
 *      ordered before it, so a transaction runs against the same state on
 *      its origin as it will on every replica.
 *   2. A change set is the transaction's writable versions as the calls
 *      left them, before commit derives anything (bounds, keys), and every
 *      slot the transaction created or burnt, with its generation.  A
 *      replica installs the same versions in the same slots, in the same
 *      order, and runs the same commit: the derived state is a function of
 *      (state, change set), so it is the same too.
 *   3. Every process applies every change set in the one order the turn
 *      gave them; by induction all replicas are equal after the same number
 *      of change sets, and so is their commit number (seq).
 * Function pointers (callbacks) and their user pointers are per process:
 * a change set never carries them, a replica keeps its own.
 */
#ifndef SGI_REPL_H
#define SGI_REPL_H

#include "internal.h"

struct sgi_cs {
	unsigned char *buf;
	size_t len, cap;
	int committed; /* 1: a commit; 0: an abort that burnt created slots */
	int failed;    /* encoding ran out of memory */
};

struct sgi_repl_ops {
	/* Before a transaction of this process takes the write lock. */
	sg_status (*acquire)(void *arg);
	/* Under the write lock, when the transaction has committed or aborted:
	 * takes the change set (cs->buf may be taken over: set it to NULL) and
	 * ends the turn.  An empty cs means nothing changed. */
	void (*release)(void *arg, struct sgi_cs *cs);
};

/* Installs hooks on a scene that no writer uses yet; NULL ops uninstalls.
 * The tag makes generations, hence handles, equal on every replica. */
sg_status sgi_repl_attach(sg_scene *s, const struct sgi_repl_ops *ops, void *arg, uint8_t tag);

/* txn.c's side: what a transaction hands to release(). */
struct sgi_txn;
int sgi_cs_encode_commit(struct sgi_txn *tx, struct sgi_cs *cs);
void sgi_cs_encode_abort(struct sgi_txn *tx, struct sgi_cs *cs);
void sgi_cs_free(struct sgi_cs *cs);

/*
 * Applies a change set from another process as one transaction.  SG_OK
 * and the scene's new seq; SG_EBUSY if a slot it creates is still with the
 * reclaimer (nothing changed: call again after a grace period); SG_EREMOTE
 * if it does not apply (malformed, or this replica differs from its
 * origin) — nothing changed either.
 */
sg_status sgi_repl_apply(sg_scene *s, const void *buf, size_t len, uint64_t *seq);

/* A digest of the replicated state: equal on equal replicas. */
uint64_t sgi_repl_digest(sg_scene *s);

#endif
