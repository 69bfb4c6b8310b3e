/*
 * sg/txn.h — transactions and reader sections.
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
 * it sees exactly the transactions committed before it began.  What each
 * backend costs writers while reader sections are open: mutex — writers
 * wait until no reader section is open (the paper's policy, enforced);
 * rcu — writers never wait for readers.
 */
#ifndef SG_TXN_H
#define SG_TXN_H

#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

sg_status sg_txn_begin(sg_scene *s);
sg_status sg_txn_commit(sg_scene *s);
sg_status sg_txn_abort(sg_scene *s);
/* 1 if the calling thread has a transaction open on s. */
int sg_txn_active(sg_scene *s);

/*
 * Reader sections nest within one thread.  Inside one, the sg_*_get_*
 * getters read the section's snapshot.  Writer calls from inside a reader
 * section answer SG_ESTATE (they could deadlock the baseline).
 */
sg_status sg_read_begin(sg_scene *s);
sg_status sg_read_end(sg_scene *s);
/* The snapshot's version number (sg_scene_stats.seq at its start). */
uint64_t sg_read_seq(sg_scene *s);

#ifdef __cplusplus
}
#endif
#endif
