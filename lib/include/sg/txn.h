/**
 * @file
 * sg/txn.h — transactions and reader sections; what every writer call and
 * every getter of the library may do, and when it waits.
 *
 * Writers.  A transaction groups writer calls of one thread so that readers
 * see all of them or none: sg_txn_begin, any writer calls, then
 * sg_txn_commit (all become visible at once) or sg_txn_abort (none ever
 * visible; objects created inside are gone, objects destroyed inside live
 * on).  A writer call outside a transaction is a transaction of its own.
 * Transactions do not nest (SG_ESTATE).  A transaction holds the scene's
 * writer serialization from begin to commit: keep it short.  A call that
 * fails inside a transaction changes nothing and leaves the transaction
 * open; the caller decides to commit what succeeded or abort.
 *
 * Readers.  A reader section gives a consistent snapshot: every read inside
 * it sees exactly the transactions committed before it began.
 *
 * Writer calls — every `sg_*_create`, `_destroy`, `_set_*`, `_add_*`,
 * `_remove_*`, `_merge`, `_edit_*`, the node and subtree locks,
 * sg_model_load:
 *
 *   - Threads: any thread, several at once; not inside a reader section of
 *     the calling thread (SG_ESTATE: on mutex it would wait for itself).
 *     Inside the caller's transaction a call joins it; a transaction open
 *     on another scene answers SG_ESTATE.
 *   - Waits: for the scene's writer serialization, i.e. until no other
 *     thread's transaction or writer call is under way (every backend).
 *     On mutex also until no frame (sg/pipe.h) and no reader section of
 *     any thread is open; a waiting writer holds new ones back.  On rcu and
 *     epoch writers never wait for readers.  A call that meets another
 *     thread's node or subtree lock waits for it too, but only as its own
 *     transaction and holding no lock itself; otherwise SG_EBUSY
 *     (sg/lock.h).  A scene attached to a cluster first waits for the
 *     cluster's writer turn (sg/cluster.h).
 *   - Errors every writer call may answer: SG_EINVAL (NULL scene or
 *     argument, an argument out of range or not finite), SG_ESTALE (a
 *     handle that is null, made up or destroyed), SG_ESTATE (above),
 *     SG_EBUSY (another thread's lock, where waiting is refused), SG_ENOMEM
 *     (also from the commit of a call outside a transaction, which then
 *     changes nothing); on a cluster's scene SG_ETIMEDOUT and SG_EREMOTE.
 *     Each call lists only the errors of its own.
 *
 * Getters — every `sg_*_get_*` and sg_prim_read_array:
 *
 *   - They read the caller's own transaction if one is open on the scene
 *     (its uncommitted changes included), else the caller's reader
 *     section's snapshot if one is open, else a fresh snapshot of the
 *     committed state taken by the call.
 *   - Threads: any thread, several at once, inside transactions and reader
 *     sections too.
 *   - Waits: never on rcu and epoch.  On mutex a getter outside the
 *     caller's transaction and reader sections takes a reader section, so
 *     it waits for another thread's transaction in progress (or waiting).
 *   - Errors every getter may answer: SG_EINVAL (NULL scene or
 *     out-parameter), SG_ESTALE (bad handle), SG_ESTATE (a transaction or
 *     reader section of the caller open on another scene).
 */
#ifndef SG_TXN_H
#define SG_TXN_H

#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Opens a transaction of the calling thread on `s`.  It holds the scene's
 * writer serialization until sg_txn_commit or sg_txn_abort, so it waits as
 * a writer call does (above) and other writers wait for it; on mutex,
 * frames and reader sections of other threads wait for it too.
 *
 * Errors: SG_EINVAL (s NULL), SG_ESTATE (a transaction is open already, or
 * the caller is inside a reader section); on a cluster's scene
 * SG_ETIMEDOUT and SG_EREMOTE (no writer turn).
 */
sg_status sg_txn_begin(sg_scene *s);
/**
 * Publishes every change of the caller's transaction at once, as one new
 * version number, and closes it; bounds are brought up to date first.
 * Never waits: the transaction holds the writer serialization already.
 *
 * Errors: SG_EINVAL (s NULL), SG_ESTATE (no transaction of the caller open
 * on s), SG_ENOMEM (no memory to finish the commit: the transaction is
 * aborted and closed, nothing becomes visible).
 */
sg_status sg_txn_commit(sg_scene *s);
/**
 * Drops every change of the caller's transaction and closes it: objects
 * created inside are gone, objects destroyed inside live on, and readers
 * never saw any of it.  Never waits.
 *
 * Errors: SG_EINVAL (s NULL), SG_ESTATE (no transaction of the caller open
 * on s).
 */
sg_status sg_txn_abort(sg_scene *s);
/** 1 if the calling thread has a transaction open on s, else 0 (also for
 * NULL).  Never waits. */
int sg_txn_active(sg_scene *s);

/**
 * Opens a reader section of the calling thread on `s`: until the matching
 * sg_read_end every getter of this thread reads one snapshot, the state
 * committed when the outermost section began.  Reader sections nest within
 * one thread (only the outermost takes the snapshot); writer calls and
 * sg_txn_begin from inside one answer SG_ESTATE (they would deadlock the
 * mutex backend).  Any thread.
 *
 * Waits: never on rcu and epoch, where writers also go on while it is open
 * (the snapshot stays alive for it).  On mutex it waits while another
 * thread's transaction is open or a writer is waiting, and writers wait
 * until it ends: keep sections short.
 *
 * Errors: SG_EINVAL (s NULL), SG_ESTATE (inside a transaction, or inside a
 * reader section on another scene).
 */
sg_status sg_read_begin(sg_scene *s);
/**
 * Ends the calling thread's innermost reader section on `s`.  Never waits.
 *
 * Errors: SG_EINVAL (s NULL), SG_ESTATE (no reader section of the caller
 * open on s).
 */
sg_status sg_read_end(sg_scene *s);
/**
 * The snapshot's version number (sg_scene_stats.seq at its start) inside
 * the caller's reader section on s; outside one, the scene's newest
 * committed version number; 0 for NULL.  Never waits.
 */
uint64_t sg_read_seq(sg_scene *s);

#ifdef __cplusplus
}
#endif
#endif
