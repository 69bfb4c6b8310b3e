/*
 * sync.h — what a synchronization backend provides to the core.
 *
 * Exactly one backend (variants/<name>/) is linked into the library; the
 * choice is made at configure time (-DSG_SYNC=<name>) and the core never
 * names it.  Everything else — versions, publication, snapshots, pins,
 * reclamation, the pools — is the core's and is shared by every backend.
 *
 * The core's model, which every backend must make true:
 *
 *   - Objects are slots (identity) whose state is a chain of immutable
 *     versions, newest first, each tagged with the commit number (seq) that
 *     published it.  Writers build new versions privately and publish them
 *     with a store-release of the slot's head, then advance the scene's
 *     commit number with a store-release.  A reader takes the commit number
 *     once (load-acquire) at the start of its section and, per object, the
 *     newest version whose seq is not above it.  So a reader sees every
 *     transaction committed before its start and none after: a snapshot.
 *
 *   - Writers are serialized by sgi_sync_write_lock: at most one writer
 *     builds and publishes at a time, so commit numbers are issued in order
 *     and the writer-private fields of slots need no other lock.
 *
 *   - sgi_sync_read_lock/unlock bracket a reader section.  What a backend
 *     promises about them is the one thing that differs: mutex (the
 *     baseline) makes them exclude writers (the paper's policy: a
 *     writer-preferring rwlock, so readers also wait for a writer); rcu
 *     (liburcu read-side critical sections) and epoch (ck_epoch sections)
 *     let writers go on, and their read_lock never waits for a writer or
 *     a grace period (a thread's first section registers it, once).
 *
 *   - A superseded version is freed only after sgi_sync_grace_period() has
 *     returned on the reclaimer thread (no reader section that could have
 *     reached it is still open) AND every frame pin (reclaim.c) that could
 *     see it has moved past its seq.  The grace period covers readers that
 *     found the version by walking chains; pins cover frames whose render
 *     stage uses versions after the view stage left its reader section.
 *
 * None of these is on a per-object path: a frame calls the read pair once,
 * a transaction the write pair once, so plain calls cost nothing here.
 */
#ifndef SGI_SYNC_H
#define SGI_SYNC_H

#include <stdint.h>

struct sgi_sync;

/* The backend's name, as sg_backend_name() reports it. */
const char *sgi_sync_name(void);

/* Creates/destroys the backend's per-scene state; 0 on success. */
int sgi_sync_create(struct sgi_sync **out);
void sgi_sync_destroy(struct sgi_sync *y);

/*
 * Writer serialization.  Held for a whole transaction.  Not recursive.  A
 * writer never holds a reader section at the same time (the core refuses).
 * mutex: the rwlock held exclusively, so it also waits for open reader
 * sections; rcu and epoch: one pthread mutex that readers never take.
 */
void sgi_sync_write_lock(struct sgi_sync *y);
void sgi_sync_write_unlock(struct sgi_sync *y);

/*
 * Reader sections; the core keeps a per-thread nesting count and calls
 * these only for the outermost section.  May be called from any thread; a
 * backend that needs per-thread registration does it here, lazily.
 */
void sgi_sync_read_lock(struct sgi_sync *y);
void sgi_sync_read_unlock(struct sgi_sync *y);

/*
 * Called on the reclaimer thread: returns once every reader section that
 * was open when it was called has ended.  Afterwards the caller may free
 * what those sections could have reached (subject to the pins).  mutex
 * takes the rwlock exclusively and gives it back; rcu calls
 * synchronize_rcu(); epoch calls ck_epoch_synchronize_wait(), yielding and
 * then sleeping while a section holds it back (variants/epoch/).
 */
void sgi_sync_grace_period(struct sgi_sync *y);

/*
 * The reader/writer policy for frames.  1: a whole frame, from its begin to
 * its last stage, is one reader section (the paper's policy: updates and
 * rendering do not overlap; the pipe holds the section in the caller's
 * thread and its stage threads read under it): mutex.  0: only traversals
 * are reader sections, and writers commit while frames render: rcu and
 * epoch (variants/common/writer_mutex.c).
 */
int sgi_sync_frame_exclusive(void);

/* Called by a thread that used reader sections, before it exits (optional:
 * the backend also cleans up at thread exit by itself).  rcu unregisters
 * the thread from liburcu, epoch gives its ck_epoch record back for reuse;
 * mutex has nothing to do. */
void sgi_sync_thread_offline(struct sgi_sync *y);

#endif
