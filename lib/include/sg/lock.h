/**
 * @file
 * sg/lock.h — subtree locks: one call locks a whole subtree against other
 * writers (the hierarchical locking the paper leaves open, 4.4).
 *
 * While a thread holds a subtree lock on R, no other thread's writer call
 * may change a node of R's subtree (R and everything below it, through
 * every path: a node shared by two parents is inside both subtrees), a
 * primitive held by such a node, or the subtree's topology — moving a node
 * into or out of it counts.  Those calls wait, or answer SG_EBUSY where
 * waiting could deadlock (see below); writers elsewhere in the graph go on.
 * Readers are never blocked by a lock: on rcu and epoch they never wait;
 * on mutex they follow its frame policy as always (sg/txn.h).
 *
 * Conflicts: subtree locks of different threads on an ancestor and a
 * descendant (or the same node) conflict; disjoint subtrees do not.  A
 * subtree lock also conflicts with another thread's node lock
 * (sg_node_lock) on any node of the subtree.  Locks are recursive for
 * their owner.
 *
 * No deadlock, by construction rather than by lock order: a thread waits
 * for another's lock only while it holds no lock itself.  A thread that
 * holds any node or subtree lock and meets another thread's lock gets
 * SG_EBUSY instead (no hold-and-wait), as does any call inside an explicit
 * transaction.  All lock state lives under the scene's writer
 * serialization, so taking a lock is atomic with respect to every writer.
 *
 * A thread that ends holding locks.  Its locks are held by nobody from
 * then on, as a robust mutex's are (EOWNERDEAD): no writer waits on them
 * (a waiter already asleep notices within 20 ms), and the next thread to
 * lock that very lock — sg_node_lock, sg_subtree_lock or a try form — is
 * granted it and answers SG_EOWNERDEAD, then holds and unlocks it as its
 * own.  Why not simply release them when the thread ends: the dead thread
 * took the lock to make a set of writes that belong together, and may
 * have died half way through them; a silent release would hide that.
 * Telling the next locker lets it check and repair what the lock guards.
 * The end of a thread is seen through a pthread key destructor, so it is
 * the end of a POSIX thread (returning from its start routine or
 * pthread_exit); a process that exits holds nothing anyway.
 *
 * Cost: locking visits the ancestors of R and, for each lock held by other
 * threads, that lock's ancestors — never R's subtree, whatever its size.
 * Writer calls pay one upward walk per touched node while any subtree lock
 * is held, and nothing when none is.
 *
 * Threads and waiting.  Any thread may lock and unlock; a lock belongs to
 * the thread that took it.  The three calls are writer calls (sg/txn.h):
 * they take the scene's writer serialization for a moment, so on mutex
 * they also wait for open frames, and inside a reader section they answer
 * SG_ESTATE.  Their errors beyond every writer call's are said below.
 */
#ifndef SG_LOCK_H
#define SG_LOCK_H

#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Locks the subtree below `root` (root included) for the calling thread,
 * or adds a level if it holds it already.  Waits while a conflicting lock
 * of another thread is held — unless the caller holds a lock itself or is
 * inside a transaction: SG_EBUSY then.
 */
sg_status sg_subtree_lock(sg_scene *s, sg_node root);
/** sg_subtree_lock without waiting for another thread's lock: SG_EBUSY
 * instead.  It still waits for the writer serialization. */
sg_status sg_subtree_trylock(sg_scene *s, sg_node root); /* SG_EBUSY instead of waiting */
/** Releases one level of the caller's subtree lock on root; waiting
 * threads go on when the last level goes.
 * Errors: SG_ESTATE if the caller does not hold it. */
sg_status sg_subtree_unlock(sg_scene *s, sg_node root);  /* SG_ESTATE if not the owner */

#ifdef __cplusplus
}
#endif
#endif
