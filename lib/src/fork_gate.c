/*
 * fork_gate.c — the library's own threads and fork() (see internal.h).
 *
 * sg_model_load forks the calling process to run Assimp in a child
 * (model_import.c).  The child has one thread, and every lock that another
 * thread held at the fork stays held in it for ever.  glibc's malloc takes
 * its arenas' locks around fork, so under glibc the child allocates safely.
 * GCC 12's AddressSanitizer does not: its allocator installs no fork
 * handler (it intercepts vfork only), so a fork while another thread is
 * inside malloc or free leaves that size class's region mutex locked, and
 * the child's first allocation of that class waits for ever (seen in CI:
 * sgbench and sg_wall under asan-epoch, Assimp "took more than 120 s";
 * reproduced here with the child parked in SizeClassAllocator64::
 * GetFromAllocator).  The thread that was allocating was the scene's
 * reclaimer: it starts inside sg_scene_create, allocates its thread-local
 * blocks on its first steps, and frees superseded versions on its own
 * schedule, so the application cannot know when it is safe to load.
 *
 * The gate: a library thread that runs on its own schedule allocates only
 * while it holds the gate's read side, and lets go of it only to block
 * (a condition wait, a grace period: neither allocates).  The forking
 * thread holds the write side across fork() alone, so no gated thread is
 * inside the allocator at the fork.  Threads the library does not own (the
 * application's, Mesa's) are outside the gate; under an allocator without
 * fork handlers a load beside them can still meet a held lock, and then
 * the load's deadline answers SG_EIO instead of a hang (sg/model.h).
 *
 * glibc's default rwlock prefers readers, on purpose: a reclaimer that
 * takes the read side while the joining thread (sgi_reclaim_stop) already
 * holds it must not queue behind a waiting forker, or the three would wait
 * on each other.  A forker can wait only while some reclaimer is awake and
 * not blocked, which ends at its next condition wait or grace period.
 */
#include <pthread.h>
#include <unistd.h>

#include "internal.h"

static pthread_rwlock_t gate = PTHREAD_RWLOCK_INITIALIZER;

void sgi_fork_gate_enter(void) { pthread_rwlock_rdlock(&gate); }
void sgi_fork_gate_leave(void) { pthread_rwlock_unlock(&gate); }

/* Only the parent leaves: the child never takes the gate again (it runs
 * Assimp, writes and _exits). */
pid_t sgi_fork(void)
{
	pid_t pid;
	pthread_rwlock_wrlock(&gate);
	pid = fork();
	if (pid != 0)
		pthread_rwlock_unlock(&gate);
	return pid;
}
