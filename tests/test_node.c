/*
 * test_node.c — sg/node.h: creation and destruction, topology (children,
 * parents, primitives, cycles, merge), names, transforms, masks, kinds,
 * the user value, bounds.  Every refused call is checked to change nothing
 * (a digest of everything the getters say, before and after).
 */
#include <float.h>
#include <math.h>

#include "sgt.h"

#define DIGEST_BEGIN(s, nodes, nn, prims, np)                              \
	struct sgt_buf d_before_ = {0}, d_after_ = {0};                      \
	sgt_digest((s), (nodes), (nn), (prims), (np), NULL, 0, &d_before_)
#define DIGEST_SAME(s, nodes, nn, prims, np)                               \
	do {                                                               \
		sgt_digest((s), (nodes), (nn), (prims), (np), NULL, 0, &d_after_); \
		assert_true(sgt_buf_eq(&d_before_, &d_after_));            \
	} while (0)
#define DIGEST_END() (free(d_before_.p), free(d_after_.p))

static size_t kids(sg_scene *s, sg_node n, sg_node *out)
{
	size_t c = 0;
	OK(sg_node_get_children(s, n, out, 16, &c));
	assert_true(c <= 16);
	return c;
}

static size_t parents(sg_scene *s, sg_node n, sg_node *out)
{
	size_t c = 0;
	OK(sg_node_get_parents(s, n, out, 16, &c));
	assert_true(c <= 16);
	return c;
}

static int has(const sg_node *l, size_t n, sg_node x)
{
	size_t i;
	for (i = 0; i < n; i++)
		if (l[i].id == x.id)
			return 1;
	return 0;
}

static void check_graph(sg_scene *s, const sg_node *roots, size_t n)
{
	char why[256] = "";
	if (!sgt_check_graph(s, roots, n, 0, why, sizeof why, NULL))
		fail_msg("graph check: %s", why);
}

static void test_create_destroy(void **state)
{
	sg_scene *s = *state;
	sg_node n = {0x99}, m;
	char name[SG_NAME_MAX];
	EXPECT(SG_EINVAL, sg_node_create(s, NULL));
	EXPECT(SG_EINVAL, sg_node_create(NULL, &n));
	assert_int_equal(n.id, 0x99);
	OK(sg_node_create(s, &n));
	assert_true(n.id != 0);
	OK(sg_node_create(s, &m));
	assert_true(m.id != n.id);
	/* Defaults. */
	{
		float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, l[16];
		uint32_t mask;
		sg_node_kind k;
		uint64_t u = 5;
		sg_bounds b;
		size_t c = 9;
		OK(sg_node_get_name(s, n, name, sizeof name));
		assert_string_equal(name, "");
		OK(sg_node_get_local_matrix(s, n, l));
		assert_memory_equal(l, id, sizeof id);
		OK(sg_node_get_mask(s, n, &mask));
		assert_int_equal(mask, SG_MASK_DEFAULT);
		OK(sg_node_get_kind(s, n, &k));
		assert_int_equal(k, SG_NODE_GROUP);
		OK(sg_node_get_user(s, n, &u));
		assert_int_equal(u, 0);
		OK(sg_node_get_bounds(s, n, &b));
		assert_true(b.empty);
		OK(sg_node_get_children(s, n, NULL, 0, &c));
		assert_int_equal(c, 0);
		OK(sg_node_get_parents(s, n, NULL, 0, &c));
		assert_int_equal(c, 0);
		OK(sg_node_get_prims(s, n, NULL, 0, &c));
		assert_int_equal(c, 0);
	}
	EXPECT(SG_EINVAL, sg_node_destroy(NULL, n));
	EXPECT(SG_ESTALE, sg_node_destroy(s, SG_NULL_NODE));
	OK(sg_node_destroy(s, n));
	EXPECT(SG_ESTALE, sg_node_destroy(s, n));
	EXPECT(SG_ESTALE, sg_node_get_name(s, n, name, sizeof name));
	OK(sg_node_destroy(s, m));
}

static void test_names(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	char name[SG_NAME_MAX], longest[SG_NAME_MAX], toolong[SG_NAME_MAX + 1], small[4] = "abc";
	OK(sg_node_create(s, &n));
	OK(sg_node_set_name(s, n, "root"));
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, "root");
	memset(longest, 'x', SG_NAME_MAX - 1);
	longest[SG_NAME_MAX - 1] = 0;
	memset(toolong, 'y', SG_NAME_MAX);
	toolong[SG_NAME_MAX] = 0;
	OK(sg_node_set_name(s, n, longest));
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, longest);
	EXPECT(SG_EINVAL, sg_node_set_name(s, n, toolong));
	EXPECT(SG_EINVAL, sg_node_set_name(s, n, NULL));
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, longest); /* unchanged */
	/* Buffers: NULL, 0, too small (untouched), exactly enough. */
	EXPECT(SG_EINVAL, sg_node_get_name(s, n, NULL, 10));
	EXPECT(SG_EINVAL, sg_node_get_name(s, n, name, 0));
	EXPECT(SG_EINVAL, sg_node_get_name(s, n, small, sizeof small));
	assert_string_equal(small, "abc");
	OK(sg_node_set_name(s, n, "abc"));
	OK(sg_node_get_name(s, n, small, sizeof small));
	assert_string_equal(small, "abc");
	OK(sg_node_set_name(s, n, ""));
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, "");
	EXPECT(SG_ESTALE, sg_node_set_name(s, SG_NULL_NODE, "x"));
	EXPECT(SG_ESTALE, sg_node_get_name(s, SG_NULL_NODE, name, sizeof name));
	EXPECT(SG_EINVAL, sg_node_set_name(NULL, n, "x"));
	EXPECT(SG_EINVAL, sg_node_get_name(NULL, n, name, sizeof name));
	OK(sg_node_destroy(s, n));
}

static void test_children(void **state)
{
	sg_scene *s = *state;
	sg_node a, b, c, l[16], all[3];
	size_t cnt;
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_node_create(s, &c));
	all[0] = a, all[1] = b, all[2] = c;
	OK(sg_node_add_child(s, a, b));
	OK(sg_node_add_child(s, a, c));
	assert_int_equal(kids(s, a, l), 2);
	assert_true(l[0].id == b.id && l[1].id == c.id); /* in insertion order */
	assert_int_equal(parents(s, b, l), 1);
	assert_true(l[0].id == a.id);
	/* Count only; a short buffer gets what fits and the full count. */
	OK(sg_node_get_children(s, a, NULL, 0, &cnt));
	assert_int_equal(cnt, 2);
	l[1].id = 0x42;
	OK(sg_node_get_children(s, a, l, 1, &cnt));
	assert_int_equal(cnt, 2);
	assert_true(l[0].id == b.id && l[1].id == 0x42);
	EXPECT(SG_EINVAL, sg_node_get_children(s, a, NULL, 4, &cnt));
	EXPECT(SG_EINVAL, sg_node_get_children(s, a, l, 4, NULL));
	EXPECT(SG_EINVAL, sg_node_get_parents(s, a, NULL, 4, &cnt));
	EXPECT(SG_EINVAL, sg_node_get_parents(s, a, l, 4, NULL));
	EXPECT(SG_ESTALE, sg_node_get_children(s, SG_NULL_NODE, l, 4, &cnt));
	EXPECT(SG_ESTALE, sg_node_get_parents(s, SG_NULL_NODE, l, 4, &cnt));
	EXPECT(SG_EINVAL, sg_node_get_children(NULL, a, l, 4, &cnt));
	check_graph(s, all, 3);
	{
		DIGEST_BEGIN(s, all, 3, NULL, 0);
		EXPECT(SG_EEXIST, sg_node_add_child(s, a, b));
		DIGEST_SAME(s, all, 3, NULL, 0);
		EXPECT(SG_ENOENT, sg_node_remove_child(s, b, a));
		EXPECT(SG_ENOENT, sg_node_remove_child(s, b, c));
		DIGEST_SAME(s, all, 3, NULL, 0);
		EXPECT(SG_ESTALE, sg_node_add_child(s, a, SG_NULL_NODE));
		EXPECT(SG_ESTALE, sg_node_add_child(s, SG_NULL_NODE, a));
		EXPECT(SG_ESTALE, sg_node_remove_child(s, a, SG_NULL_NODE));
		EXPECT(SG_ESTALE, sg_node_remove_child(s, SG_NULL_NODE, a));
		EXPECT(SG_EINVAL, sg_node_add_child(NULL, a, b));
		EXPECT(SG_EINVAL, sg_node_remove_child(NULL, a, b));
		DIGEST_SAME(s, all, 3, NULL, 0);
		DIGEST_END();
	}
	OK(sg_node_remove_child(s, a, b));
	assert_int_equal(kids(s, a, l), 1);
	assert_true(l[0].id == c.id);
	assert_int_equal(parents(s, b, l), 0);
	/* Re-adding appends. */
	OK(sg_node_add_child(s, a, b));
	assert_int_equal(kids(s, a, l), 2);
	assert_true(l[0].id == c.id && l[1].id == b.id);
	/* DAG: c under both a and b. */
	OK(sg_node_add_child(s, b, c));
	assert_int_equal(parents(s, c, l), 2);
	assert_true(has(l, 2, a) && has(l, 2, b));
	check_graph(s, all, 3);
	OK(sg_node_destroy(s, a));
	OK(sg_node_destroy(s, b));
	OK(sg_node_destroy(s, c));
}

/* Self-child and ancestor-as-child are SG_ECYCLE and change nothing;
 * also when the ancestor is reached through a second parent (DAG). */
static void test_cycles(void **state)
{
	sg_scene *s = *state;
	sg_node n[6];
	int i;
	for (i = 0; i < 6; i++)
		OK(sg_node_create(s, &n[i]));
	/* 0 -> 1 -> 2 -> 3, 0 -> 4 -> 3, 5 -> 2 */
	OK(sg_node_add_child(s, n[0], n[1]));
	OK(sg_node_add_child(s, n[1], n[2]));
	OK(sg_node_add_child(s, n[2], n[3]));
	OK(sg_node_add_child(s, n[0], n[4]));
	OK(sg_node_add_child(s, n[4], n[3]));
	OK(sg_node_add_child(s, n[5], n[2]));
	{
		DIGEST_BEGIN(s, n, 6, NULL, 0);
		for (i = 0; i < 6; i++) {
			EXPECT(SG_ECYCLE, sg_node_add_child(s, n[i], n[i]));
			assert_non_null(strstr(sg_errmsg(), "own child"));
		}
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[1], n[0]));
		assert_non_null(strstr(sg_errmsg(), "ancestor"));
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[3], n[0]));
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[3], n[5]));
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[3], n[4]));
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[2], n[1]));
		EXPECT(SG_ECYCLE, sg_node_merge(s, n[3], n[0])); /* detached root, but above */
		EXPECT(SG_ECYCLE, sg_node_merge(s, n[3], n[3]));
		/* Inside a transaction, against its own uncommitted edges. */
		OK(sg_txn_begin(s));
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[3], n[5]));
		OK(sg_node_remove_child(s, n[5], n[2]));
		OK(sg_node_add_child(s, n[3], n[5])); /* legal now */
		EXPECT(SG_ECYCLE, sg_node_add_child(s, n[5], n[0]));
		OK(sg_txn_abort(s));
		DIGEST_SAME(s, n, 6, NULL, 0);
		DIGEST_END();
	}
	/* Legal: sideways edges in a DAG. */
	OK(sg_node_add_child(s, n[1], n[4]));
	OK(sg_node_add_child(s, n[5], n[3]));
	check_graph(s, n, 6);
	for (i = 0; i < 6; i++)
		OK(sg_node_destroy(s, n[i]));
}

static void test_prims(void **state)
{
	sg_scene *s = *state;
	sg_node a, b, all[2];
	sg_prim p, q, pl[8], allp[2];
	size_t c;
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_prim_create(s, SG_TRIANGLES, &p));
	OK(sg_prim_create(s, SG_LINES, &q));
	all[0] = a, all[1] = b, allp[0] = p, allp[1] = q;
	OK(sg_node_add_prim(s, a, p));
	OK(sg_node_add_prim(s, a, q));
	OK(sg_node_add_prim(s, b, p)); /* shared */
	OK(sg_node_get_prims(s, a, pl, 8, &c));
	assert_int_equal(c, 2);
	assert_true(pl[0].id == p.id && pl[1].id == q.id);
	EXPECT(SG_EINVAL, sg_node_get_prims(s, a, NULL, 2, &c));
	EXPECT(SG_EINVAL, sg_node_get_prims(s, a, pl, 2, NULL));
	EXPECT(SG_ESTALE, sg_node_get_prims(s, SG_NULL_NODE, pl, 2, &c));
	{
		DIGEST_BEGIN(s, all, 2, allp, 2);
		EXPECT(SG_EEXIST, sg_node_add_prim(s, a, p));
		EXPECT(SG_ENOENT, sg_node_remove_prim(s, b, q));
		EXPECT(SG_ESTALE, sg_node_add_prim(s, a, SG_NULL_PRIM));
		EXPECT(SG_ESTALE, sg_node_add_prim(s, SG_NULL_NODE, p));
		EXPECT(SG_ESTALE, sg_node_remove_prim(s, a, SG_NULL_PRIM));
		EXPECT(SG_ESTALE, sg_node_remove_prim(s, SG_NULL_NODE, p));
		EXPECT(SG_EINVAL, sg_node_add_prim(NULL, a, p));
		EXPECT(SG_EINVAL, sg_node_remove_prim(NULL, a, p));
		DIGEST_SAME(s, all, 2, allp, 2);
		DIGEST_END();
	}
	OK(sg_node_remove_prim(s, a, p));
	OK(sg_node_get_prims(s, a, pl, 8, &c));
	assert_int_equal(c, 1);
	assert_true(pl[0].id == q.id);
	/* Destroying a prim detaches it from every node. */
	OK(sg_prim_destroy(s, p));
	OK(sg_node_get_prims(s, b, pl, 8, &c));
	assert_int_equal(c, 0);
	/* Destroying a node leaves its prims alive. */
	OK(sg_node_destroy(s, a));
	{
		sg_prim_type t;
		OK(sg_prim_get_type(s, q, &t));
		assert_int_equal(t, SG_LINES);
		OK(sg_node_add_prim(s, b, q));
	}
	OK(sg_node_destroy(s, b));
	OK(sg_prim_destroy(s, q));
}

/* Destroy detaches from parents, children and primitives, in one commit. */
static void test_destroy_detaches(void **state)
{
	sg_scene *s = *state;
	sg_node p1, p2, n, c1, c2, l[16], rest[4];
	sg_prim pr;
	size_t cnt;
	OK(sg_node_create(s, &p1));
	OK(sg_node_create(s, &p2));
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &c1));
	OK(sg_node_create(s, &c2));
	OK(sg_prim_create(s, SG_POINTS, &pr));
	OK(sg_node_add_child(s, p1, n));
	OK(sg_node_add_child(s, p2, n));
	OK(sg_node_add_child(s, n, c1));
	OK(sg_node_add_child(s, n, c2));
	OK(sg_node_add_child(s, p1, c2));
	OK(sg_node_add_prim(s, n, pr));
	OK(sg_node_add_prim(s, p2, pr));
	OK(sg_node_destroy(s, n));
	assert_int_equal(kids(s, p1, l), 1);
	assert_true(l[0].id == c2.id);
	assert_int_equal(kids(s, p2, l), 0);
	assert_int_equal(parents(s, c1, l), 0);
	assert_int_equal(parents(s, c2, l), 1);
	assert_true(l[0].id == p1.id);
	{
		sg_prim pl[4];
		OK(sg_node_get_prims(s, p2, pl, 4, &cnt));
		assert_int_equal(cnt, 1);
	}
	rest[0] = p1, rest[1] = p2, rest[2] = c1, rest[3] = c2;
	check_graph(s, rest, 4);
	/* A destroyed node's prim can be destroyed independently. */
	OK(sg_prim_destroy(s, pr));
	OK(sg_node_destroy(s, p1));
	OK(sg_node_destroy(s, p2));
	OK(sg_node_destroy(s, c1));
	OK(sg_node_destroy(s, c2));
}

/* Merge (paper 4.4): a detached subgraph appears under its parent in one
 * commit; a subgraph with a parent is SG_EINVAL and changes nothing. */
static void test_merge(void **state)
{
	sg_scene *s = *state;
	sg_node root, sub, a, b, other, l[16], all[5];
	sg_prim p;
	sg_bounds bb;
	float pos[6] = {0, 0, 0, 1, 2, 3};
	sg_scene_stats st0, st1;
	OK(sg_node_create(s, &root));
	/* The loader's subgraph, built detached. */
	OK(sg_node_create(s, &sub));
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_prim_create(s, SG_LINES, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_COPY, NULL, NULL));
	OK(sg_node_add_child(s, sub, a));
	OK(sg_node_add_child(s, a, b));
	OK(sg_node_add_prim(s, b, p));
	OK(sg_node_get_bounds(s, root, &bb));
	assert_true(bb.empty);
	OK(sg_scene_stats_get(s, &st0));
	OK(sg_node_merge(s, root, sub));
	OK(sg_scene_stats_get(s, &st1));
	assert_int_equal(st1.commits, st0.commits + 1);
	assert_int_equal(kids(s, root, l), 1);
	assert_true(l[0].id == sub.id);
	OK(sg_node_get_bounds(s, root, &bb));
	assert_false(bb.empty);
	assert_true(bb.max[0] == 1 && bb.max[1] == 2 && bb.max[2] == 3);
	all[0] = root, all[1] = sub, all[2] = a, all[3] = b;
	OK(sg_node_create(s, &other));
	all[4] = other;
	check_graph(s, all, 5);
	{
		DIGEST_BEGIN(s, all, 5, &p, 1);
		EXPECT(SG_EINVAL, sg_node_merge(s, other, a)); /* a has a parent */
		assert_non_null(strstr(sg_errmsg(), "detached"));
		EXPECT(SG_EINVAL, sg_node_merge(s, other, sub));
		EXPECT(SG_EINVAL, sg_node_merge(s, root, sub)); /* not detached, also already there */
		EXPECT(SG_ECYCLE, sg_node_merge(s, sub, root)); /* root is above sub */
		EXPECT(SG_ESTALE, sg_node_merge(s, SG_NULL_NODE, other));
		EXPECT(SG_ESTALE, sg_node_merge(s, root, SG_NULL_NODE));
		EXPECT(SG_EINVAL, sg_node_merge(NULL, root, other));
		DIGEST_SAME(s, all, 5, &p, 1);
		DIGEST_END();
	}
	OK(sg_node_merge(s, b, other)); /* detached: fine anywhere */
	check_graph(s, all, 5);
	OK(sg_node_destroy(s, root));
	OK(sg_node_destroy(s, sub));
	OK(sg_node_destroy(s, a));
	OK(sg_node_destroy(s, b));
	OK(sg_node_destroy(s, other));
	OK(sg_prim_destroy(s, p));
}

/* --------------------------------------------------------- transforms */
static void quat_mat(const float q[4], float m[16])
{
	float x = q[0], y = q[1], z = q[2], w = q[3];
	memset(m, 0, 16 * sizeof *m);
	m[0] = 1 - 2 * (y * y + z * z);
	m[1] = 2 * (x * y + w * z);
	m[2] = 2 * (x * z - w * y);
	m[4] = 2 * (x * y - w * z);
	m[5] = 1 - 2 * (x * x + z * z);
	m[6] = 2 * (y * z + w * x);
	m[8] = 2 * (x * z + w * y);
	m[9] = 2 * (y * z - w * x);
	m[10] = 1 - 2 * (x * x + y * y);
	m[15] = 1;
}

/* T * R * S * M, computed independently of the library. */
static void expect_local(const float t[3], const float q[4], const float sc[3], const float M[16], float out[16])
{
	float T[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t[0], t[1], t[2], 1};
	float S[16] = {sc[0], 0, 0, 0, 0, sc[1], 0, 0, 0, 0, sc[2], 0, 0, 0, 0, 1};
	float R[16];
	quat_mat(q, R);
	sgt_mat_mul(T, R, out);
	sgt_mat_mul(out, S, out);
	sgt_mat_mul(out, M, out);
}

static void test_transforms(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	float l[16], e[16];
	float t[3] = {1, -2, 3}, sc[3] = {2, 3, 0.5f}, axis[3] = {0, 0, 2};
	float M[16] = {1, 0, 0, 0, 0.5f, 1, 0, 0, 0, 0, 1, 0, 4, 5, 6, 1}; /* shear + translate */
	float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
	float q90z[4] = {0, 0, sinf((float)M_PI / 4), cosf((float)M_PI / 4)};
	float nan3[3] = {0, NAN, 0}, inf3[3] = {INFINITY, 0, 0}, zero3[3] = {0, 0, 0};
	float qzero[4] = {0, 0, 0, 0}, qnan[4] = {0, 0, 0, NAN}, Mnan[16];
	float q[4] = {1, 2, 3, 4}, qn[4];
	float one[3] = {1, 0, 0}, r[3];
	int i;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_translate(s, n, t));
	OK(sg_node_get_local_matrix(s, n, l));
	expect_local(t, (float[4]){0, 0, 0, 1}, (float[3]){1, 1, 1}, id, e);
	assert_true(sgt_mat_close(l, e, 1e-6f));
	/* A translation alone is T bit for bit (bounds.c takes it without the
	 * general products), -0 as +0 as those products' sums give it, the
	 * extremes kept. */
	{
		float tz[3] = {-0.0f, FLT_MAX, -FLT_MIN}, T[16];
		sg_node m;
		OK(sg_node_create(s, &m));
		OK(sg_node_set_translate(s, m, tz));
		OK(sg_node_get_local_matrix(s, m, l));
		memcpy(T, id, sizeof T);
		T[12] = 0.0f;
		T[13] = FLT_MAX;
		T[14] = -FLT_MIN;
		assert_memory_equal(l, T, sizeof T);
		OK(sg_node_destroy(s, m));
	}
	/* Rotation by axis-angle: 90 degrees about z (axis need not be unit). */
	OK(sg_node_set_translate(s, n, zero3));
	OK(sg_node_set_rotate(s, n, (float)M_PI / 2, axis));
	OK(sg_node_get_local_matrix(s, n, l));
	sgt_mat_point(l, one, r);
	assert_true(sgt_close(r[0], 0, 1e-6f) && sgt_close(r[1], 1, 1e-6f) && sgt_close(r[2], 0, 1e-6f));
	/* All four parts together. */
	OK(sg_node_set_translate(s, n, t));
	OK(sg_node_set_scale(s, n, sc));
	OK(sg_node_set_matrix(s, n, M));
	OK(sg_node_get_local_matrix(s, n, l));
	expect_local(t, q90z, sc, M, e);
	assert_true(sgt_mat_close(l, e, 1e-5f));
	/* A quaternion is normalized. */
	OK(sg_node_set_rotate_quat(s, n, q));
	{
		float len = sqrtf(1 + 4 + 9 + 16);
		for (i = 0; i < 4; i++)
			qn[i] = q[i] / len;
	}
	OK(sg_node_get_local_matrix(s, n, l));
	expect_local(t, qn, sc, M, e);
	assert_true(sgt_mat_close(l, e, 1e-5f));
	/* Refusals: NULL, non-finite, zero axis/quaternion; nothing changes. */
	memcpy(Mnan, id, sizeof Mnan);
	Mnan[13] = INFINITY;
	EXPECT(SG_EINVAL, sg_node_set_matrix(s, n, NULL));
	EXPECT(SG_EINVAL, sg_node_set_matrix(s, n, Mnan));
	Mnan[13] = NAN;
	EXPECT(SG_EINVAL, sg_node_set_matrix(s, n, Mnan));
	EXPECT(SG_EINVAL, sg_node_set_translate(s, n, NULL));
	EXPECT(SG_EINVAL, sg_node_set_translate(s, n, nan3));
	EXPECT(SG_EINVAL, sg_node_set_translate(s, n, inf3));
	EXPECT(SG_EINVAL, sg_node_set_scale(s, n, NULL));
	EXPECT(SG_EINVAL, sg_node_set_scale(s, n, nan3));
	EXPECT(SG_EINVAL, sg_node_set_rotate(s, n, 1, NULL));
	EXPECT(SG_EINVAL, sg_node_set_rotate(s, n, 1, zero3));
	EXPECT(SG_EINVAL, sg_node_set_rotate(s, n, NAN, axis));
	EXPECT(SG_EINVAL, sg_node_set_rotate(s, n, INFINITY, axis));
	EXPECT(SG_EINVAL, sg_node_set_rotate(s, n, 1, inf3));
	EXPECT(SG_EINVAL, sg_node_set_rotate_quat(s, n, NULL));
	EXPECT(SG_EINVAL, sg_node_set_rotate_quat(s, n, qzero));
	EXPECT(SG_EINVAL, sg_node_set_rotate_quat(s, n, qnan));
	EXPECT(SG_EINVAL, sg_node_get_local_matrix(s, n, NULL));
	{
		float l2[16];
		OK(sg_node_get_local_matrix(s, n, l2));
		assert_memory_equal(l, l2, sizeof l);
	}
	EXPECT(SG_ESTALE, sg_node_set_matrix(s, SG_NULL_NODE, M));
	EXPECT(SG_ESTALE, sg_node_set_translate(s, SG_NULL_NODE, t));
	EXPECT(SG_ESTALE, sg_node_set_rotate(s, SG_NULL_NODE, 1, axis));
	EXPECT(SG_ESTALE, sg_node_set_rotate_quat(s, SG_NULL_NODE, q));
	EXPECT(SG_ESTALE, sg_node_set_scale(s, SG_NULL_NODE, sc));
	EXPECT(SG_ESTALE, sg_node_get_local_matrix(s, SG_NULL_NODE, l));
	EXPECT(SG_EINVAL, sg_node_set_translate(NULL, n, t));
	EXPECT(SG_EINVAL, sg_node_get_local_matrix(NULL, n, l));
	/* Back to identity. */
	OK(sg_node_set_translate(s, n, zero3));
	OK(sg_node_set_scale(s, n, (float[3]){1, 1, 1}));
	OK(sg_node_set_rotate_quat(s, n, (float[4]){0, 0, 0, 1}));
	OK(sg_node_set_matrix(s, n, id));
	OK(sg_node_get_local_matrix(s, n, l));
	assert_true(sgt_mat_close(l, id, 1e-7f));
	OK(sg_node_destroy(s, n));
}

static void test_mask_kind_user(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	uint32_t m = 0;
	sg_node_kind k;
	uint64_t u;
	float t[3] = {1, 2, 3};
	OK(sg_node_create(s, &n));
	OK(sg_node_set_mask(s, n, SG_PASS_OPAQUE | SG_CHANNEL_LEFT));
	OK(sg_node_get_mask(s, n, &m));
	assert_int_equal(m, SG_PASS_OPAQUE | SG_CHANNEL_LEFT);
	OK(sg_node_set_mask(s, n, 0));
	OK(sg_node_get_mask(s, n, &m));
	assert_int_equal(m, 0);
	EXPECT(SG_EINVAL, sg_node_set_mask(s, n, 1u << 3));
	EXPECT(SG_EINVAL, sg_node_set_mask(s, n, 1u << 31));
	EXPECT(SG_EINVAL, sg_node_get_mask(s, n, NULL));
	OK(sg_node_get_mask(s, n, &m));
	assert_int_equal(m, 0);
	EXPECT(SG_ESTALE, sg_node_set_mask(s, SG_NULL_NODE, 0));
	EXPECT(SG_ESTALE, sg_node_get_mask(s, SG_NULL_NODE, &m));

	OK(sg_node_set_switch(s, n, 2));
	OK(sg_node_get_kind(s, n, &k));
	assert_int_equal(k, SG_NODE_SWITCH);
	OK(sg_node_set_switch(s, n, -1));
	EXPECT(SG_EINVAL, sg_node_set_switch(s, n, -2));
	OK(sg_node_set_group(s, n));
	OK(sg_node_get_kind(s, n, &k));
	assert_int_equal(k, SG_NODE_GROUP);
	OK(sg_node_set_lod(s, n, SG_LOD_DISTANCE, t, 3));
	OK(sg_node_get_kind(s, n, &k));
	assert_int_equal(k, SG_NODE_LOD);
	{
		float dec[3] = {300, 100, 10}, eq[2] = {5, 5}, neg[2] = {-1, 2}, zero[1] = {0}, nan1[2] = {1, NAN};
		float many[SG_LOD_MAX + 1] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
		OK(sg_node_set_lod(s, n, SG_LOD_PIXELS, dec, 3));
		OK(sg_node_set_lod(s, n, SG_LOD_DISTANCE, many, SG_LOD_MAX));
		OK(sg_node_set_switch(s, n, 0));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, dec, 3));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_PIXELS, t, 3));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, eq, 2));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_PIXELS, eq, 2));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, neg, 2));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, zero, 1));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, nan1, 2));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, many, SG_LOD_MAX + 1));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, t, 0));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, SG_LOD_DISTANCE, NULL, 1));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, (sg_lod_mode)2, t, 1));
		EXPECT(SG_EINVAL, sg_node_set_lod(s, n, (sg_lod_mode)-1, t, 1));
		OK(sg_node_get_kind(s, n, &k));
		assert_int_equal(k, SG_NODE_SWITCH); /* unchanged by the refusals */
	}
	EXPECT(SG_EINVAL, sg_node_get_kind(s, n, NULL));
	EXPECT(SG_ESTALE, sg_node_get_kind(s, SG_NULL_NODE, &k));
	EXPECT(SG_ESTALE, sg_node_set_switch(s, SG_NULL_NODE, 0));
	EXPECT(SG_ESTALE, sg_node_set_lod(s, SG_NULL_NODE, SG_LOD_DISTANCE, t, 1));
	EXPECT(SG_ESTALE, sg_node_set_group(s, SG_NULL_NODE));
	EXPECT(SG_EINVAL, sg_node_set_group(NULL, n));

	OK(sg_node_set_user(s, n, UINT64_MAX));
	OK(sg_node_get_user(s, n, &u));
	assert_true(u == UINT64_MAX);
	EXPECT(SG_EINVAL, sg_node_get_user(s, n, NULL));
	EXPECT(SG_ESTALE, sg_node_set_user(s, SG_NULL_NODE, 1));
	EXPECT(SG_ESTALE, sg_node_get_user(s, SG_NULL_NODE, &u));
	EXPECT(SG_EINVAL, sg_node_set_user(NULL, n, 1));
	EXPECT(SG_EINVAL, sg_node_get_user(NULL, n, &u));
	OK(sg_node_destroy(s, n));
}

/* ---------------------------------------------------------------- bounds */
static void expect_box(sg_scene *s, sg_node n, float x0, float y0, float z0, float x1, float y1, float z1)
{
	sg_bounds b;
	OK(sg_node_get_bounds(s, n, &b));
	assert_false(b.empty);
	if (!(sgt_close(b.min[0], x0, 1e-5f) && sgt_close(b.min[1], y0, 1e-5f) && sgt_close(b.min[2], z0, 1e-5f) &&
	      sgt_close(b.max[0], x1, 1e-5f) && sgt_close(b.max[1], y1, 1e-5f) && sgt_close(b.max[2], z1, 1e-5f)))
		fail_msg("bounds [%g %g %g]-[%g %g %g], expected [%g %g %g]-[%g %g %g]", b.min[0], b.min[1], b.min[2],
		         b.max[0], b.max[1], b.max[2], x0, y0, z0, x1, y1, z1);
	/* The sphere encloses the box: centre at its middle, radius half its diagonal. */
	assert_true(sgt_close(b.center[0], (x0 + x1) / 2, 1e-5f));
	assert_true(sgt_close(b.center[1], (y0 + y1) / 2, 1e-5f));
	assert_true(sgt_close(b.center[2], (z0 + z1) / 2, 1e-5f));
	assert_true(sgt_close(b.radius,
	                      0.5f * sqrtf((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0) + (z1 - z0) * (z1 - z0)),
	                      1e-5f));
}

static void expect_empty(sg_scene *s, sg_node n)
{
	sg_bounds b;
	OK(sg_node_get_bounds(s, n, &b));
	assert_true(b.empty);
}

/*
 * root -> a (translated +10x) -> leaf (holds prim P: unit cube corners)
 * root -> b (scaled 2)        -> leaf       (DAG: leaf shared)
 */
static void test_bounds(void **state)
{
	sg_scene *s = *state;
	sg_node root, a, b, leaf, all[4];
	sg_prim p, q;
	float cube[6] = {0, 0, 0, 1, 1, 1};
	float moved[6] = {-1, 0, 0, 1, 1, 1};
	float tx[3] = {10, 0, 0}, two[3] = {2, 2, 2};
	sg_bounds bb;
	OK(sg_node_create(s, &root));
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_node_create(s, &leaf));
	all[0] = root, all[1] = a, all[2] = b, all[3] = leaf;
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_node_add_child(s, root, a));
	OK(sg_node_add_child(s, root, b));
	OK(sg_node_add_child(s, a, leaf));
	OK(sg_node_add_child(s, b, leaf));
	OK(sg_node_add_prim(s, leaf, p));
	/* A prim without positions has no bounds. */
	expect_empty(s, leaf);
	expect_empty(s, root);
	EXPECT(SG_EINVAL, sg_node_get_bounds(s, leaf, NULL));
	EXPECT(SG_ESTALE, sg_node_get_bounds(s, SG_NULL_NODE, &bb));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, cube, 2, SG_COPY, NULL, NULL));
	expect_box(s, leaf, 0, 0, 0, 1, 1, 1);
	expect_box(s, a, 0, 0, 0, 1, 1, 1);
	expect_box(s, root, 0, 0, 0, 1, 1, 1);
	/* The child's transform shapes the parent's bounds, not its own. */
	OK(sg_node_set_translate(s, a, tx));
	expect_box(s, a, 0, 0, 0, 1, 1, 1);
	expect_box(s, root, 0, 0, 0, 11, 1, 1);
	OK(sg_node_set_scale(s, b, two));
	expect_box(s, root, 0, 0, 0, 11, 2, 2);
	/* The prim's data changes: every ancestor through both paths follows. */
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, moved, 2, SG_COPY, NULL, NULL));
	expect_box(s, leaf, -1, 0, 0, 1, 1, 1);
	expect_box(s, b, -1, 0, 0, 1, 1, 1);
	expect_box(s, root, -2, 0, 0, 11, 2, 2);
	{
		float e[3] = {3, 3, 3};
		OK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 1, e, 1));
		expect_box(s, leaf, -1, 0, 0, 3, 3, 3);
		expect_box(s, root, -2, 0, 0, 13, 6, 6);
	}
	check_graph(s, all, 4);
	/* A rotation: the box of the rotated box. */
	OK(sg_node_set_rotate(s, a, (float)M_PI / 2, (float[3]){0, 0, 1}));
	check_graph(s, all, 4);
	OK(sg_node_set_rotate_quat(s, a, (float[4]){0, 0, 0, 1}));
	/* Removing a path. */
	OK(sg_node_remove_child(s, root, b));
	expect_box(s, root, 9, 0, 0, 13, 3, 3);
	/* A second prim on an inner node. */
	OK(sg_prim_create(s, SG_POINTS, &q));
	OK(sg_prim_set_array(s, q, SG_ATTR_POSITION, (float[3]){-5, -5, -5}, 1, SG_COPY, NULL, NULL));
	OK(sg_node_add_prim(s, root, q));
	expect_box(s, root, -5, -5, -5, 13, 3, 3);
	OK(sg_node_remove_prim(s, root, q));
	expect_box(s, root, 9, 0, 0, 13, 3, 3);
	/* Positions removed: bounds empty everywhere above. */
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, NULL, 0, SG_COPY, NULL, NULL));
	expect_empty(s, leaf);
	expect_empty(s, root);
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, cube, 2, SG_COPY, NULL, NULL));
	expect_box(s, root, 10, 0, 0, 11, 1, 1);
	/* Prim destroyed: gone from the bounds. */
	OK(sg_prim_destroy(s, p));
	expect_empty(s, leaf);
	expect_empty(s, root);
	/* Node destroyed: gone from its parents' bounds. */
	OK(sg_node_add_prim(s, leaf, q));
	expect_box(s, root, 5, -5, -5, 5, -5, -5);
	OK(sg_node_add_child(s, root, b));
	check_graph(s, all, 4);
	OK(sg_node_destroy(s, a));
	expect_box(s, root, -10, -10, -10, -10, -10, -10); /* only through b (scale 2) */
	OK(sg_node_destroy(s, leaf));
	expect_empty(s, b);
	expect_empty(s, root);
	/* Inside a transaction: bounds are current at commit, everything at once. */
	OK(sg_node_create(s, &leaf));
	OK(sg_txn_begin(s));
	OK(sg_node_add_child(s, b, leaf));
	OK(sg_node_add_prim(s, leaf, q));
	OK(sg_node_set_translate(s, leaf, (float[3]){5, 5, 5}));
	OK(sg_txn_commit(s));
	expect_box(s, root, 0, 0, 0, 0, 0, 0);
	OK(sg_node_destroy(s, root));
	OK(sg_node_destroy(s, b));
	OK(sg_node_destroy(s, leaf));
	OK(sg_prim_destroy(s, q));
}

/* A deep chain and a wide fan: bounds propagate all the way up. */
static void test_bounds_deep(void **state)
{
	sg_scene *s = *state;
	enum { DEPTH = 200, FAN = 100 };
	sg_node chain[DEPTH], fan[FAN], top;
	sg_prim p;
	int i;
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, (float[3]){0, 0, 0}, 1, SG_COPY, NULL, NULL));
	for (i = 0; i < DEPTH; i++) {
		OK(sg_node_create(s, &chain[i]));
		OK(sg_node_set_translate(s, chain[i], (float[3]){1, 0, 0}));
		if (i)
			OK(sg_node_add_child(s, chain[i - 1], chain[i]));
	}
	OK(sg_node_add_prim(s, chain[DEPTH - 1], p));
	expect_box(s, chain[0], DEPTH - 1, 0, 0, DEPTH - 1, 0, 0);
	OK(sg_node_set_translate(s, chain[DEPTH - 1], (float[3]){2, 0, 0}));
	expect_box(s, chain[0], DEPTH, 0, 0, DEPTH, 0, 0);
	OK(sg_node_create(s, &top));
	for (i = 0; i < FAN; i++) {
		OK(sg_node_create(s, &fan[i]));
		OK(sg_node_set_translate(s, fan[i], (float[3]){0, (float)i, 0}));
		OK(sg_node_add_child(s, top, fan[i]));
		OK(sg_node_add_child(s, fan[i], chain[DEPTH / 2]));
	}
	expect_box(s, top, DEPTH / 2 + 1, 0, 0, DEPTH / 2 + 1, FAN - 1, 0);
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, (float[3]){0, 0, 1}, 1, SG_COPY, NULL, NULL));
	expect_box(s, top, DEPTH / 2 + 1, 0, 1, DEPTH / 2 + 1, FAN - 1, 1);
	expect_box(s, chain[0], DEPTH, 0, 1, DEPTH, 0, 1);
	check_graph(s, &top, 1);
	check_graph(s, chain, 1);
	for (i = 0; i < DEPTH; i++)
		OK(sg_node_destroy(s, chain[i]));
	for (i = 0; i < FAN; i++)
		OK(sg_node_destroy(s, fan[i]));
	OK(sg_node_destroy(s, top));
	OK(sg_prim_destroy(s, p));
}

/* The non-finite rule (bounds.c): finite inputs whose products overflow
 * float saturate at +-FLT_MAX in every derived value; before, a scale of
 * 3e38 under a rotation and FLT_MAX on a matrix diagonal under a scale of
 * 2 made the local matrix and the bounds up to the root inf or NaN. */
static void test_derived_state_stays_finite(void **state)
{
	sg_scene *s = *state;
	float cube[6] = {-1, -1, -1, 1, 1, 1}, m[16] = {0}, lm[16];
	sg_node root, rot, big, mat;
	sg_bounds b;
	sg_prim p;
	int i;
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, cube, 2, SG_COPY, NULL, NULL));
	OK(sg_node_create(s, &root));
	OK(sg_node_create(s, &rot));
	OK(sg_node_create(s, &big));
	OK(sg_node_create(s, &mat));
	OK(sg_node_add_child(s, root, rot));
	OK(sg_node_add_child(s, rot, big));
	OK(sg_node_add_child(s, root, mat));
	OK(sg_node_add_prim(s, big, p));
	OK(sg_node_add_prim(s, mat, p));
	OK(sg_node_set_scale(s, big, (float[3]){3e38f, 3e38f, 1}));
	OK(sg_node_set_rotate(s, big, 0.785398f, (float[3]){0, 0, 1}));
	OK(sg_node_set_scale(s, rot, (float[3]){2, 2, 2}));
	m[0] = m[5] = m[10] = FLT_MAX;
	m[15] = 1;
	OK(sg_node_set_matrix(s, mat, m));
	OK(sg_node_set_scale(s, mat, (float[3]){2, 2, 2}));
	OK(sg_node_get_local_matrix(s, big, lm));
	for (i = 0; i < 16; i++)
		assert_true(isfinite(lm[i]));
	OK(sg_node_get_local_matrix(s, mat, lm));
	for (i = 0; i < 16; i++)
		assert_true(isfinite(lm[i]));
	assert_true(lm[0] == FLT_MAX);
	OK(sg_node_get_bounds(s, root, &b));
	for (i = 0; i < 3; i++) {
		assert_true(isfinite(b.min[i]) && isfinite(b.max[i]));
		assert_true(b.min[i] <= b.max[i]);
	}
	assert_true(b.max[0] == FLT_MAX && b.min[0] == -FLT_MAX);
	OK(sg_node_destroy(s, root));
	OK(sg_node_destroy(s, rot));
	OK(sg_node_destroy(s, big));
	OK(sg_node_destroy(s, mat));
	OK(sg_prim_destroy(s, p));
}

/* The out-of-line block (internal.h, sgi_node_ext): a node gets one on its
 * first rare setter; its translation, kept in the local matrix until then,
 * must move in, and a transaction's private copy must not leak into the
 * published version when it aborts. */
static void test_ext_block(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	float l[16], e[16], t[3] = {3, -1, 7}, sc[3] = {2, 4, 8};
	float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
	char name[SG_NAME_MAX];
	uint64_t user = 1;
	sg_props p, out;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_translate(s, n, t)); /* no block yet */
	OK(sg_node_set_scale(s, n, sc));    /* the block, with t moved in */
	OK(sg_node_get_local_matrix(s, n, l));
	expect_local(t, (float[4]){0, 0, 0, 1}, sc, id, e);
	assert_true(sgt_mat_close(l, e, 1e-6f));
	OK(sg_node_set_name(s, n, "kept"));
	OK(sg_node_set_user(s, n, 5));
	/* Edits in a transaction write a private copy of the shared block. */
	OK(sg_txn_begin(s));
	OK(sg_node_set_name(s, n, "dropped"));
	OK(sg_node_set_scale(s, n, (float[3]){1, 1, 1}));
	OK(sg_node_set_user(s, n, 9));
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, "dropped");
	OK(sg_txn_abort(s));
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, "kept");
	OK(sg_node_get_user(s, n, &user));
	assert_int_equal(user, 5);
	OK(sg_node_get_local_matrix(s, n, l));
	assert_true(sgt_mat_close(l, e, 1e-6f));
	/* Translation with a block lands in the block. */
	OK(sg_node_set_translate(s, n, (float[3]){0, 0, 0}));
	OK(sg_node_get_local_matrix(s, n, l));
	expect_local((float[3]){0, 0, 0}, (float[4]){0, 0, 0, 1}, sc, id, e);
	assert_true(sgt_mat_close(l, e, 1e-6f));
	{
		/* A block made by a setter that leaves the matrix alone (a
		 * name) takes the translation in as the local matrix, which
		 * the version no longer holds (internal.h). */
		sg_node g, k;
		sg_prim pr;
		sg_bounds b;
		const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
		OK(sg_node_create(s, &g));
		OK(sg_node_create(s, &k));
		OK(sg_prim_create(s, SG_TRIANGLES, &pr));
		OK(sg_prim_set_array(s, pr, SG_ATTR_POSITION, tri, 3, SG_COPY, NULL, NULL));
		OK(sg_node_add_prim(s, k, pr));
		OK(sg_node_set_translate(s, k, t));
		OK(sg_node_set_name(s, k, "named"));
		OK(sg_node_add_child(s, g, k));
		OK(sg_node_get_local_matrix(s, k, l));
		expect_local(t, (float[4]){0, 0, 0, 1}, (float[3]){1, 1, 1}, id, e);
		assert_memory_equal(l, e, sizeof l);
		OK(sg_node_get_bounds(s, g, &b));
		assert_true(b.min[0] == 3 && b.max[0] == 4 && b.min[1] == -1 && b.max[1] == 0 && b.max[2] == 7);
		OK(sg_node_destroy(s, g));
		OK(sg_node_destroy(s, k));
		OK(sg_prim_destroy(s, pr));
	}
	/* Props live packed: the fields set come back, the others read 0. */
	memset(&p, 0, sizeof p);
	p.set = SG_PROP_EMISSION | SG_PROP_POINT_SIZE;
	p.emission[2] = 0.75f;
	p.point_size = 3;
	p.diffuse[0] = 0.5f; /* not set: not kept */
	OK(sg_node_set_props(s, n, &p));
	OK(sg_node_get_props(s, n, &out));
	p.diffuse[0] = 0;
	assert_memory_equal(&out, &p, sizeof p);
	OK(sg_node_destroy(s, n));
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, sgt_setup_scene, sgt_teardown_scene)
	const struct CMUnitTest tests[] = {
		T(test_create_destroy), T(test_names),       T(test_children),   T(test_cycles),
		T(test_prims),          T(test_destroy_detaches), T(test_merge), T(test_transforms),
		T(test_mask_kind_user), T(test_bounds),      T(test_bounds_deep), T(test_derived_state_stays_finite),
		T(test_ext_block),
	};
	return cmocka_run_group_tests_name("node", tests, NULL, NULL);
}
