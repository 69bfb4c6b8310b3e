/**
 * @file
 * sg/cluster.h — one scene on many MPI ranks (optional: library sg_cluster,
 * built when Open MPI is found).
 *
 * Every rank holds a replica of the graph.  Writers may run on any thread
 * of any rank and use the ordinary API (sg_txn_*, sg_node_*, ...): once a
 * scene is attached, each transaction waits for the cluster's one writer
 * turn, runs against a replica that has applied everything ordered before
 * it, and its change set (sg_repl: the versions it wrote) is applied by
 * every other rank in that same order.  Handles are equal on every rank.
 * A wall (sg/wall.h) with .cluster set spreads its tiles over the ranks;
 * every tile of a frame, on every rank, draws the same snapshot.
 *
 *     sg_cluster *cl;
 *     sg_cluster_create(&argc, &argv, NULL, &cl);  // MPI_Init unless done
 *     sg_scene_create(NULL, &s);
 *     sg_cluster_attach(cl, s);                    // before any writer call
 *     if (sg_cluster_rank(cl) == 0) build(s);      // replicated to all
 *     wcfg.cluster = cl; sg_wall_create(s, &wcfg, &w);
 *     for (;;) sg_wall_frame(w, root);             // on every rank
 *
 * What is per rank and not replicated: callbacks and their user pointers
 * (function pointers do not cross address spaces: set them on each rank),
 * node and subtree locks (they exclude the threads of one rank), pipes.
 *
 * Failures.  Every wait is bounded by cfg.timeout_ms.  A rank that does not
 * arrive, a change set that does not apply on some rank, or a replica that
 * differs make the calls answer SG_ETIMEDOUT or SG_EREMOTE with a message
 * naming the rank and what it waited for; the cluster is then failed for
 * good (every later call answers SG_EREMOTE) and sg_cluster_destroy ends
 * the job (MPI_Abort) rather than leave other ranks waiting.  A rank that
 * dies is seen by Open MPI's launcher, which ends the job with an error.
 *
 * Threads.  sg_cluster_create, _attach, _sync, _verify and _destroy are
 * collective (every rank, same order) and belong to the creating thread,
 * like the walls using the cluster (SG_ETHREAD from another thread).
 * sg_cluster_rank, _size and the stats calls may be made from any thread.
 * Writers on an attached scene wait for the cluster's writer turn on top
 * of what sg/txn.h says, on every backend.
 */
#ifndef SG_CLUSTER_H
#define SG_CLUSTER_H

#include "sg/wall.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A cluster's timing (sg_cluster_config_default gives the defaults;
 * a field <= 0 also means its default, but for spin_us). */
typedef struct sg_cluster_config {
	int timeout_ms; /**< every bounded wait; default 10000 */
	int poll_us;    /**< the replication thread's poll while a transaction of
	                   this rank is under way (rank 0: anyone's); default 50 */
	int idle_us;    /**< its poll otherwise; default 2000.  Polling is the
	                   only way to wait for MPI without spinning, and every
	                   wake-up is CPU taken from the rank's own rendering. */
	int spin_us;    /**< a frame's collectives poll and yield this long before
	                   they poll with sleeps (which notice the last rank
	                   ~70 us late, every core idle meanwhile); default 2000,
	                   negative: sleep at once.  The time and CPU they take
	                   are in sg_cluster_stats. */
} sg_cluster_config;

/** Fills `cfg` with the defaults above. */
void sg_cluster_config_default(sg_cluster_config *cfg);

/** Creates this rank's member of a cluster over MPI_COMM_WORLD into
 * `*out`, and its replication thread.  Initializes MPI with
 * MPI_THREAD_MULTIPLE unless the program already did (then it must have
 * asked for MPI_THREAD_MULTIPLE).  cfg may be NULL for the defaults.
 * Errors: SG_EINVAL (out NULL), SG_EREMOTE (MPI_Init_thread failed),
 * SG_ESTATE (MPI gives less than MPI_THREAD_MULTIPLE), SG_ENOMEM. */
sg_status sg_cluster_create(int *argc, char ***argv, const sg_cluster_config *cfg, sg_cluster **out);
/** Collective: waits for every change set to be applied everywhere, stops
 * the replication thread, finalizes MPI if create initialized it.  The
 * attached scene stays (destroy it after).  Writers must have stopped.
 * NULL is accepted.  A failure ends the job (MPI_Abort, above). */
sg_status sg_cluster_destroy(sg_cluster *c);

/** This rank's number, 0..size-1 (-1 for NULL). */
int sg_cluster_rank(const sg_cluster *c);
/** The number of ranks (-1 for NULL). */
int sg_cluster_size(const sg_cluster *c);

/** Collective: makes s this rank's replica.  s must be new (no object yet)
 * and every rank's scene must have the same pool configuration.
 * Errors: SG_EINVAL (a NULL argument), SG_ESTATE (a scene is attached
 * already), SG_EREMOTE (another rank's scene could not be attached),
 * SG_ETIMEDOUT. */
sg_status sg_cluster_attach(sg_cluster *c, sg_scene *s);

/** Collective: returns when every change set committed anywhere before the
 * call has been applied on every rank.  Errors: SG_EINVAL (c NULL),
 * SG_ESTATE (no scene attached), SG_ETIMEDOUT, SG_EREMOTE. */
sg_status sg_cluster_sync(sg_cluster *c);
/** Collective: sync, then compares every replica's digest with rank 0's;
 * SG_EREMOTE naming the first rank that differs.  Errors: as
 * sg_cluster_sync's, and SG_ENOMEM. */
sg_status sg_cluster_verify(sg_cluster *c);

/** This rank's replication and frame counters (sg_cluster_stats_get). */
typedef struct sg_cluster_stats {
	uint64_t sent;            /**< change sets this rank originated */
	uint64_t applied;         /**< change sets of other ranks applied here */
	uint64_t bytes_sent;      /**< bytes of the change sets sent */
	uint64_t bytes_applied;   /**< bytes of the change sets applied */
	uint64_t turn_wait_ns;    /**< writers' total wait for the writer turn */
	uint64_t latency_ns_sum;  /**< origin's commit to this rank's apply (one host's clock) */
	uint64_t latency_ns_max;  /**< the largest of those latencies */
	uint64_t busy_retries;    /**< applies that waited for this rank's reclaimer */
	uint64_t frame_wait_ns;   /**< the wall's collectives: time waiting for other ranks */
	uint64_t frame_wait_cpu_ns; /**< ... and the CPU that waiting took (it polls, then sleeps) */
} sg_cluster_stats;

/** Copies this rank's counters into `*out`.  Any thread; never waits for
 * writers.  Errors: SG_EINVAL (a NULL argument). */
sg_status sg_cluster_stats_get(sg_cluster *c, sg_cluster_stats *out);
/** Zeroes this rank's counters (a benchmark's timed window).  Any thread.
 * Errors: SG_EINVAL (c NULL). */
sg_status sg_cluster_stats_reset(sg_cluster *c);

#ifdef __cplusplus
}
#endif
#endif
