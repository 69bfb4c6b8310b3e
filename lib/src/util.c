/*
 * util.c — allocation, error messages, the fatal-error helper, per-thread
 * state, blobs.
 */
#include <stdio.h>
#include <stdlib.h>

#include "internal.h"
#include "fault.h"
#include "fatal.h"

_Noreturn void sgi_fatal(const char *what)
{
	fputs("sg: ", stderr);
	fputs(what, stderr);
	fputc('\n', stderr);
	abort();
}

/* ---------------------------------------------------------- allocation */
/*
 * Fault injection (SQLite's approach): a countdown that makes the N-th
 * allocation from now fail.  -1 is off.  Atomic because the reclaimer and
 * pipes allocate in their own threads; tests that count allocations run
 * single-threaded against it.
 */
static _Atomic long fail_countdown = -1;
static _Atomic long fail_hits;

void sgi_fault_fail_after(long n)
{
	atomic_store(&fail_hits, 0);
	atomic_store(&fail_countdown, n);
}
long sgi_fault_hits(void) { return atomic_load(&fail_hits); }

int sgi_fault_due(void)
{
	long c = atomic_load_explicit(&fail_countdown, memory_order_relaxed);
	if (c < 0)
		return 0;
	c = atomic_fetch_sub(&fail_countdown, 1);
	if (c == 0) {
		atomic_fetch_add(&fail_hits, 1);
		return 1;
	}
	if (c < 0) /* already fired: stay failed off, but keep counting down */
		atomic_store(&fail_countdown, -1);
	return 0;
}

void *sgi_malloc(size_t n) { return sgi_fault_due() ? NULL : malloc(n); }
void *sgi_calloc(size_t m, size_t n) { return sgi_fault_due() ? NULL : calloc(m, n); }
void *sgi_malloc_lines(size_t n)
{
	/* aligned_alloc wants a size that is a multiple of the alignment. */
	return sgi_fault_due() ? NULL : aligned_alloc(64, (n + 63) & ~(size_t)63);
}
void *sgi_realloc(void *p, size_t n) { return sgi_fault_due() ? NULL : realloc(p, n); }
void sgi_free(void *p) { free(p); }

/* -------------------------------------------------------------- errors */
static const char *const messages[SG_STATUS_COUNT] = {
	[SG_OK] = "ok",
	[SG_EINVAL] = "invalid argument",
	[SG_ESTALE] = "stale or invalid handle",
	[SG_ENOMEM] = "out of memory",
	[SG_ECYCLE] = "change would create a cycle in the graph",
	[SG_EFULL] = "pool is full",
	[SG_EBUSY] = "object is busy or locked by another thread",
	[SG_EEXIST] = "relation already exists",
	[SG_ENOENT] = "no such relation or attribute",
	[SG_ESTATE] = "call not valid in the current state",
	[SG_ETHREAD] = "call made from the wrong thread",
	[SG_EIO] = "input/output error or malformed file",
	[SG_EGL] = "graphics layer failure",
	[SG_ETIMEDOUT] = "timed out",
	[SG_EREMOTE] = "another rank failed or a change set did not apply",
	[SG_EOWNERDEAD] = "lock granted; its previous owner's thread had ended holding it",
};

const char *sg_strerror(int status)
{
	if (status < 0 || status >= SG_STATUS_COUNT)
		return "unknown status";
	return messages[status];
}

static _Thread_local char errbuf[256];

const char *sg_errmsg(void) { return errbuf; }

sg_status sgi_err_relay(sg_status code, const char *msg)
{
	snprintf(errbuf, sizeof errbuf, "%s", msg);
	return code;
}

sg_status sgi_err(sg_status code, const char *fmt, ...)
{
	va_list ap;
	int n;
	va_start(ap, fmt);
	n = vsnprintf(errbuf, sizeof errbuf, fmt, ap);
	va_end(ap);
	if (n >= 0 && (size_t)n < sizeof errbuf - 2)
		snprintf(errbuf + n, sizeof errbuf - (size_t)n, ": %s", sg_strerror(code));
	return code;
}

/* -------------------------------------------------------------- threads */
static _Atomic uint64_t next_tid = 1;
static _Thread_local struct sgi_thread self;

struct sgi_thread *sgi_self(void)
{
	if (!self.tid)
		self.tid = atomic_fetch_add_explicit(&next_tid, 1, memory_order_relaxed);
	return &self;
}

/* --------------------------------------------------------------- blobs */
struct sgi_blob *sgi_blob_copy(const void *data, uint32_t count, uint32_t elem)
{
	size_t bytes = (size_t)count * elem;
	struct sgi_blob *b = sgi_malloc(sizeof *b + bytes);
	if (!b)
		return NULL;
	atomic_init(&b->refs, 1);
	b->count = count;
	b->elem = elem;
	b->data = b->inline_data;
	b->free_fn = NULL;
	b->free_arg = NULL;
	if (bytes && data)
		memcpy(b->inline_data, data, bytes);
	return b;
}

struct sgi_blob *sgi_blob_borrow(const void *data, uint32_t count, uint32_t elem, sg_free_fn fn,
                               void *arg)
{
	struct sgi_blob *b = sgi_malloc(sizeof *b);
	if (!b)
		return NULL;
	atomic_init(&b->refs, 1);
	b->count = count;
	b->elem = elem;
	b->data = (void *)data;
	b->free_fn = fn;
	b->free_arg = arg;
	return b;
}

void sgi_blob_unref(struct sgi_blob *b)
{
	if (!b)
		return;
	/* acq_rel: the last owner must see every other owner's reads done
	 * before it frees (release by each dropper, acquire by the last). */
	if (atomic_fetch_sub_explicit(&b->refs, 1, memory_order_acq_rel) != 1)
		return;
	if (b->free_fn)
		b->free_fn(b->data, b->free_arg);
	sgi_free(b);
}
