/*
 * sgt.h — helpers shared by the test suite (header-only, one copy per test
 * program); the renderer's tests include sgt_render.h, which adds to it.
 *
 *   OK(call), EXPECT(code, call)   cmocka assertions that print the status
 *                                  name and sg_errmsg() when they fail;
 *   TCHECK(cond, fmt, ...)         the same for threads other than the test's
 *                                  own (cmocka's asserts longjmp and must not
 *                                  run there): failures are counted and the
 *                                  test asserts the count after joining;
 *   sgt_writers_overlap_readers    what the backend under test promises
 *                                  (sg_backend_caps(), sg/scene.h):
 *                                  tests for one kind of backend skip()
 *                                  by it, never by the backend's name;
 *   sgt_now, sgt_seconds           deadlines for stress tests: every stress
 *                                  test runs for a time, not an iteration
 *                                  count, so that it ends under TSan too;
 *                                  SG_STRESS_SCALE (float) stretches it;
 *   sgt_check_graph                the invariants every snapshot must hold
 *                                  (links agree, bounds tight, nothing
 *                                  destroyed reachable);
 *   sgt_digest                     a byte image of everything the getters
 *                                  say about a set of objects, to prove that
 *                                  a refused call changed nothing.
 */
#ifndef SGT_H
#define SGT_H

#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "sg/sg.h"

#if defined(__SANITIZE_THREAD__)
#define SGT_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SGT_TSAN 1
#endif
#endif

/* ------------------------------------------------------- capabilities */
/* A writer never waits for an open reader section (rcu, epoch); without
 * it writers wait for readers (mutex, the paper's policy): sg/scene.h. */
static inline int sgt_writers_overlap_readers(void)
{
	return (sg_backend_caps() & SG_CAP_WRITERS_OVERLAP_READERS) != 0;
}

/* ------------------------------------------------------------ asserts */
static const char *const sgt_status_names[SG_STATUS_COUNT] __attribute__((unused)) = {
	"SG_OK",    "SG_EINVAL", "SG_ESTALE", "SG_ENOMEM", "SG_ECYCLE",  "SG_EFULL", "SG_EBUSY",
	"SG_EEXIST", "SG_ENOENT", "SG_ESTATE", "SG_ETHREAD", "SG_EIO",   "SG_EGL",   "SG_ETIMEDOUT",
	"SG_EREMOTE",
};

static inline const char *sgt_name(int st)
{
	return st >= 0 && st < SG_STATUS_COUNT ? sgt_status_names[st] : "(unknown status)";
}

static inline void sgt_expect_(int got, int want, const char *expr, const char *file, int line)
{
	if (got == want)
		return;
	print_error("%s:%d: %s\n    returned %s (%d), expected %s (%d)\n    sg_errmsg: %s\n", file, line,
	            expr, sgt_name(got), got, sgt_name(want), want, sg_errmsg());
	_fail(file, line);
}
#define OK(x) sgt_expect_((int)(x), SG_OK, #x, __FILE__, __LINE__)
#define EXPECT(code, x) sgt_expect_((int)(x), (int)(code), #x, __FILE__, __LINE__)

/* Failures seen by helper threads; tests assert it is 0 after joining. */
static _Atomic long sgt_tfails __attribute__((unused));

static inline void sgt_tfail(const char *file, int line, const char *cond, const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	long n = atomic_fetch_add(&sgt_tfails, 1);
	if (n >= 20) /* the first few are enough to debug */
		return;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	fprintf(stderr, "%s:%d: thread check failed: %s: %s\n", file, line, cond, msg);
}
#define TCHECK(cond, ...)                                                   \
	do {                                                                \
		if (!(cond))                                                \
			sgt_tfail(__FILE__, __LINE__, #cond, __VA_ARGS__);  \
	} while (0)
/* A status check for helper threads. */
#define TOK(x)                                                              \
	do {                                                                \
		int st__ = (int)(x);                                        \
		TCHECK(st__ == SG_OK, "%s returned %s: %s", #x, sgt_name(st__), sg_errmsg()); \
	} while (0)
#define assert_no_thread_failures() assert_int_equal(atomic_load(&sgt_tfails), 0)

/* --------------------------------------------------------------- time */
static inline double sgt_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* A stress test's running time: `base` seconds times SG_STRESS_SCALE. */
static inline double sgt_seconds(double base)
{
	const char *e = getenv("SG_STRESS_SCALE");
	double k = e && *e ? atof(e) : 1.0;
	if (!(k > 0))
		k = 1.0;
	return base * k;
}

static inline void sgt_sleep_ms(int ms)
{
	struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
	nanosleep(&ts, NULL);
}

/* A tiny PRNG per thread (xorshift64*). */
static inline uint64_t sgt_rand(uint64_t *s)
{
	uint64_t x = *s;
	x ^= x >> 12;
	x ^= x << 25;
	x ^= x >> 27;
	*s = x;
	return x * 0x2545F4914F6CDD1DULL;
}
static inline uint32_t sgt_rand_below(uint64_t *s, uint32_t n) { return (uint32_t)(sgt_rand(s) % n); }
static inline float sgt_rand_float(uint64_t *s, float lo, float hi)
{
	return lo + (hi - lo) * (float)(sgt_rand(s) >> 40) / (float)(1u << 24);
}

/* -------------------------------------------------------------- scene */
static inline sg_scene *sgt_scene_new(void)
{
	sg_scene *s = NULL;
	OK(sg_scene_create(NULL, &s));
	assert_non_null(s);
	return s;
}

/* Quiesces, checks that nothing is left once every object is gone, and
 * destroys.  Used by tests that destroyed all they made. */
static inline void sgt_scene_empty_and_free(sg_scene *s)
{
	sg_scene_stats st;
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.nodes + st.prims + st.textures, 0);
	assert_int_equal(st.versions_live, 0);
	assert_int_equal(st.retired_pending, 0);
	OK(sg_scene_destroy(s));
}

static inline int sgt_setup_scene(void **state)
{
	sg_scene *s = NULL;
	if (sg_scene_create(NULL, &s) != SG_OK)
		return -1;
	*state = s;
	return 0;
}

static inline int sgt_teardown_scene(void **state)
{
	sg_scene *s = *state;
	if (!s)
		return 0;
	if (sg_txn_active(s))
		sg_txn_abort(s);
	sg_scene_quiesce(s);
	return sg_scene_destroy(s) == SG_OK ? 0 : -1;
}

static inline int sgt_same(sg_node a, sg_node b) { return a.id == b.id; }

/* ------------------------------------------------------------- matrices */
/* Column-major 4x4: r = a * b. */
static inline void sgt_mat_mul(const float a[16], const float b[16], float r[16])
{
	float t[16];
	int i, j, k;
	for (j = 0; j < 4; j++)
		for (i = 0; i < 4; i++) {
			float v = 0;
			for (k = 0; k < 4; k++)
				v += a[k * 4 + i] * b[j * 4 + k];
			t[j * 4 + i] = v;
		}
	memcpy(r, t, sizeof t);
}

static inline void sgt_mat_point(const float m[16], const float p[3], float out[3])
{
	int i;
	for (i = 0; i < 3; i++)
		out[i] = m[i] * p[0] + m[4 + i] * p[1] + m[8 + i] * p[2] + m[12 + i];
}

static inline int sgt_close(float a, float b, float rel)
{
	return fabsf(a - b) <= rel * (1.0f + fabsf(a) + fabsf(b));
}

static inline int sgt_mat_close(const float a[16], const float b[16], float rel)
{
	int i;
	for (i = 0; i < 16; i++)
		if (!sgt_close(a[i], b[i], rel))
			return 0;
	return 1;
}

/* ------------------------------------------------------------ id sets */
/* Open-addressing set of nonzero 64-bit ids (handles, keys). */
struct sgt_set {
	uint64_t *v;
	size_t cap, n;
};

static inline void sgt_set_clear(struct sgt_set *s)
{
	if (s->v)
		memset(s->v, 0, s->cap * sizeof *s->v);
	s->n = 0;
}

static inline void sgt_set_free(struct sgt_set *s)
{
	free(s->v);
	memset(s, 0, sizeof *s);
}

static inline size_t sgt_set_slot(const struct sgt_set *s, uint64_t id)
{
	uint64_t h = id * 0x9E3779B97F4A7C15ULL;
	return (size_t)(h >> 17) & (s->cap - 1);
}

/* Returns 1 if id was added, 0 if already present. */
static inline int sgt_set_add(struct sgt_set *s, uint64_t id)
{
	size_t i;
	if ((s->n + 1) * 2 > s->cap) {
		struct sgt_set g = {calloc(s->cap ? s->cap * 2 : 64, sizeof(uint64_t)), s->cap ? s->cap * 2 : 64, 0};
		size_t k;
		if (!g.v)
			abort();
		for (k = 0; k < s->cap; k++)
			if (s->v[k])
				sgt_set_add(&g, s->v[k]);
		free(s->v);
		*s = g;
	}
	for (i = sgt_set_slot(s, id); s->v[i]; i = (i + 1) & (s->cap - 1))
		if (s->v[i] == id)
			return 0;
	s->v[i] = id;
	s->n++;
	return 1;
}

static inline int sgt_set_has(const struct sgt_set *s, uint64_t id)
{
	size_t i;
	if (!s->cap)
		return 0;
	for (i = sgt_set_slot(s, id); s->v[i]; i = (i + 1) & (s->cap - 1))
		if (s->v[i] == id)
			return 1;
	return 0;
}

/* ------------------------------------------------------ graph checks */
#define SGT_MAXLIST 1024

/* Getter for a whole id list; returns the status, *n the count (<= cap). */
static inline sg_status sgt_children(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count)
{
	sg_status st = sg_node_get_children(s, n, out, cap, count);
	if (st == SG_OK && *count > cap)
		return SG_EFULL; /* the tests' lists are bounded well below cap */
	return st;
}

static inline int sgt_box_has(const sg_bounds *b, const float p[3], float rel)
{
	int i;
	for (i = 0; i < 3; i++) {
		float tol = rel * (1.0f + fabsf(b->min[i]) + fabsf(b->max[i]) + fabsf(p[i]));
		if (p[i] < b->min[i] - tol || p[i] > b->max[i] + tol)
			return 0;
	}
	return 1;
}

struct sgt_box { float min[3], max[3]; int empty; };

static inline void sgt_box_init(struct sgt_box *b)
{
	int i;
	for (i = 0; i < 3; i++) {
		b->min[i] = INFINITY;
		b->max[i] = -INFINITY;
	}
	b->empty = 1;
}

static inline void sgt_box_point(struct sgt_box *b, const float p[3])
{
	int i;
	for (i = 0; i < 3; i++) {
		if (p[i] < b->min[i])
			b->min[i] = p[i];
		if (p[i] > b->max[i])
			b->max[i] = p[i];
	}
	b->empty = 0;
}

/* Adds the 8 corners of [mn,mx] transformed by m (NULL: identity). */
static inline void sgt_box_corners(struct sgt_box *b, const float mn[3], const float mx[3], const float *m)
{
	int c;
	for (c = 0; c < 8; c++) {
		float p[3] = {(c & 1) ? mx[0] : mn[0], (c & 2) ? mx[1] : mn[1], (c & 4) ? mx[2] : mn[2]}, q[3];
		if (m) {
			sgt_mat_point(m, p, q);
			sgt_box_point(b, q);
		} else
			sgt_box_point(b, p);
	}
}

/*
 * Checks one node as seen by the caller's current view (a reader section,
 * a transaction, or a fresh snapshot per call if neither is open — then
 * only call it when nothing writes concurrently):
 *   - every child lists n as a parent, every parent lists n as a child;
 *   - every child, parent and primitive answers its getters (no destroyed
 *     object is reachable);
 *   - n's bounds equal the union of its primitives' boxes and its
 *     children's bounds transformed by their local matrices (tolerance).
 * Writes a reason into why and returns 0 on the first violation.
 * Children are appended to *next (if not NULL) for a traversal.
 */
static inline int sgt_check_node(sg_scene *s, sg_node n, char *why, size_t wcap, sg_node *next, size_t *nnext,
                                 size_t next_cap)
{
	sg_node kids[SGT_MAXLIST], pars[SGT_MAXLIST], back[SGT_MAXLIST];
	sg_prim prims[SGT_MAXLIST];
	size_t nk, np, npr, nb, i, j;
	sg_bounds b, cb;
	struct sgt_box u;
	float m[16];
	sg_status st;
#define SGT_WHY(...) (snprintf(why, wcap, __VA_ARGS__), 0)
	if ((st = sgt_children(s, n, kids, SGT_MAXLIST, &nk)))
		return SGT_WHY("node %#llx: get_children: %s", (unsigned long long)n.id, sgt_name(st));
	if ((st = sg_node_get_parents(s, n, pars, SGT_MAXLIST, &np)) || np > SGT_MAXLIST)
		return SGT_WHY("node %#llx: get_parents: %s", (unsigned long long)n.id, sgt_name(st));
	if ((st = sg_node_get_prims(s, n, prims, SGT_MAXLIST, &npr)) || npr > SGT_MAXLIST)
		return SGT_WHY("node %#llx: get_prims: %s", (unsigned long long)n.id, sgt_name(st));
	if ((st = sg_node_get_bounds(s, n, &b)))
		return SGT_WHY("node %#llx: get_bounds: %s", (unsigned long long)n.id, sgt_name(st));
	sgt_box_init(&u);
	for (i = 0; i < nk; i++) {
		int found = 0;
		if ((st = sg_node_get_parents(s, kids[i], back, SGT_MAXLIST, &nb)) || nb > SGT_MAXLIST)
			return SGT_WHY("child %#llx of %#llx: get_parents: %s", (unsigned long long)kids[i].id,
			               (unsigned long long)n.id, sgt_name(st));
		for (j = 0; j < nb; j++)
			found += back[j].id == n.id;
		if (found != 1)
			return SGT_WHY("child %#llx of %#llx lists it %d times as a parent", (unsigned long long)kids[i].id,
			               (unsigned long long)n.id, found);
		for (j = 0; j < i; j++)
			if (kids[j].id == kids[i].id)
				return SGT_WHY("node %#llx lists child %#llx twice", (unsigned long long)n.id,
				               (unsigned long long)kids[i].id);
		if ((st = sg_node_get_bounds(s, kids[i], &cb)) || (st = sg_node_get_local_matrix(s, kids[i], m)))
			return SGT_WHY("child %#llx: bounds/matrix: %s", (unsigned long long)kids[i].id, sgt_name(st));
		if (!cb.empty)
			sgt_box_corners(&u, cb.min, cb.max, m);
		if (next && *nnext < next_cap)
			next[(*nnext)++] = kids[i];
	}
	for (i = 0; i < np; i++) {
		int found = 0;
		if ((st = sgt_children(s, pars[i], back, SGT_MAXLIST, &nb)))
			return SGT_WHY("parent %#llx of %#llx: get_children: %s", (unsigned long long)pars[i].id,
			               (unsigned long long)n.id, sgt_name(st));
		for (j = 0; j < nb; j++)
			found += back[j].id == n.id;
		if (found != 1)
			return SGT_WHY("parent %#llx of %#llx lists it %d times as a child", (unsigned long long)pars[i].id,
			               (unsigned long long)n.id, found);
	}
	for (i = 0; i < npr; i++) {
		float mn[3], mx[3];
		st = sg_prim_get_bounds(s, prims[i], mn, mx);
		if (st == SG_OK)
			sgt_box_corners(&u, mn, mx, NULL);
		else if (st != SG_ENOENT)
			return SGT_WHY("prim %#llx of %#llx: get_bounds: %s", (unsigned long long)prims[i].id,
			               (unsigned long long)n.id, sgt_name(st));
	}
	if (u.empty != !!b.empty)
		return SGT_WHY("node %#llx: bounds empty=%d but its contents say %d", (unsigned long long)n.id, b.empty,
		               u.empty);
	if (!u.empty)
		for (i = 0; i < 3; i++) {
			float tol = 1e-4f * (1.0f + fabsf(u.min[i]) + fabsf(u.max[i]));
			if (fabsf(u.min[i] - b.min[i]) > tol || fabsf(u.max[i] - b.max[i]) > tol)
				return SGT_WHY("node %#llx: bounds axis %d [%g, %g], contents say [%g, %g]",
				               (unsigned long long)n.id, (int)i, b.min[i], b.max[i], u.min[i], u.max[i]);
		}
	return 1;
#undef SGT_WHY
}

/*
 * Traverses from `roots` (stale roots are skipped when skip_stale, else a
 * failure) and checks every reachable node once.  Returns 1 if all hold.
 * *visited (if not NULL) gets the number of nodes checked.
 */
static inline int sgt_check_graph(sg_scene *s, const sg_node *roots, size_t nroots, int skip_stale, char *why,
                                  size_t wcap, size_t *visited)
{
	struct sgt_set seen = {0};
	sg_node *stack = malloc(sizeof *stack * 65536);
	size_t sp = 0, i, count = 0;
	int ok = 1;
	if (!stack)
		abort();
	for (i = 0; i < nroots && ok; i++) {
		char name[SG_NAME_MAX];
		sg_status st = sg_node_get_name(s, roots[i], name, sizeof name);
		if (st == SG_ESTALE && skip_stale)
			continue;
		if (st != SG_OK) {
			snprintf(why, wcap, "root %#llx: get_name: %s", (unsigned long long)roots[i].id, sgt_name(st));
			ok = 0;
			break;
		}
		stack[sp++] = roots[i];
		while (sp && ok) {
			sg_node n = stack[--sp];
			if (!sgt_set_add(&seen, n.id))
				continue;
			count++;
			ok = sgt_check_node(s, n, why, wcap, stack, &sp, 65536);
		}
	}
	if (visited)
		*visited = count;
	sgt_set_free(&seen);
	free(stack);
	return ok;
}

/* ------------------------------------------------------------- digests */
struct sgt_buf {
	unsigned char *p;
	size_t n, cap;
};

static inline void sgt_put(struct sgt_buf *b, const void *data, size_t n)
{
	if (b->n + n > b->cap) {
		size_t nc = b->cap ? b->cap * 2 : 4096;
		while (nc < b->n + n)
			nc *= 2;
		b->p = realloc(b->p, nc);
		if (!b->p)
			abort();
		b->cap = nc;
	}
	memcpy(b->p + b->n, data, n);
	b->n += n;
}
static inline void sgt_put_u64(struct sgt_buf *b, uint64_t v) { sgt_put(b, &v, sizeof v); }

/*
 * Everything the public getters answer about these objects (statuses
 * included, so stale handles are part of the image).  Getters allocate
 * nothing, so this is safe to run under fault injection.
 */
static inline void sgt_digest(sg_scene *s, const sg_node *nodes, size_t nn, const sg_prim *prims, size_t np,
                              const sg_texture *texs, size_t nt, struct sgt_buf *out)
{
	size_t i, c;
	int a;
	out->n = 0;
	for (i = 0; i < nn; i++) {
		sg_node l[SGT_MAXLIST];
		sg_prim pl[SGT_MAXLIST];
		char name[SG_NAME_MAX] = {0};
		float m[16];
		sg_bounds b;
		uint32_t mask = 0;
		sg_node_kind kind = 0;
		uint64_t user = 0;
		sg_props pr;
		sg_camera3d cam;
		memset(&b, 0, sizeof b);
		memset(m, 0, sizeof m);
		memset(&pr, 0, sizeof pr);
		memset(&cam, 0, sizeof cam);
		sgt_put_u64(out, nodes[i].id);
		sgt_put_u64(out, (uint64_t)sg_node_get_name(s, nodes[i], name, sizeof name));
		sgt_put(out, name, sizeof name);
		c = 0;
		sgt_put_u64(out, (uint64_t)sg_node_get_children(s, nodes[i], l, SGT_MAXLIST, &c));
		sgt_put_u64(out, c);
		sgt_put(out, l, sizeof *l * (c < SGT_MAXLIST ? c : SGT_MAXLIST));
		c = 0;
		sgt_put_u64(out, (uint64_t)sg_node_get_parents(s, nodes[i], l, SGT_MAXLIST, &c));
		sgt_put_u64(out, c);
		sgt_put(out, l, sizeof *l * (c < SGT_MAXLIST ? c : SGT_MAXLIST));
		c = 0;
		sgt_put_u64(out, (uint64_t)sg_node_get_prims(s, nodes[i], pl, SGT_MAXLIST, &c));
		sgt_put_u64(out, c);
		sgt_put(out, pl, sizeof *pl * (c < SGT_MAXLIST ? c : SGT_MAXLIST));
		sgt_put_u64(out, (uint64_t)sg_node_get_local_matrix(s, nodes[i], m));
		sgt_put(out, m, sizeof m);
		sgt_put_u64(out, (uint64_t)sg_node_get_bounds(s, nodes[i], &b));
		sgt_put(out, &b, sizeof b);
		sgt_put_u64(out, (uint64_t)sg_node_get_mask(s, nodes[i], &mask));
		sgt_put_u64(out, mask);
		sgt_put_u64(out, (uint64_t)sg_node_get_kind(s, nodes[i], &kind));
		sgt_put_u64(out, (uint64_t)kind);
		sgt_put_u64(out, (uint64_t)sg_node_get_user(s, nodes[i], &user));
		sgt_put_u64(out, user);
		sgt_put_u64(out, (uint64_t)sg_node_get_props(s, nodes[i], &pr));
		sgt_put(out, &pr, sizeof pr);
		sgt_put_u64(out, (uint64_t)sg_node_get_camera3d(s, nodes[i], &cam));
		sgt_put(out, &cam, sizeof cam);
	}
	for (i = 0; i < np; i++) {
		sg_prim_type type = 0;
		uint64_t key = 0;
		float mn[3] = {0}, mx[3] = {0};
		sgt_put_u64(out, prims[i].id);
		sgt_put_u64(out, (uint64_t)sg_prim_get_type(s, prims[i], &type));
		sgt_put_u64(out, (uint64_t)type);
		sgt_put_u64(out, (uint64_t)sg_prim_get_key(s, prims[i], &key));
		sgt_put_u64(out, key);
		sgt_put_u64(out, (uint64_t)sg_prim_get_bounds(s, prims[i], mn, mx));
		sgt_put(out, mn, sizeof mn);
		sgt_put(out, mx, sizeof mx);
		for (a = 0; a < SG_ATTR_COUNT; a++) {
			uint32_t cnt = 0;
			sgt_put_u64(out, (uint64_t)sg_prim_get_count(s, prims[i], (sg_attrib)a, &cnt));
			sgt_put_u64(out, cnt);
			if (cnt && cnt <= 4096) {
				float data[4 * 4096];
				sgt_put_u64(out, (uint64_t)sg_prim_read_array(s, prims[i], (sg_attrib)a, 0, data, cnt));
				sgt_put(out, data, (size_t)cnt * (a == SG_ATTR_COLOR ? 16 : a == SG_ATTR_TEXCOORD ? 8
				                                                         : a == SG_ATTR_INDEX   ? 4
				                                                                                : 12));
			}
		}
	}
	for (i = 0; i < nt; i++) {
		int w = 0, h = 0;
		uint64_t k1 = 0, k2 = 0;
		sg_texture_params tp;
		memset(&tp, 0, sizeof tp);
		sgt_put_u64(out, texs[i].id);
		sgt_put_u64(out, (uint64_t)sg_texture_get_size(s, texs[i], &w, &h));
		sgt_put_u64(out, (uint64_t)w);
		sgt_put_u64(out, (uint64_t)h);
		sgt_put_u64(out, (uint64_t)sg_texture_get_keys(s, texs[i], &k1, &k2));
		sgt_put_u64(out, k1);
		sgt_put_u64(out, k2);
		sgt_put_u64(out, (uint64_t)sg_texture_get_params(s, texs[i], &tp));
		sgt_put(out, &tp, sizeof tp);
	}
}

static inline int sgt_buf_eq(const struct sgt_buf *a, const struct sgt_buf *b)
{
	return a->n == b->n && (a->n == 0 || memcmp(a->p, b->p, a->n) == 0);
}

/* ------------------------------------------------ borrowed-data counter */
/* A free function that counts its calls per argument. */
struct sgt_freecount {
	_Atomic int calls;
	const void *expect; /* the pointer it must be given (NULL: any) */
	_Atomic int wrong;
};

static inline void sgt_count_free(void *data, void *arg)
{
	struct sgt_freecount *fc = arg;
	if (fc->expect && data != fc->expect)
		atomic_fetch_add(&fc->wrong, 1);
	atomic_fetch_add(&fc->calls, 1);
}

#endif
