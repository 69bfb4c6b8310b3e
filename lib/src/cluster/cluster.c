/*
 * cluster.c — one scene on many MPI ranks: the writer turn, change-set
 * replication, and the wall's collective steps (sg/cluster.h).
 *
 * Invariant: every rank applies the same change sets in the same order.
 *   - Rank 0 is the sequencer.  It hands the one writer turn to one rank at
 *     a time (a FIFO of requests).  The holder's transaction runs on its own
 *     replica and commits there; its change set goes to rank 0, which
 *     applies it and forwards it to every other rank, and only then gives
 *     the turn to the next rank.
 *   - Rank 0 sends forwards and grants on one communicator from one thread,
 *     so MPI's non-overtaking rule delivers them to each rank in the order
 *     sent; each rank's replication thread applies a forward before it reads
 *     the next message.  A rank granted the turn has therefore applied every
 *     change set ordered before its own (repl.h, step 1).
 * So after k change sets every replica is equal and its seq is seq0 + k.
 *
 * Sync (sg_cluster_sync, _verify, and a wall's first frame).  Once every
 * rank has arrived (a barrier: before it, a rank may still need the turn to
 * finish its writers), rank 0 takes the turn itself (a "hold"): no change
 * set can be ordered while it is held.  Rank 0 reads its seq S and
 * broadcasts it; every rank waits until it has applied up to S, pins S,
 * and joins an allreduce that reports failures and the smallest pin
 * anywhere; then rank 0 drops the hold.  Writers wait only for that.
 *
 * Frames after the first take one collective and stop no writer.  Seqs
 * count the same change sets on every rank, so S = the smallest seq any
 * rank has applied is a version every replica has, and every frame of the
 * wall draws it.  A replica past S still has S's versions: its keep pin
 * holds the previous frame's S' <= S (seqs only grow), so nothing S needs
 * — superseded after S > S' — has been reclaimed.  One allreduce carries
 * failures, the smallest seq and the smallest pin (the slot-reuse gate);
 * then the frame pins S and the keep pin moves up to S.  When no frame
 * comes for KEEP_IDLE_MS, the replication thread drops the keep pin, so
 * that writers without frames do not hold memory, and the next frame syncs.
 *
 * A wall with latency L keeps L of those allreduces in flight: frame N
 * waits for the one frame N-L posted (values said once that frame pinned
 * its S and moved the keep pin to it) and posts frame N+L's.  Each rank
 * says its seqs in frame order and they only grow, so the agreed S never
 * decreases from frame to frame: S_N >= S_{N-1}, the keep pin, which
 * therefore still holds what S_N needs; it does not expire while an
 * agreement is posted.  A frame that must sync (a rank without a keep
 * pin) draws rank 0's newest seq instead, above what the agreements still
 * in flight say; those were said by the same rank without its keep pin, so
 * they would answer "sync" too and never be drawn, but every rank
 * completes and drops them anyway (all hear the same answer and take the
 * same path), so that none older than the keep pin outlives a sync, and
 * posts new ones after it.  Collectives on `frame` are posted in the same
 * order on every rank (a sync between frames comes after the posted
 * allreduces everywhere), which is all MPI asks of non-blocking
 * collectives.
 *
 * Slot reuse.  A replica's slot comes back from its reclaimer only after
 * its own pins pass the destroying commit.  An origin therefore reuses a
 * slot only once the destroying commit is below every rank's smallest pin
 * (the pool's gate, set at each frame); a replica may still find the slot
 * with its reclaimer for a grace period, and retries (SG_EBUSY), bounded.
 *
 * Threads.  Two threads call MPI (MPI_THREAD_MULTIPLE): the replication
 * thread, on `repl`, for everything writers cause; the wall's owner, on
 * `frame`, for collectives.  Writers never call MPI: they post to the
 * replication thread's inbox (mtx) and wait on cond.
 */
#include <mpi.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "../cluster_hooks.h"
#include "../repl.h"
#include "sg/cluster.h"
#include "sg/wall.h"

enum { T_REQ = 1, T_GRANT, T_CS, T_FWD, T_TILE = 1000 };
enum { M_REQ = 1, M_CS, M_HOLD, M_UNHOLD, M_STOP };
enum { HOLDER_NONE = -1, HOLDER_FRAME = -2 };

struct msg { struct msg *next; int type; unsigned char *buf; size_t len; };
struct pend { struct pend *next; MPI_Request req; unsigned char *buf; };

struct cl {
	struct sg_cluster base;
	sg_cluster_config cfg;
	MPI_Comm repl, frame;
	int rank, size, owns_mpi;
	sg_scene *s;
	pthread_t th;
	int thread_up;
	pthread_t owner;

	pthread_mutex_t mtx; /* everything below up to the sequencer */
	pthread_cond_t cond;
	pthread_cond_t wake; /* a post for the replication thread */
	struct msg *in_head, *in_tail;
	int want, granted;   /* a local writer asked / holds the turn */
	int hold_granted;    /* rank 0: the frame holds the turn */
	int failed;
	char why[256];
	sg_cluster_stats st;
	pthread_mutex_t turn; /* one local writer at a time asks for the turn */
	int keep_pin;        /* the last frame's S (see the header), or -1 */
	int keep_set;        /* the keep pin holds a frame's S */
	int in_frame;        /* the frame thread is agreeing: keep it */
	uint64_t last_frame_ns;

	/* Sequencer (rank 0), replication thread only. */
	int holder, hold_wanted;
	int last_hold;       /* the last grant was a frame's hold */
	int *q, qh, qn, qcap;
	struct pend *pend;   /* replication thread only */

	/* The frames' swaps in flight, a ring of gn from g0 (a wall with
	 * latency L waits for each L frames later): their requests and (rank
	 * 0) receive buffers, kept from frame to frame; the frame thread only. */
	struct gset {
		MPI_Request *req;
		unsigned char *buf;
		size_t cap_req, cap_buf;
		int k;               /* requests posted */
	} g[SG_WALL_LATENCY_MAX];
	int g0, gn;

	/* The next frames' agreements, posted ahead (latency L), a ring of
	 * `ahead` from a0; the frame thread only, but `ahead` is read under mtx
	 * by keep_expire. */
	struct ahead {
		MPI_Request req;
		uint64_t red[4], out[4];
	} ah[SG_WALL_LATENCY_MAX];
	int a0, ahead;
};

static const struct sgi_cluster_hooks hooks;

void sg_cluster_config_default(sg_cluster_config *cfg)
{
	if (!cfg)
		return;
	cfg->timeout_ms = 10000;
	cfg->poll_us = 50;
	cfg->idle_us = 2000;
	cfg->spin_us = 2000;
}

static uint64_t now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void sleep_us(int us)
{
	struct timespec ts = {0, (long)us * 1000};
	nanosleep(&ts, NULL);
}

static struct timespec deadline_ts(struct cl *c)
{
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	ts.tv_sec += c->cfg.timeout_ms / 1000;
	ts.tv_nsec += (long)(c->cfg.timeout_ms % 1000) * 1000000;
	if (ts.tv_nsec >= 1000000000) {
		ts.tv_sec++;
		ts.tv_nsec -= 1000000000;
	}
	return ts;
}

/* Marks the cluster failed for good (first reason wins); under mtx. */
static sg_status fail_locked(struct cl *c, sg_status code, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static sg_status fail_locked(struct cl *c, sg_status code, const char *fmt, ...)
{
	va_list ap;
	if (!c->failed) {
		c->failed = 1;
		va_start(ap, fmt);
		vsnprintf(c->why, sizeof c->why, fmt, ap);
		va_end(ap);
		pthread_cond_broadcast(&c->cond);
	}
	return sgi_err(code, "rank %d: %s", c->rank, c->why);
}

static sg_status failed_status(struct cl *c, const char *fn)
{
	return sgi_err(SG_EREMOTE, "%s: the cluster failed earlier (rank %d: %s)", fn, c->rank, c->why);
}

/* Out of memory in the replication machinery cannot be undone (a commit
 * that other ranks never see): the cluster fails, with a message. */
static void fail_nomem(struct cl *c, const char *what)
{
	pthread_mutex_lock(&c->mtx);
	fail_locked(c, SG_ENOMEM, "out of memory %s", what);
	pthread_mutex_unlock(&c->mtx);
	fprintf(stderr, "sg_cluster: rank %d: %s\n", c->rank, c->why);
}

static int post(struct cl *c, int type, unsigned char *buf, size_t len)
{
	struct msg *m = malloc(sizeof *m);
	if (!m) {
		free(buf);
		fail_nomem(c, "posting to the replication thread");
		return -1;
	}
	m->next = NULL;
	m->type = type;
	m->buf = buf;
	m->len = len;
	pthread_mutex_lock(&c->mtx);
	if (c->in_tail)
		c->in_tail->next = m;
	else
		c->in_head = m;
	c->in_tail = m;
	pthread_cond_signal(&c->wake);
	pthread_mutex_unlock(&c->mtx);
	return 0;
}

/* ---------------------------------------------------- replication thread */
static void isend(struct cl *c, int dest, int tag, unsigned char *buf, size_t len, int own)
{
	struct pend *p = malloc(sizeof *p);
	if (!p) { /* no record to track it: send synchronously instead */
		MPI_Send(buf, (int)len, MPI_BYTE, dest, tag, c->repl);
		if (own)
			free(buf);
		return;
	}
	MPI_Isend(buf, (int)len, MPI_BYTE, dest, tag, c->repl, &p->req);
	p->buf = own ? buf : NULL;
	p->next = c->pend;
	c->pend = p;
}

static int reap_sends(struct cl *c, int all)
{
	struct pend **pp = &c->pend;
	int left = 0;
	while (*pp) {
		int done = 0;
		if (all)
			MPI_Wait(&(*pp)->req, MPI_STATUS_IGNORE), done = 1;
		else
			MPI_Test(&(*pp)->req, &done, MPI_STATUS_IGNORE);
		if (done) {
			struct pend *p = *pp;
			*pp = p->next;
			free(p->buf);
			free(p);
		} else {
			pp = &(*pp)->next;
			left++;
		}
	}
	return left;
}

/* A change set message: u64 origin's commit time, then the change set. */
static void apply(struct cl *c, const unsigned char *buf, size_t len)
{
	uint64_t stamp, seq, t0 = now_ns();
	sg_status st;
	uint64_t retries = 0;
	sg_scene *scene;
	if (len <= 8)
		return; /* a turn given back with nothing changed */
	pthread_mutex_lock(&c->mtx);
	scene = c->s; /* set by attach before any rank can write */
	pthread_mutex_unlock(&c->mtx);
	memcpy(&stamp, buf, 8);
	while ((st = sgi_repl_apply(scene, buf + 8, len - 8, &seq)) == SG_EBUSY || st == SG_ENOMEM) {
		if (now_ns() - t0 > (uint64_t)c->cfg.timeout_ms * 1000000u)
			break;
		retries++;
		sleep_us(200);
	}
	pthread_mutex_lock(&c->mtx);
	c->st.busy_retries += retries;
	if (st) {
		fail_locked(c, SG_EREMOTE, "a change set did not apply (%s): %s", sg_strerror(st), sg_errmsg());
		fprintf(stderr, "sg_cluster: rank %d: %s\n", c->rank, c->why);
	} else {
		uint64_t lat = now_ns() - stamp;
		c->st.applied++;
		c->st.bytes_applied += len;
		c->st.latency_ns_sum += lat;
		if (lat > c->st.latency_ns_max)
			c->st.latency_ns_max = lat;
	}
	pthread_cond_broadcast(&c->cond); /* frames wait for seq */
	pthread_mutex_unlock(&c->mtx);
}

static void try_grant(struct cl *c)
{
	static unsigned char none;
	int r;
	if (c->holder != HOLDER_NONE)
		return;
	/* A frame's hold and queued writers take turns: frames that sync back
	 * to back (a rank without a keep pin) would otherwise starve them. */
	if (c->hold_wanted && !(c->qn && c->last_hold)) {
		c->hold_wanted = 0;
		c->last_hold = 1;
		c->holder = HOLDER_FRAME;
		pthread_mutex_lock(&c->mtx);
		c->hold_granted = 1;
		pthread_cond_broadcast(&c->cond);
		pthread_mutex_unlock(&c->mtx);
		return;
	}
	if (!c->qn)
		return;
	r = c->q[c->qh];
	c->qh = (c->qh + 1) % c->qcap;
	c->qn--;
	c->last_hold = 0;
	c->holder = r;
	if (r == 0) {
		pthread_mutex_lock(&c->mtx);
		if (!c->want) { /* the writer gave up waiting: give the turn back */
			pthread_mutex_unlock(&c->mtx);
			c->holder = HOLDER_NONE;
			try_grant(c);
			return;
		}
		c->granted = 1;
		pthread_cond_broadcast(&c->cond);
		pthread_mutex_unlock(&c->mtx);
	} else
		isend(c, r, T_GRANT, &none, 1, 0);
}

static void request(struct cl *c, int r)
{
	if (c->qn == c->qcap)
		return;
	c->q[(c->qh + c->qn) % c->qcap] = r;
	c->qn++;
	try_grant(c);
}

/* Rank 0: a change set from rank `from` (0: a local writer's, already
 * applied here) goes to every other rank; then the next turn. */
static void sequence(struct cl *c, int from, unsigned char *buf, size_t len)
{
	int r;
	if (from != 0)
		apply(c, buf, len);
	if (len > 8)
		for (r = 1; r < c->size; r++)
			if (r != from) {
				unsigned char *copy = malloc(len);
				if (!copy) {
					fail_nomem(c, "forwarding a change set");
					break;
				}
				memcpy(copy, buf, len);
				isend(c, r, T_FWD, copy, len, 1);
			}
	free(buf);
	if (c->holder == from) /* else a turn given back after its writer gave up */
		c->holder = HOLDER_NONE;
	try_grant(c);
}

static int handle_inbox(struct cl *c)
{
	struct msg *m;
	int n = 0, stop = 0;
	pthread_mutex_lock(&c->mtx);
	m = c->in_head;
	c->in_head = c->in_tail = NULL;
	pthread_mutex_unlock(&c->mtx);
	while (m) {
		struct msg *nx = m->next;
		n++;
		switch (m->type) {
		case M_REQ:
			if (c->rank == 0)
				request(c, 0);
			else {
				static unsigned char one;
				isend(c, 0, T_REQ, &one, 1, 0);
			}
			break;
		case M_CS:
			if (c->rank == 0)
				sequence(c, 0, m->buf, m->len);
			else
				isend(c, 0, T_CS, m->buf, m->len, 1);
			break;
		case M_HOLD:
			c->hold_wanted = 1;
			try_grant(c);
			break;
		case M_UNHOLD: /* after a hold that timed out, it may come first */
			if (c->holder == HOLDER_FRAME)
				c->holder = HOLDER_NONE;
			try_grant(c);
			break;
		case M_STOP:
			stop = 1;
			break;
		}
		free(m);
		m = nx;
	}
	return stop ? -1 : n;
}

static int handle_mpi(struct cl *c)
{
	int n = 0;
	for (;;) {
		MPI_Status ms;
		int flag = 0, count;
		unsigned char *buf;
		MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, c->repl, &flag, &ms);
		if (!flag)
			return n;
		MPI_Get_count(&ms, MPI_BYTE, &count);
		if (!(buf = malloc(count ? (size_t)count : 1))) {
			fail_nomem(c, "receiving a change set");
			return n;
		}
		MPI_Recv(buf, count, MPI_BYTE, ms.MPI_SOURCE, ms.MPI_TAG, c->repl, MPI_STATUS_IGNORE);
		n++;
		switch (ms.MPI_TAG) {
		case T_REQ:
			request(c, ms.MPI_SOURCE);
			free(buf);
			break;
		case T_CS:
			sequence(c, ms.MPI_SOURCE, buf, (size_t)count);
			break;
		case T_GRANT: {
			int give_back;
			pthread_mutex_lock(&c->mtx);
			give_back = !c->want;
			if (!give_back)
				c->granted = 1;
			pthread_cond_broadcast(&c->cond);
			pthread_mutex_unlock(&c->mtx);
			if (give_back) { /* the writer gave up waiting */
				static unsigned char empty[8];
				isend(c, 0, T_CS, empty, 8, 0);
			}
			free(buf);
			break;
		}
		case T_FWD:
			apply(c, buf, (size_t)count);
			free(buf);
			break;
		default:
			free(buf);
		}
	}
}

/* Idle: wait for MPI traffic (polled) or a local post (signalled). */
static void nap(struct cl *c, int us)
{
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	ts.tv_nsec += (long)us * 1000;
	if (ts.tv_nsec >= 1000000000) {
		ts.tv_sec++;
		ts.tv_nsec -= 1000000000;
	}
	pthread_mutex_lock(&c->mtx);
	if (!c->in_head)
		pthread_cond_timedwait(&c->wake, &c->mtx, &ts);
	pthread_mutex_unlock(&c->mtx);
}

#define KEEP_IDLE_MS 200

/* Drops the keep pin of a wall that stopped framing (see the header). */
static void keep_expire(struct cl *c)
{
	pthread_mutex_lock(&c->mtx);
	/* An agreement posted ahead names a version only the keep pin holds. */
	if (c->keep_set && !c->in_frame && !c->ahead && now_ns() - c->last_frame_ns > KEEP_IDLE_MS * 1000000ull) {
		sgi_pin_clear(c->s, c->keep_pin);
		c->keep_set = 0;
	}
	pthread_mutex_unlock(&c->mtx);
}

/* Is a transaction under way that this thread's replies hold up?  A local
 * writer wants or holds the turn, or (rank 0) someone does.  Then the
 * thread polls fast; otherwise it backs off further (cfg.idle_us). */
static int busy(struct cl *c)
{
	int b;
	if (c->rank == 0 && (c->holder != HOLDER_NONE || c->qn > 0))
		return 1;
	pthread_mutex_lock(&c->mtx);
	b = c->want || c->granted;
	pthread_mutex_unlock(&c->mtx);
	return b || c->pend;
}

static void *repl_main(void *arg)
{
	struct cl *c = arg;
	int idle = 0;
	for (;;) {
		int a = handle_inbox(c), b, cap;
		if (a < 0)
			break;
		keep_expire(c);
		b = handle_mpi(c);
		reap_sends(c, 0);
		cap = busy(c) ? c->cfg.poll_us : c->cfg.idle_us;
		if (a || b)
			idle = 0;
		else if (idle < cap)
			idle = idle ? 2 * idle : 1;
		if (idle)
			nap(c, idle > cap ? cap : idle);
	}
	reap_sends(c, 1);
	return NULL;
}

/* --------------------------------------------------------- writer hooks */
static sg_status acquire(void *arg)
{
	struct cl *c = arg;
	struct timespec dl = deadline_ts(c);
	uint64_t t0 = now_ns();
	sg_status st = SG_OK;
	if (pthread_mutex_timedlock(&c->turn, &dl) != 0)
		return sgi_err(SG_ETIMEDOUT, "rank %d: another writer of this rank held the writer turn for %d ms",
		              c->rank, c->cfg.timeout_ms);
	pthread_mutex_lock(&c->mtx);
	if (c->failed) {
		pthread_mutex_unlock(&c->mtx);
		pthread_mutex_unlock(&c->turn);
		return failed_status(c, "writer");
	}
	c->want = 1;
	c->granted = 0;
	pthread_mutex_unlock(&c->mtx);
	post(c, M_REQ, NULL, 0);
	pthread_mutex_lock(&c->mtx);
	while (!c->granted && !c->failed)
		if (pthread_cond_timedwait(&c->cond, &c->mtx, &dl) != 0)
			break;
	if (!c->granted) {
		c->want = 0;
		st = c->failed ? failed_status(c, "writer")
		               : sgi_err(SG_ETIMEDOUT, "rank %d: no writer turn from rank 0 within %d ms", c->rank,
		                        c->cfg.timeout_ms);
	}
	c->st.turn_wait_ns += now_ns() - t0;
	pthread_mutex_unlock(&c->mtx);
	if (st)
		pthread_mutex_unlock(&c->turn);
	return st;
}

static void release(void *arg, struct sgi_cs *cs)
{
	struct cl *c = arg;
	size_t len = 8 + cs->len;
	unsigned char *buf = malloc(len);
	uint64_t stamp = now_ns();
	if (!buf) { /* committed here, and no way to tell the others */
		fail_nomem(c, "sending a change set; this replica now differs");
		len = 8;
		buf = calloc(1, 8); /* still try to give the turn back */
	}
	pthread_mutex_lock(&c->mtx);
	c->want = c->granted = 0;
	pthread_mutex_unlock(&c->mtx);
	if (!buf) {
		pthread_mutex_unlock(&c->turn);
		return;
	}
	memcpy(buf, &stamp, 8);
	if (len > 8)
		memcpy(buf + 8, cs->buf, cs->len);
	pthread_mutex_lock(&c->mtx);
	if (len > 8) {
		c->st.sent++;
		c->st.bytes_sent += len;
	}
	pthread_mutex_unlock(&c->mtx);
	post(c, M_CS, buf, len);
	pthread_mutex_unlock(&c->turn);
}

static const struct sgi_repl_ops ops = {acquire, release};

/* ------------------------------------------------------------ lifecycle */
sg_status sg_cluster_create(int *argc, char ***argv, const sg_cluster_config *cfg, sg_cluster **out)
{
	struct cl *c;
	int inited = 0, provided = 0;
	if (!out)
		return sgi_err(SG_EINVAL, "sg_cluster_create: out is NULL");
	MPI_Initialized(&inited);
	if (!inited) {
		if (MPI_Init_thread(argc, argv, MPI_THREAD_MULTIPLE, &provided) != MPI_SUCCESS)
			return sgi_err(SG_EREMOTE, "sg_cluster_create: MPI_Init_thread failed");
	} else
		MPI_Query_thread(&provided);
	if (provided < MPI_THREAD_MULTIPLE)
		return sgi_err(SG_ESTATE, "sg_cluster_create: MPI gives thread level %d, MPI_THREAD_MULTIPLE needed",
		              provided);
	if (!(c = calloc(1, sizeof *c)))
		return sgi_err(SG_ENOMEM, "sg_cluster_create");
	c->base.hooks = &hooks;
	sg_cluster_config_default(&c->cfg);
	if (cfg) {
		if (cfg->timeout_ms > 0)
			c->cfg.timeout_ms = cfg->timeout_ms;
		if (cfg->poll_us > 0)
			c->cfg.poll_us = cfg->poll_us;
		if (cfg->idle_us > 0)
			c->cfg.idle_us = cfg->idle_us;
		if (cfg->spin_us != 0)
			c->cfg.spin_us = cfg->spin_us < 0 ? 0 : cfg->spin_us;
	}
	c->owns_mpi = !inited;
	c->owner = pthread_self();
	MPI_Comm_dup(MPI_COMM_WORLD, &c->repl);
	MPI_Comm_dup(MPI_COMM_WORLD, &c->frame);
	MPI_Comm_rank(c->repl, &c->rank);
	MPI_Comm_size(c->repl, &c->size);
	c->holder = HOLDER_NONE;
	c->qcap = 4 * c->size; /* a writer that timed out may leave a stale request */
	c->q = calloc((size_t)c->qcap, sizeof *c->q);
	pthread_mutex_init(&c->mtx, NULL);
	pthread_cond_init(&c->cond, NULL);
	pthread_cond_init(&c->wake, NULL);
	pthread_mutex_init(&c->turn, NULL);
	if (!c->q || pthread_create(&c->th, NULL, repl_main, c) != 0) {
		free(c->q);
		free(c);
		return sgi_err(SG_ENOMEM, "sg_cluster_create: no memory or thread");
	}
	c->thread_up = 1;
	*out = &c->base;
	return SG_OK;
}

int sg_cluster_rank(const sg_cluster *cl) { return cl ? ((const struct cl *)cl)->rank : -1; }
int sg_cluster_size(const sg_cluster *cl) { return cl ? ((const struct cl *)cl)->size : 0; }

static int h_rank(sg_cluster *cl) { return sg_cluster_rank(cl); }
static int h_size(sg_cluster *cl) { return sg_cluster_size(cl); }

static uint64_t thread_cpu_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

/* The frame waits' time and CPU, for sg_cluster_stats. */
static void count_wait(struct cl *c, uint64_t t0, uint64_t cpu0)
{
	uint64_t t = now_ns() - t0, cpu = thread_cpu_ns() - cpu0;
	pthread_mutex_lock(&c->mtx);
	c->st.frame_wait_ns += t;
	c->st.frame_wait_cpu_ns += cpu;
	pthread_mutex_unlock(&c->mtx);
}

/* Waits for MPI requests on the frame communicator, bounded.
 *
 * A frame's collectives wait for the slowest rank, and then the others
 * must notice at once: a sleeping poll (nanosleep of 20 us takes ~70 with
 * Linux's timer slack) makes each round of an allreduce that much later
 * while every core may idle, which measured 0.6 ms of a 13 ms frame on 4
 * ranks.  So for the first cfg.spin_us it polls and yields (sched_yield hands
 * the core to any rank or llvmpipe thread that can run, and costs nothing
 * when none can), then sleeps between polls, so a rank left waiting long
 * (a peer paused, or dead: the timeout) does not burn a core. */
static sg_status wait_reqs(struct cl *c, MPI_Request *r, int n, const char *what)
{
	uint64_t t0 = now_ns(), cpu0 = thread_cpu_ns(), t;
	int done = 0;
	for (;;) {
		MPI_Testall(n, r, &done, MPI_STATUSES_IGNORE);
		if (done) {
			count_wait(c, t0, cpu0);
			return SG_OK;
		}
		t = now_ns() - t0;
		if (t < (uint64_t)c->cfg.spin_us * 1000u) {
			sched_yield();
			continue;
		}
		if (t > (uint64_t)c->cfg.timeout_ms * 1000000u) {
			count_wait(c, t0, cpu0);
			pthread_mutex_lock(&c->mtx);
			fail_locked(c, SG_ETIMEDOUT, "%s: not every rank arrived within %d ms", what, c->cfg.timeout_ms);
			pthread_mutex_unlock(&c->mtx);
			return sgi_err(SG_ETIMEDOUT, "rank %d: %s: not every rank arrived within %d ms", c->rank, what,
			              c->cfg.timeout_ms);
		}
		sleep_us(20);
	}
}

static sg_status check(struct cl *c, const char *fn)
{
	int f;
	if (!pthread_equal(pthread_self(), c->owner))
		return sgi_err(SG_ETHREAD, "%s: cluster used from a thread other than its creator", fn);
	pthread_mutex_lock(&c->mtx);
	f = c->failed;
	pthread_mutex_unlock(&c->mtx);
	return f ? failed_status(c, fn) : SG_OK;
}

static sg_status h_barrier(sg_cluster *cl, const char *what)
{
	struct cl *c = (struct cl *)cl;
	MPI_Request r;
	sg_status st = check(c, what);
	if (st)
		return st;
	MPI_Ibarrier(c->frame, &r);
	return wait_reqs(c, &r, 1, what);
}

/* Slots freed by commits up to `gate` may be reused (see the header).
 * Relaxed: a stale, smaller gate only delays reuse. */
static void set_gate(sg_scene *s, uint64_t gate)
{
	int k;
	for (k = 0; k < SGI_K_COUNT; k++)
		atomic_store_explicit(&s->pools[k].gate, gate, memory_order_relaxed);
}

/* A collective reported a failure: ours, or another rank's. */
static sg_status remote_failure(struct cl *c, const char *fn)
{
	sg_status st;
	pthread_mutex_lock(&c->mtx);
	st = c->failed ? failed_status(c, fn)
	               : fail_locked(c, SG_EREMOTE, "%s: another rank failed (see its message)", fn);
	pthread_mutex_unlock(&c->mtx);
	return st;
}

sg_status sg_cluster_attach(sg_cluster *cl, sg_scene *s)
{
	struct cl *c = (struct cl *)cl;
	uint8_t tag = 0;
	sg_status st, any;
	int mine, all;
	MPI_Request r;
	if (!c || !s)
		return sgi_err(SG_EINVAL, "sg_cluster_attach: NULL argument");
	if ((st = check(c, "sg_cluster_attach")))
		return st;
	if (c->s)
		return sgi_err(SG_ESTATE, "sg_cluster_attach: a scene is attached already");
	/* One tag for every replica, so handles are equal. */
	tag = (uint8_t)(0xA0 + c->size % 16);
	st = sgi_repl_attach(s, &ops, c, tag);
	mine = st != SG_OK;
	/* Before the collective: once it completes rank 0 may write, and the
	 * replication thread must know where to apply. */
	pthread_mutex_lock(&c->mtx);
	c->s = mine ? NULL : s;
	pthread_mutex_unlock(&c->mtx);
	MPI_Iallreduce(&mine, &all, 1, MPI_INT, MPI_MAX, c->frame, &r);
	if ((any = wait_reqs(c, &r, 1, "sg_cluster_attach")))
		return any;
	if (st)
		return st;
	if (all) {
		sgi_repl_attach(s, NULL, NULL, 0);
		pthread_mutex_lock(&c->mtx);
		c->s = NULL;
		pthread_mutex_unlock(&c->mtx);
		return sgi_err(SG_EREMOTE, "sg_cluster_attach: another rank's scene could not be attached");
	}
	set_gate(s, 0); /* no reuse until a frame says where pins are */
	/* Without a keep pin every frame syncs: slower, still correct. */
	if (sgi_pin_acquire(s, &c->keep_pin) != SG_OK)
		c->keep_pin = -1;
	return SG_OK;
}

/* The collective heart of a frame and of sync: see the file comment. */
static sg_status agree(struct cl *c, int pin, uint64_t *snap, const char *fn)
{
	uint64_t S = 0, red[2], out[2];
	MPI_Request r;
	sg_status st;
	int local_fail = 0;
	if ((st = check(c, fn)))
		return st;
	if (!c->s)
		return sgi_err(SG_ESTATE, "%s: no scene attached", fn);
	/* Everyone arrives before rank 0 holds the turn: a rank still joining
	 * its writer threads needs the turn to get here. */
	MPI_Ibarrier(c->frame, &r);
	if ((st = wait_reqs(c, &r, 1, fn)))
		return st;
	if (c->rank == 0) {
		struct timespec dl = deadline_ts(c);
		post(c, M_HOLD, NULL, 0);
		pthread_mutex_lock(&c->mtx);
		while (!c->hold_granted && !c->failed)
			if (pthread_cond_timedwait(&c->cond, &c->mtx, &dl) != 0)
				break;
		if (!c->hold_granted && !c->failed)
			fail_locked(c, SG_ETIMEDOUT, "%s: a writer kept the writer turn for %d ms", fn, c->cfg.timeout_ms);
		local_fail = !c->hold_granted;
		pthread_mutex_unlock(&c->mtx);
		S = atomic_load_explicit(&c->s->seq, memory_order_acquire);
		if (local_fail)
			S = 0;
	}
	MPI_Ibcast(&S, 1, MPI_UINT64_T, 0, c->frame, &r);
	if ((st = wait_reqs(c, &r, 1, fn)))
		return st;
	if (S == 0)
		local_fail = 1;
	if (!local_fail) {
		struct timespec dl = deadline_ts(c);
		pthread_mutex_lock(&c->mtx);
		while (atomic_load_explicit(&c->s->seq, memory_order_acquire) < S && !c->failed)
			if (pthread_cond_timedwait(&c->cond, &c->mtx, &dl) != 0)
				break;
		if (atomic_load_explicit(&c->s->seq, memory_order_acquire) != S)
			fail_locked(c, SG_ETIMEDOUT, "%s: this replica did not reach version %llu within %d ms", fn,
			            (unsigned long long)S, c->cfg.timeout_ms);
		local_fail = c->failed;
		pthread_mutex_unlock(&c->mtx);
	}
	{
		/* Pin S inside a reader section (reclaim.c), and find the
		 * smallest pin here for the slot-reuse gate. */
		uint64_t lo, m;
		uint64_t cur = sgi_core_read_begin(c->s);
		if (pin >= 0 && !local_fail)
			sgi_pin_set(c->s, pin, S);
		lo = cur < S ? cur : S;
		m = sgi_pins_min(c->s);
		if (m < lo)
			lo = m;
		sgi_core_read_end(c->s);
		red[0] = (uint64_t)local_fail;
		red[1] = UINT64_MAX - lo;
	}
	MPI_Iallreduce(red, out, 2, MPI_UINT64_T, MPI_MAX, c->frame, &r);
	st = wait_reqs(c, &r, 1, fn);
	if (c->rank == 0) {
		/* Cleared here, not by the replication thread: the next frame must
		 * not see this frame's grant. */
		pthread_mutex_lock(&c->mtx);
		c->hold_granted = 0;
		pthread_mutex_unlock(&c->mtx);
		post(c, M_UNHOLD, NULL, 0);
	}
	if (st)
		return st;
	if (out[0]) {
		if (pin >= 0)
			sgi_pin_clear(c->s, pin);
		return remote_failure(c, fn);
	}
	set_gate(c->s, UINT64_MAX - out[1]);
	if (snap)
		*snap = S;
	return SG_OK;
}

/* Pins S in `pin` (when >= 0) and the keep pin, inside a reader section
 * as reclaim.c requires of a new pin. */
static void pin_frame(struct cl *c, int pin, uint64_t S)
{
	sgi_core_read_begin(c->s);
	if (pin >= 0)
		sgi_pin_set(c->s, pin, S);
	if (c->keep_pin >= 0)
		sgi_pin_set(c->s, c->keep_pin, S);
	sgi_core_read_end(c->s);
}

/* What a rank says in a frame's allreduce: failed, its seq, its smallest
 * pin, and whether it lacks a keep pin (`fast` 0: the first frame, or its
 * pin expired).  Inside a section: the pins read are those the reclaimer
 * honours (reclaim.c), ours included. */
static void frame_say(struct cl *c, int fast, uint64_t red[4])
{
	uint64_t cur = sgi_core_read_begin(c->s), lo = sgi_pins_min(c->s);
	if (cur < lo)
		lo = cur;
	sgi_core_read_end(c->s);
	pthread_mutex_lock(&c->mtx);
	red[0] = (uint64_t)(c->failed != 0); /* since check(): the replication thread's */
	pthread_mutex_unlock(&c->mtx);
	red[1] = UINT64_MAX - cur;
	red[2] = UINT64_MAX - lo;
	red[3] = !fast;
}

/* Acts on a frame's allreduce.  Every rank must take the same path, so a
 * rank without a keep pin says so in the same allreduce, and then all of
 * them answer *sync to run the full agreement instead. */
static sg_status frame_hear(struct cl *c, int pin, const uint64_t out[4], uint64_t *snap, int *sync,
                            const char *fn)
{
	uint64_t S;
	if (out[0])
		return remote_failure(c, fn);
	if ((*sync = out[3] != 0))
		return SG_OK;
	S = UINT64_MAX - out[1];
	pin_frame(c, pin, S);
	set_gate(c->s, UINT64_MAX - out[2]);
	*snap = S;
	return SG_OK;
}

/* A frame after the first: one allreduce (see the header). */
static sg_status agree_frame(struct cl *c, int pin, int fast, uint64_t *snap, int *sync, const char *fn)
{
	uint64_t red[4], out[4];
	MPI_Request r;
	sg_status st;
	if ((st = check(c, fn)))
		return st;
	frame_say(c, fast, red);
	MPI_Iallreduce(red, out, 4, MPI_UINT64_T, MPI_MAX, c->frame, &r);
	if ((st = wait_reqs(c, &r, 1, fn)))
		return st;
	return frame_hear(c, pin, out, snap, sync, fn);
}

/* The oldest agreement posted ahead, waited for and taken off the ring. */
static sg_status ahead_wait(struct cl *c, uint64_t out[4], const char *fn)
{
	struct ahead *a = &c->ah[c->a0];
	sg_status st = wait_reqs(c, &a->req, 1, fn);
	memcpy(out, a->out, sizeof a->out);
	pthread_mutex_lock(&c->mtx);
	c->a0 = (c->a0 + 1) % SG_WALL_LATENCY_MAX;
	c->ahead--;
	pthread_mutex_unlock(&c->mtx);
	return st;
}

/* Completes every agreement in flight; the first error wins. */
static sg_status ahead_drain(struct cl *c, const char *fn)
{
	uint64_t out[4];
	sg_status st = SG_OK, ws;
	while (c->ahead)
		if ((ws = ahead_wait(c, out, fn)) && !st)
			st = ws;
	return st;
}

/* With depth L, this frame's agreement is the oldest in flight (values
 * said while frame N-L drew), and this frame tops the ring up to L before
 * it draws: no rank waits for another here unless one is L frames behind.
 * S is then the smallest seq applied anywhere L frames ago: every replica
 * has it, and the keep pin (an earlier frame's S, no larger, which does not
 * expire while an agreement is posted) holds what it needs. */
static sg_status h_frame_sync(sg_cluster *cl, sg_scene *s, int pin, int depth, uint64_t *snap)
{
	struct cl *c = (struct cl *)cl;
	uint64_t out[4];
	sg_status st;
	int fast, sync = 0;
	if (s != c->s)
		return sgi_err(SG_EINVAL, "sg_wall_frame: the wall's scene is not the cluster's");
	if (depth < 0 || depth > SG_WALL_LATENCY_MAX)
		return sgi_err(SG_EINVAL, "sg_wall_frame: latency %d", depth);
	pthread_mutex_lock(&c->mtx);
	c->in_frame = 1;
	fast = c->keep_set;
	pthread_mutex_unlock(&c->mtx);
	if (c->ahead) {
		if (!(st = check(c, "sg_wall_frame")) && !(st = ahead_wait(c, out, "sg_wall_frame")))
			st = frame_hear(c, pin, out, snap, &sync, "sg_wall_frame");
		/* Every rank heard the same: all drop the stale agreements. */
		if (!st && sync)
			st = ahead_drain(c, "sg_wall_frame");
	} else
		st = agree_frame(c, pin, fast, snap, &sync, "sg_wall_frame");
	if (!st && sync && !(st = agree(c, pin, snap, "sg_wall_frame")))
		pin_frame(c, -1, *snap);
	pthread_mutex_lock(&c->mtx);
	if (!st && c->keep_pin >= 0) {
		c->keep_set = 1;
		c->last_frame_ns = now_ns();
	}
	fast = c->keep_set;
	pthread_mutex_unlock(&c->mtx);
	/* in_frame still keeps the keep pin while the ring is topped up. */
	while (!st && c->ahead < depth) {
		struct ahead *a = &c->ah[(c->a0 + c->ahead) % SG_WALL_LATENCY_MAX];
		frame_say(c, fast, a->red);
		MPI_Iallreduce(a->red, a->out, 4, MPI_UINT64_T, MPI_MAX, c->frame, &a->req);
		pthread_mutex_lock(&c->mtx);
		c->ahead++;
		pthread_mutex_unlock(&c->mtx);
	}
	pthread_mutex_lock(&c->mtx);
	c->in_frame = 0;
	pthread_mutex_unlock(&c->mtx);
	return st;
}

/* Completes what the wall left posted: the agreements ahead.  Collective. */
static sg_status h_frame_end(sg_cluster *cl) { return ahead_drain((struct cl *)cl, "sg_wall_destroy"); }

/* Grows a kept buffer to at least `need` bytes; 0 on success. */
static int reserve(void **p, size_t *cap, size_t need)
{
	void *np;
	if (need <= *cap)
		return 0;
	if (!(np = realloc(*p, need)))
		return -1;
	*p = np;
	*cap = need;
	return 0;
}

/* Posts the swap barrier and, with `collect`, the tiles' transfer to rank
 * 0, which then overlaps it instead of following it; into the ring's next
 * set. */
static sg_status h_gather_post(sg_cluster *cl, const struct sgi_wall_geom *g, const sg_image *imgs, const int *ids,
                               int n, int collect)
{
	struct cl *c = (struct cl *)cl;
	size_t bytes = (size_t)g->tile_width * g->tile_height * 4;
	int ntiles = g->cols * g->rows, i, k = 0;
	struct gset *gs;
	sg_status st;
	if (c->gn == SG_WALL_LATENCY_MAX)
		return sgi_err(SG_ESTATE, "sg_wall_frame: %d frames' swaps are posted already", c->gn);
	if ((st = check(c, "sg_wall_frame (swap barrier)")))
		return st;
	gs = &c->g[(c->g0 + c->gn) % SG_WALL_LATENCY_MAX];
	if (reserve((void **)&gs->req, &gs->cap_req, ((size_t)ntiles + 1) * sizeof *gs->req) ||
	    (collect && c->rank == 0 && reserve((void **)&gs->buf, &gs->cap_buf, (size_t)ntiles * bytes)))
		return sgi_err(SG_ENOMEM, "sg_wall_frame: gather");
	MPI_Ibarrier(c->frame, &gs->req[k++]);
	if (collect && c->rank != 0) {
		for (i = 0; i < n; i++) {
			const unsigned char *px = imgs[i].rgba;
			if (!px) { /* no image yet (a latency mode's first frame): black */
				if (reserve((void **)&gs->buf, &gs->cap_buf, bytes)) {
					/* The barrier is posted: others wait for it. */
					wait_reqs(c, gs->req, k, "sg_wall_frame (swap barrier)");
					return sgi_err(SG_ENOMEM, "sg_wall_frame: gather");
				}
				memset(gs->buf, 0, bytes);
				px = gs->buf;
			}
			MPI_Isend(px, (int)bytes, MPI_BYTE, 0, T_TILE + ids[i], c->frame, &gs->req[k++]);
		}
	} else if (collect)
		for (i = 0; i < ntiles; i++)
			if (i % c->size != 0)
				MPI_Irecv(gs->buf + (size_t)i * bytes, (int)bytes, MPI_BYTE, i % c->size, T_TILE + i, c->frame,
				          &gs->req[k++]);
	gs->k = k;
	c->gn++;
	return SG_OK;
}

/* Waits for the oldest set h_gather_post posted; rank 0 blits every tile
 * into out (imgs: its own tiles of that frame).  Each tile's messages carry
 * its tag, and MPI does not let messages of one tag overtake each other,
 * so the ring's sets receive their own frame's tiles in order. */
static sg_status h_gather_wait(sg_cluster *cl, const struct sgi_wall_geom *g, const sg_image *imgs, const int *ids,
                               int n, sg_image *out, uint64_t *wait_ns)
{
	struct cl *c = (struct cl *)cl;
	size_t bytes = (size_t)g->tile_width * g->tile_height * 4;
	int ntiles = g->cols * g->rows, i, j, k;
	struct gset *gs = &c->g[c->g0];
	uint64_t t0 = now_ns();
	sg_status st;
	if (!c->gn) {
		*wait_ns = 0;
		return SG_OK;
	}
	k = gs->k;
	gs->k = 0;
	c->g0 = (c->g0 + 1) % SG_WALL_LATENCY_MAX;
	c->gn--;
	st = k ? wait_reqs(c, gs->req, k, "sg_wall_frame (swap barrier and gather)") : SG_OK;
	*wait_ns = now_ns() - t0;
	if (st || c->rank != 0 || !out)
		return st;
	for (i = 0; i < ntiles; i++) {
		sg_image t = {g->tile_width, g->tile_height, gs->buf + (size_t)i * bytes};
		const sg_image *src = &t;
		if (i % c->size == 0) /* this rank's own */
			for (src = NULL, j = 0; j < n; j++)
				if (ids[j] == i && imgs[j].rgba)
					src = &imgs[j];
		if (src)
			sg_image_blit(out, (i % g->cols) * g->tile_width, (i / g->cols) * g->tile_height, src);
	}
	return SG_OK;
}

static const struct sgi_cluster_hooks hooks = {h_rank,        h_size,        h_frame_sync, h_frame_end,
                                              h_gather_post, h_gather_wait, h_barrier};

sg_status sg_cluster_sync(sg_cluster *cl)
{
	if (!cl)
		return sgi_err(SG_EINVAL, "sg_cluster_sync: cluster is NULL");
	return agree((struct cl *)cl, -1, NULL, "sg_cluster_sync");
}

sg_status sg_cluster_verify(sg_cluster *cl)
{
	struct cl *c = (struct cl *)cl;
	uint64_t d, *all;
	MPI_Request r;
	sg_status st;
	int i;
	if (!c)
		return sgi_err(SG_EINVAL, "sg_cluster_verify: cluster is NULL");
	if ((st = agree(c, -1, NULL, "sg_cluster_verify")))
		return st;
	d = sgi_repl_digest(c->s);
	if (!(all = calloc((size_t)c->size, sizeof *all)))
		return sgi_err(SG_ENOMEM, "sg_cluster_verify");
	MPI_Iallgather(&d, 1, MPI_UINT64_T, all, 1, MPI_UINT64_T, c->frame, &r);
	st = wait_reqs(c, &r, 1, "sg_cluster_verify");
	for (i = 1; !st && i < c->size; i++)
		if (all[i] != all[0])
			st = sgi_err(SG_EREMOTE, "sg_cluster_verify: rank %d's replica differs from rank 0's (%016llx vs %016llx)",
			            i, (unsigned long long)all[i], (unsigned long long)all[0]);
	free(all);
	return st;
}

sg_status sg_cluster_stats_get(sg_cluster *cl, sg_cluster_stats *out)
{
	struct cl *c = (struct cl *)cl;
	if (!c || !out)
		return sgi_err(SG_EINVAL, "sg_cluster_stats_get: NULL argument");
	pthread_mutex_lock(&c->mtx);
	*out = c->st;
	pthread_mutex_unlock(&c->mtx);
	return SG_OK;
}

sg_status sg_cluster_stats_reset(sg_cluster *cl)
{
	struct cl *c = (struct cl *)cl;
	if (!c)
		return sgi_err(SG_EINVAL, "sg_cluster_stats_reset: cluster is NULL");
	pthread_mutex_lock(&c->mtx);
	memset(&c->st, 0, sizeof c->st);
	pthread_mutex_unlock(&c->mtx);
	return SG_OK;
}

sg_status sg_cluster_destroy(sg_cluster *cl)
{
	struct cl *c = (struct cl *)cl;
	sg_status st = SG_OK;
	int i;
	if (!c)
		return SG_OK;
	if (!pthread_equal(pthread_self(), c->owner))
		return sgi_err(SG_ETHREAD, "sg_cluster_destroy: cluster used from a thread other than its creator");
	if (c->s)
		st = sg_cluster_sync(cl);
	if (!st)
		st = h_barrier(cl, "sg_cluster_destroy");
	if (st) {
		/* Other ranks may wait for this one in a collective that can no
		 * longer complete: end the job rather than hang it. */
		fprintf(stderr, "sg_cluster: rank %d: %s; ending the job\n", c->rank, sg_errmsg());
		MPI_Abort(MPI_COMM_WORLD, 3);
	}
	post(c, M_STOP, NULL, 0);
	pthread_join(c->th, NULL);
	if (c->s && c->keep_pin >= 0)
		sgi_pin_release(c->s, c->keep_pin);
	if (c->s)
		sgi_repl_attach(c->s, NULL, NULL, 0);
	MPI_Comm_free(&c->repl);
	MPI_Comm_free(&c->frame);
	if (c->owns_mpi)
		MPI_Finalize();
	pthread_mutex_destroy(&c->mtx);
	pthread_cond_destroy(&c->cond);
	pthread_cond_destroy(&c->wake);
	pthread_mutex_destroy(&c->turn);
	free(c->q);
	for (i = 0; i < SG_WALL_LATENCY_MAX; i++) {
		free(c->g[i].req);
		free(c->g[i].buf);
	}
	free(c);
	return SG_OK;
}
