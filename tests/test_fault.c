/*
 * test_fault.c — allocation-failure injection (SQLite's method; fault.h).
 *
 * A representative sequence of calls (creations with pool growth, arrays
 * copied and borrowed, topology, parameters, a transaction of several
 * edits, a merge, destruction) runs with the N-th allocation failing, for
 * N = 0, 1, 2, ... until a run sees no failure.  After every call:
 *
 *   - it returned SG_OK or SG_ENOMEM, and SG_ENOMEM exactly when the
 *     injected failure happened inside it (no failure swallowed);
 *   - a call that failed changed nothing: a digest of everything the
 *     getters report is the same before and after (inside the transaction
 *     too; for a failed commit, the same as before sg_txn_begin).
 *
 * A model of the expected graph follows the calls that succeeded; after the
 * run the graph must equal it exactly, its links must agree and its bounds
 * hold.  Then everything is destroyed, and after sg_scene_quiesce the scene
 * must hold no objects and no versions, and every borrowed array's free
 * function must have run exactly once.  The ASan build's leak checker then
 * proves nothing else was left behind.
 */
#include "sgt.h"
#include "fault.h"

#define NN 8
#define NP 2

struct model {
	int child[NN][NN];   /* child[i][j]: node j is a child of node i */
	int holds[NN][NP];   /* node i holds prim k */
	int alive_n[NN], alive_p[NP], alive_t;
	int has_pos0;        /* prim 0 has positions (edit_array needs them) */
};

struct ctx {
	sg_scene *s;
	sg_node n[NN];
	sg_prim p[NP];
	sg_texture t;
	struct model m;
	long hits_before;
	struct sgt_buf before, after;
	int enomem; /* calls that answered SG_ENOMEM in this run */
	int in_txn;
	const char *failed_call;
};

static struct sgt_freecount free_pos, free_tex, free_tex2;
static float borrowed_pos[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
static uint32_t borrowed_tex[4], borrowed_tex2[16];

static void digest(struct ctx *c, struct sgt_buf *b)
{
	sgt_digest(c->s, c->n, NN, c->p, NP, &c->t, 1, b);
}

static void pre(struct ctx *c)
{
	c->hits_before = sgi_fault_hits();
	digest(c, &c->before);
}

static int post(struct ctx *c, int st, const char *call, int line)
{
	long hits = sgi_fault_hits() - c->hits_before;
	if (st != SG_OK && st != SG_ENOMEM)
		fail_msg("line %d: %s returned %s: %s", line, call, sgt_name(st), sg_errmsg());
	if (st == SG_ENOMEM && hits != 1)
		fail_msg("line %d: %s returned SG_ENOMEM without an injected failure", line, call);
	if (st == SG_OK && hits != 0)
		fail_msg("line %d: %s swallowed an allocation failure and answered SG_OK", line, call);
	if (st == SG_ENOMEM) {
		digest(c, &c->after);
		if (!sgt_buf_eq(&c->before, &c->after))
			fail_msg("line %d: %s failed with SG_ENOMEM but changed the graph", line, call);
		c->enomem++;
		c->failed_call = call;
	}
	return st;
}

/* Runs one call with the checks above; evaluates to 1 if it succeeded. */
#define DO(call) (pre(c), post(c, (call), #call, __LINE__) == SG_OK)

static int nlive(struct ctx *c, int i) { return c->m.alive_n[i]; }
static int plive(struct ctx *c, int k) { return c->m.alive_p[k]; }

static void add_child(struct ctx *c, int a, int b)
{
	if (nlive(c, a) && nlive(c, b) && !c->m.child[a][b] && DO(sg_node_add_child(c->s, c->n[a], c->n[b])))
		c->m.child[a][b] = 1;
}

static void remove_child(struct ctx *c, int a, int b)
{
	if (nlive(c, a) && nlive(c, b) && c->m.child[a][b] && DO(sg_node_remove_child(c->s, c->n[a], c->n[b])))
		c->m.child[a][b] = 0;
}

static void add_prim(struct ctx *c, int a, int k)
{
	if (nlive(c, a) && plive(c, k) && !c->m.holds[a][k] && DO(sg_node_add_prim(c->s, c->n[a], c->p[k])))
		c->m.holds[a][k] = 1;
}

static void create_node(struct ctx *c, int i)
{
	if (DO(sg_node_create(c->s, &c->n[i])))
		c->m.alive_n[i] = 1;
}

static void destroy_node(struct ctx *c, int i)
{
	int j;
	if (!nlive(c, i) || !DO(sg_node_destroy(c->s, c->n[i])))
		return;
	c->m.alive_n[i] = 0;
	for (j = 0; j < NN; j++)
		c->m.child[i][j] = c->m.child[j][i] = 0;
	for (j = 0; j < NP; j++)
		c->m.holds[i][j] = 0;
}

static void destroy_prim(struct ctx *c, int k)
{
	int j;
	if (!plive(c, k) || !DO(sg_prim_destroy(c->s, c->p[k])))
		return;
	c->m.alive_p[k] = 0;
	for (j = 0; j < NN; j++)
		c->m.holds[j][k] = 0;
}

static void sequence(struct ctx *c)
{
	static const float quad[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
	static const float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
	static const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
	static const float t1[3] = {1, 2, 3}, t2[3] = {-4, 0, 0}, sc[3] = {2, 2, 2};
	sg_camera3d cam;
	sg_props props;
	sg_light light;
	int i;
	memset(&cam, 0, sizeof cam);
	cam.eye[2] = 5;
	cam.up[1] = 1;
	cam.fovy_deg = 45;
	cam.znear = 0.1f;
	cam.zfar = 50;
	memset(&props, 0, sizeof props);
	/* Past the small version's packing (internal.h): the call moves the
	 * writable version to a full block, one more allocation to fail. */
	props.set = SG_PROP_DIFFUSE | SG_PROP_SPECULAR | SG_PROP_SHININESS | SG_PROP_OPACITY;
	props.shininess = 8;
	props.opacity = 0.5f;
	memset(&light, 0, sizeof light);
	light.type = SG_LIGHT_DIRECTIONAL;
	light.direction[2] = 1;

	for (i = 0; i < 5; i++)
		create_node(c, i);
	for (i = 0; i < NP; i++)
		if (DO(sg_prim_create(c->s, i ? SG_INDEXED_TRIANGLES : SG_QUADS, &c->p[i])))
			c->m.alive_p[i] = 1;
	if (DO(sg_texture_create(c->s, 2, 2, borrowed_tex, SG_BORROW, sgt_count_free, &free_tex, &c->t)))
		c->m.alive_t = 1;
	else
		c->t = SG_NULL_TEXTURE;
	if (plive(c, 0)) {
		if (DO(sg_prim_set_array(c->s, c->p[0], SG_ATTR_POSITION, quad, 4, SG_COPY, NULL, NULL)))
			c->m.has_pos0 = 1;
		DO(sg_prim_set_array(c->s, c->p[0], SG_ATTR_NORMAL, nrm, 4, SG_COPY, NULL, NULL));
		if (c->m.alive_t)
			DO(sg_prim_set_texture(c->s, c->p[0], c->t));
	}
	/* Borrowed: its free function runs once whatever happens to the call. */
	if (plive(c, 1)) {
		DO(sg_prim_set_array(c->s, c->p[1], SG_ATTR_POSITION, borrowed_pos, 4, SG_BORROW, sgt_count_free,
		                     &free_pos));
		DO(sg_prim_set_array(c->s, c->p[1], SG_ATTR_INDEX, idx, 6, SG_COPY, NULL, NULL));
	} else
		free_pos.calls++; /* never offered: count it as freed */
	add_child(c, 0, 1);
	add_child(c, 1, 2);
	add_child(c, 0, 3);
	add_child(c, 3, 2); /* DAG */
	add_child(c, 2, 4);
	add_prim(c, 2, 0);
	add_prim(c, 1, 1);
	add_prim(c, 4, 0);
	if (nlive(c, 1)) {
		DO(sg_node_set_name(c->s, c->n[1], "one"));
		DO(sg_node_set_translate(c->s, c->n[1], t1));
		DO(sg_node_set_camera3d(c->s, c->n[1], &cam));
		DO(sg_node_set_props(c->s, c->n[1], &props));
		DO(sg_node_set_light(c->s, c->n[1], 0, &light));
	}
	if (nlive(c, 2))
		DO(sg_node_set_scale(c->s, c->n[2], sc));

	/* A transaction of several edits: all of them or, if the commit
	 * fails, none. */
	{
		struct model saved = c->m;
		struct sgt_buf before_txn = {0};
		digest(c, &before_txn);
		if (DO(sg_txn_begin(c->s))) {
			sg_node fresh = SG_NULL_NODE;
			int st;
			c->in_txn = 1;
			if (nlive(c, 0))
				DO(sg_node_set_user(c->s, c->n[0], 42));
			if (nlive(c, 1))
				DO(sg_node_set_translate(c->s, c->n[1], t2));
			create_node(c, 5);
			add_child(c, 2, 5);
			add_prim(c, 5, 1);
			if (plive(c, 0) && c->m.has_pos0)
				DO(sg_prim_edit_array(c->s, c->p[0], SG_ATTR_POSITION, 1, quad, 1));
			remove_child(c, 0, 3);
			if (nlive(c, 4))
				DO(sg_node_set_rotate(c->s, c->n[4], 0.5f, t1));
			fresh = c->n[5];
			/* The commit is checked by hand: on failure nothing of the
			 * transaction may be visible, not just "nothing changed by
			 * the commit call". */
			c->hits_before = sgi_fault_hits();
			st = sg_txn_commit(c->s);
			c->in_txn = 0;
			if (st != SG_OK && st != SG_ENOMEM)
				fail_msg("sg_txn_commit returned %s: %s", sgt_name(st), sg_errmsg());
			if ((st == SG_ENOMEM) != (sgi_fault_hits() - c->hits_before == 1))
				fail_msg("sg_txn_commit: SG_ENOMEM and the injected failure disagree");
			assert_false(sg_txn_active(c->s));
			if (st == SG_ENOMEM) {
				uint64_t v;
				c->enomem++;
				c->failed_call = "sg_txn_commit";
				c->m = saved;
				if (fresh.id)
					EXPECT(SG_ESTALE, sg_node_get_user(c->s, fresh, &v));
				c->n[5] = SG_NULL_NODE;
				digest(c, &c->after);
				if (!sgt_buf_eq(&before_txn, &c->after))
					fail_msg("sg_txn_commit failed with SG_ENOMEM but left changes visible");
			}
		}
		free(before_txn.p);
	}

	/* A loader's detached subgraph, merged in one call. */
	create_node(c, 6);
	create_node(c, 7);
	add_child(c, 6, 7);
	add_prim(c, 7, 0);
	if (nlive(c, 0) && nlive(c, 6) && DO(sg_node_merge(c->s, c->n[0], c->n[6])))
		c->m.child[0][6] = 1;

	/* Texture changes, borrowed texels. */
	if (c->m.alive_t) {
		DO(sg_texture_set_image(c->s, c->t, 4, 4, borrowed_tex2, SG_BORROW, sgt_count_free, &free_tex2));
		DO(sg_texture_set_params(c->s, c->t,
		                         &(sg_texture_params){SG_FILTER_NEAREST, SG_FILTER_LINEAR, SG_WRAP_CLAMP,
		                                              SG_WRAP_REPEAT, 1}));
	} else
		free_tex2.calls++;
	if (nlive(c, 3)) {
		DO(sg_node_set_lod(c->s, c->n[3], SG_LOD_DISTANCE, (float[2]){1, 2}, 2));
		DO(sg_node_set_clip_plane(c->s, c->n[3], 1, (float[4]){0, 1, 0, 0}));
		/* A lock, and its unlock retried if that one failed (the
		 * failure is one-shot): the holder cannot destroy the node. */
		if (DO(sg_node_lock(c->s, c->n[3])) && !DO(sg_node_unlock(c->s, c->n[3])))
			DO(sg_node_unlock(c->s, c->n[3]));
	}

	/* Destruction with detaching. */
	destroy_prim(c, 1);
	destroy_node(c, 3);
	destroy_node(c, 1);
}

/* The graph equals the model, exactly. */
static void check_model(struct ctx *c)
{
	int i, j, k;
	char why[256];
	sg_node roots[NN];
	size_t nr = 0;
	sg_scene_stats st;
	uint64_t nodes = 0, prims = 0;
	for (i = 0; i < NN; i++) {
		sg_node l[16];
		sg_prim pl[16];
		size_t cnt;
		uint64_t v;
		if (!nlive(c, i)) {
			if (c->n[i].id)
				EXPECT(SG_ESTALE, sg_node_get_user(c->s, c->n[i], &v));
			continue;
		}
		nodes++;
		roots[nr++] = c->n[i];
		OK(sg_node_get_children(c->s, c->n[i], l, 16, &cnt));
		for (j = 0, k = 0; j < NN; j++)
			k += c->m.child[i][j];
		assert_int_equal(cnt, k);
		for (j = 0; j < NN; j++)
			if (c->m.child[i][j]) {
				size_t q;
				int found = 0;
				for (q = 0; q < cnt; q++)
					found |= l[q].id == c->n[j].id;
				assert_true(found);
			}
		OK(sg_node_get_prims(c->s, c->n[i], pl, 16, &cnt));
		for (j = 0, k = 0; j < NP; j++)
			k += c->m.holds[i][j];
		assert_int_equal(cnt, k);
	}
	for (k = 0; k < NP; k++)
		prims += plive(c, k);
	if (!sgt_check_graph(c->s, roots, nr, 0, why, sizeof why, NULL))
		fail_msg("after failure in %s: %s", c->failed_call ? c->failed_call : "(none)", why);
	OK(sg_scene_stats_get(c->s, &st));
	assert_int_equal(st.nodes, nodes);
	assert_int_equal(st.prims, prims);
	assert_int_equal(st.textures, (uint64_t)c->m.alive_t);
}

static void cleanup(struct ctx *c)
{
	int i;
	sg_scene_stats st;
	for (i = 0; i < NN; i++)
		if (nlive(c, i))
			OK(sg_node_destroy(c->s, c->n[i]));
	for (i = 0; i < NP; i++)
		if (plive(c, i))
			OK(sg_prim_destroy(c->s, c->p[i]));
	if (c->m.alive_t)
		OK(sg_texture_destroy(c->s, c->t));
	OK(sg_scene_quiesce(c->s));
	OK(sg_scene_stats_get(c->s, &st));
	assert_int_equal(st.nodes, 0);
	assert_int_equal(st.prims, 0);
	assert_int_equal(st.textures, 0);
	assert_int_equal(st.versions_live, 0);
	assert_int_equal(st.retired_pending, 0);
}

static void test_fail_every_allocation(void **state)
{
	long n;
	int runs_with_failure = 0;
	(void)state;
	for (n = 0;; n++) {
		struct ctx c;
		sg_scene_config cfg;
		long hits;
		memset(&c, 0, sizeof c);
		free_pos = free_tex = free_tex2 = (struct sgt_freecount){0};
		free_pos.expect = borrowed_pos;
		free_tex.expect = borrowed_tex;
		free_tex2.expect = borrowed_tex2;
		/* Pools that start empty and grow one block at a time, so that
		 * growth is among the allocations that fail. */
		sg_scene_config_default(&cfg);
		cfg.nodes = (sg_pool_config){.initial = 0, .block = 4, .max = 64, .grow = 1};
		cfg.prims = (sg_pool_config){.initial = 0, .block = 1, .max = 8, .grow = 1};
		cfg.textures = (sg_pool_config){.initial = 0, .block = 1, .max = 8, .grow = 1};
		OK(sg_scene_create(&cfg, &c.s));
		sgi_fault_fail_after(n);
		sequence(&c);
		hits = sgi_fault_hits();
		sgi_fault_fail_after(-1);
		assert_true(hits <= 1);
		assert_int_equal(c.enomem, hits);
		check_model(&c);
		cleanup(&c);
		assert_int_equal(free_pos.calls, 1);
		assert_int_equal(free_tex.calls, 1);
		assert_int_equal(free_tex2.calls, 1);
		assert_int_equal(free_pos.wrong + free_tex.wrong + free_tex2.wrong, 0);
		OK(sg_scene_destroy(c.s));
		free(c.before.p);
		free(c.after.p);
		if (!hits)
			break;
		runs_with_failure++;
	}
	print_message("%d runs, each with one allocation failing; the sequence makes %ld allocations\n",
	              runs_with_failure, n);
	/* The sequence is worth its name only if it allocates a good deal. */
	assert_true(runs_with_failure > 100);
}

/* Scene creation itself under allocation failure: SG_ENOMEM, nothing left. */
static void test_scene_create_fails(void **state)
{
	long n;
	(void)state;
	for (n = 0;; n++) {
		sg_scene *s = NULL;
		sg_status st;
		long hits;
		sgi_fault_fail_after(n);
		st = sg_scene_create(NULL, &s);
		hits = sgi_fault_hits();
		sgi_fault_fail_after(-1);
		if (hits) {
			EXPECT(SG_ENOMEM, st);
			assert_null(s);
			continue;
		}
		OK(st);
		OK(sg_scene_destroy(s));
		break;
	}
	assert_true(n >= 2);
}

/* A failure inside a transaction's call leaves the transaction open and
 * usable; committing it publishes the calls that succeeded. */
static void test_failure_inside_txn(void **state)
{
	sg_scene *s = sgt_scene_new();
	sg_node a, b;
	uint64_t v;
	long n;
	(void)state;
	OK(sg_node_create(s, &a));
	for (n = 0;; n++) {
		sg_status st;
		long hits;
		OK(sg_txn_begin(s));
		OK(sg_node_set_user(s, a, 1));
		sgi_fault_fail_after(n);
		st = sg_node_create(s, &b);
		hits = sgi_fault_hits();
		sgi_fault_fail_after(-1);
		assert_true(sg_txn_active(s));
		OK(sg_node_set_name(s, a, "after"));
		OK(sg_txn_commit(s));
		OK(sg_node_get_user(s, a, &v));
		assert_int_equal(v, 1);
		OK(sg_node_set_user(s, a, 0));
		if (!hits) {
			OK(st);
			OK(sg_node_destroy(s, b));
			break;
		}
		EXPECT(SG_ENOMEM, st);
	}
	OK(sg_node_destroy(s, a));
	sgt_scene_empty_and_free(s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fail_every_allocation),
		cmocka_unit_test(test_scene_create_fails),
		cmocka_unit_test(test_failure_inside_txn),
	};
	return cmocka_run_group_tests_name("fault", tests, NULL, NULL);
}
