/*
 * sync_epoch.c — the epoch backend on ConcurrencyKit's ck_epoch (0.7.1).
 *
 * Same promises as the rcu backend: writers serialize on one mutex and
 * never wait for a reader, reader sections never block, frames are not
 * reader sections, and the reclaimer's grace period returns once every
 * reader section open at the call has ended.  docs/epoch.md has the
 * measurements behind the choices below.
 *
 * Invariants and why they hold:
 *
 *   - Writers serialize among themselves on one pthread mutex and nothing
 *     else.  Publication and snapshot reads are the core's C11 atomics
 *     (store-release of a slot's head and of the commit number,
 *     load-acquire by readers), so TSan checks them directly; ck's ck_pr
 *     operations are inline asm that TSan cannot see, and nothing of the
 *     project is published through them.
 *
 *   - One ck_epoch_t for the process (like liburcu's one RCU domain): a
 *     thread has one record whatever scenes it reads, and one scene's grace
 *     period also waits for sections on other scenes — longer at worst,
 *     never wrong.  ck_epoch_init runs once (pthread_once).
 *
 *   - Records are per thread.  ck_epoch records are not threads, but a
 *     reader section belongs to one thread (the core counts nesting per
 *     thread and calls sgi_sync_read_lock only for the outermost), so each
 *     thread gets its own record, lazily at its first section
 *     (variants/common/thread_reg.c, shared with the rcu backend): a record
 *     freed by an exited thread is taken back with ck_epoch_recycle, else a
 *     new one is allocated and ck_epoch_register'ed.  At thread exit (pthread
 *     key destructor) or sgi_sync_thread_offline the record is
 *     ck_epoch_unregister'ed, i.e. marked free for the next thread.  Records
 *     are never freed: ck's scanners walk the record list at any time (ck:
 *     "the record cannot be physically destroyed"); they stay reachable from
 *     the static ck_epoch_t, so LeakSanitizer does not count them.  Since a
 *     record's sections never nest, its `active` is 0 or 1 and its `epoch`
 *     is rewritten at every section's begin; so we pass no
 *     ck_epoch_section_t (sections only help forward progress of
 *     overlapping sections on one record).
 *
 *   - Reader section = ck_epoch_begin .. ck_epoch_end on the thread's record.
 *     Begin (x86-64, CK_MD_TSO): an xchg stores active = 1 — a full fence,
 *     so the store is visible to every scanner before any load of the
 *     section (the commit number, heads) — then loads the global epoch into
 *     the record's epoch.  End: a release fence (compiler barrier on x86),
 *     then store active = 0: every load of the section is ordered before the
 *     store that lets a grace period pass.  Neither waits for anything.
 *
 *   - Grace period = ck_epoch_synchronize_wait(&global, poll_wait, &backoff).
 *     It is ck's own ck_epoch_synchronize (which is exactly this call with
 *     no callback), except that where ck_epoch_synchronize spins on a
 *     record still in an older epoch, ck calls poll_wait, which yields the
 *     CPU a few times (short sections end within microseconds), then sleeps
 *     (100 us, doubling to 500 us, per grace period) before ck looks at the
 *     record again.  The reclaimer therefore does not burn a core for the
 *     length of a frame's view stage (docs/epoch.md: CPU time measured).
 *     Why "every section open at the call has ended" holds, from ck_epoch.c
 *     (0.7.1, src/ck_epoch.c: synchronize_wait, scan): ck does a full fence,
 *     reads the global epoch E, and then returns only by one of:
 *       (a) one scan from the list head saw every used record inactive;
 *       (b) two rounds of "wait until every active record's epoch equals
 *           delta, then CAS the global epoch delta -> delta+1", where the
 *           first delta is >= E, so the last round waited on delta >= E+1;
 *       (c) another synchronizer moved the global epoch to >= E+3; its tick
 *           from E+2 followed a scan in which every active record was at
 *           E+2.
 *     A section S that was open at the call set active = 1 with a full
 *     fence before the call, so every scan sees it active until it ends,
 *     and its record's epoch is the value it loaded at its begin and is not
 *     rewritten until a later begin.  If S loaded an epoch <= E, then (a),
 *     (b) and (c) each need a scan that saw S's record inactive or at a
 *     newer epoch, so S had ended.  If S loaded an epoch > E, the tick it
 *     saw came after ck's fence, hence after the reclaimer received the
 *     entries, hence after the writer's store that superseded them (x86 is
 *     multi-copy atomic); S's loads, which follow its epoch load, cannot
 *     reach those versions, and needing no wait is right.  A record that is
 *     registered or recycled during a scan (pushed at the list head, or
 *     fas'ed from free) belongs to a section that begins after the scan
 *     read the list, so the same argument covers it.  Concurrent
 *     synchronizers (one reclaimer per scene, one ck_epoch_t) are what ck's
 *     CAS and case (c) are for.  The final full fence in ck orders the scan
 *     before the reclaimer's frees.
 *
 *   - TSan.  ck's grace period runs in uninstrumented libck.so, so under
 *     TSan each reader releases a token just before ck_epoch_end and the
 *     reclaimer acquires it after ck_epoch_synchronize_wait — the edge just
 *     argued for, taught to TSan (tsan/README.md; /work/shared/notes:
 *     tsan-liburcu-ck).  It only orders reader sections before frees of
 *     versions.  A recycled record passes from the exited thread to the new
 *     one through ck's fas, invisible too; the record is released before
 *     ck_epoch_unregister and acquired after ck_epoch_recycle, so TSan sees
 *     that hand-off of the record's memory (its allocation counts as a
 *     write by the first thread) and nothing else.
 */
#include <ck_epoch.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <time.h>

#include "../common/thread_reg.h"
#include "fatal.h"
#include "sync.h"
#include "tsan.h"

/* The poll interval while a record holds a grace period back. */
#define SGI_EPOCH_POLL_MIN_NS 100000L
#define SGI_EPOCH_POLL_MAX_NS 500000L

static ck_epoch_t epoch_global;
static pthread_once_t epoch_once = PTHREAD_ONCE_INIT;
static char gp_token; /* TSan's name for the grace-period edge: see above */

static void epoch_init(void) { ck_epoch_init(&epoch_global); }

/* thread_reg.c's hooks: the token is the thread's record. */
void *sgi_backend_thread_register(void)
{
	ck_epoch_record_t *r;
	void *p;
	pthread_once(&epoch_once, epoch_init);
	r = ck_epoch_recycle(&epoch_global, NULL);
	if (r) {
		/* The exited owner released it before ck_epoch_unregister. */
		sgi_tsan_acquire(r);
		return r;
	}
	/* Cache-line aligned, as ck declares the type; never freed (above). */
	if (posix_memalign(&p, CK_MD_CACHELINE, sizeof *r) != 0) {
		/* A reader section cannot fail; this is ~256 bytes once per
		 * thread that ever reads while no freed record is available. */
		sgi_fatal("epoch backend: out of memory for a thread's epoch record");
	}
	r = p;
	ck_epoch_register(&epoch_global, r, NULL);
	return r;
}

void sgi_backend_thread_unregister(void *token)
{
	ck_epoch_record_t *r = token;
	/* Hands the record's memory to whoever recycles it (see above). */
	sgi_tsan_release(r);
	ck_epoch_unregister(r);
}

const char *sgi_sync_name(void) { return "epoch"; }

/* sgi_sync_create/destroy and the writer lock: variants/common/writer_mutex.c. */

void sgi_sync_read_lock(struct sgi_sync *y)
{
	(void)y;
	/* Full fence on active = 1 before the section's loads: see above. */
	ck_epoch_begin(sgi_thread_reg_self(), NULL);
}

void sgi_sync_read_unlock(struct sgi_sync *y)
{
	ck_epoch_record_t *r = sgi_thread_reg_self();
	(void)y;
	/* Before the end: after it, the reclaimer may already be past the
	 * grace period and TSan would not order our reads before its frees. */
	sgi_tsan_release(&gp_token);
	/* Release fence, then active = 0: see above. */
	ck_epoch_end(r, NULL);
}

struct poll_backoff {
	long ns;
	int yields;
};

/* Short reader sections (getters, small view stages) end within
 * microseconds: yield a few times before sleeping, so that grace periods
 * keep up with a full-rate writer (tests/test_memory.c) without spinning a
 * core through a long frame. */
#define SGI_EPOCH_POLL_YIELDS 64

/* Called by ck_epoch_synchronize_wait instead of spinning while record cr
 * is still active in an older epoch; ck scans again when it returns. */
static void poll_wait(ck_epoch_t *g, ck_epoch_record_t *cr, void *ct)
{
	struct poll_backoff *b = ct;
	struct timespec ts = { 0, b->ns };
	(void)g;
	(void)cr;
	if (b->yields < SGI_EPOCH_POLL_YIELDS) {
		b->yields++;
		sched_yield();
		return;
	}
	nanosleep(&ts, NULL);
	if (b->ns < SGI_EPOCH_POLL_MAX_NS) {
		b->ns *= 2;
		if (b->ns > SGI_EPOCH_POLL_MAX_NS)
			b->ns = SGI_EPOCH_POLL_MAX_NS;
	}
}

void sgi_sync_grace_period(struct sgi_sync *y)
{
	struct poll_backoff b = { SGI_EPOCH_POLL_MIN_NS, 0 };
	(void)y;
	pthread_once(&epoch_once, epoch_init); /* before any reader, too */
	/* Called on the reclaimer thread, never inside a reader section (ck
	 * requires it: our own record, if any, would hold us back). */
	ck_epoch_synchronize_wait(&epoch_global, poll_wait, &b);
	sgi_tsan_acquire(&gp_token);
}
