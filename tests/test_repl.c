/*
 * test_repl.c — change sets without MPI: a writer's scene hands its change
 * sets to a list, a second scene of the same process applies them, and the
 * two must be equal after every step (digest, seq, what the getters say
 * through the writer's own handles).  Malformed change sets must be
 * refused and change nothing.  This is the core half of the MPI module;
 * tests/mpi/ runs the other half between processes.
 */
#include "sgt.h"

#include "props_intern.h"
#include "repl.h"

struct log { unsigned char **buf; size_t *len; size_t n, cap; long turns, busy; };

static sg_status acquire(void *arg)
{
	((struct log *)arg)->turns++;
	return SG_OK;
}

static void release(void *arg, struct sgi_cs *cs)
{
	struct log *l = arg;
	if (!cs->len)
		return;
	if (l->n == l->cap) {
		l->cap = l->cap ? 2 * l->cap : 64;
		l->buf = realloc(l->buf, l->cap * sizeof *l->buf);
		l->len = realloc(l->len, l->cap * sizeof *l->len);
	}
	l->buf[l->n] = cs->buf; /* taken over */
	l->len[l->n++] = cs->len;
	cs->buf = NULL;
}

static const struct sgi_repl_ops ops = {acquire, release};

struct pair { sg_scene *a, *b; struct log log; };

static void pair_open(struct pair *p)
{
	memset(p, 0, sizeof *p);
	OK(sg_scene_create(NULL, &p->a));
	OK(sg_scene_create(NULL, &p->b));
	OK(sgi_repl_attach(p->a, &ops, &p->log, 77));
	OK(sgi_repl_attach(p->b, &ops, &p->log, 77));
}

/* Applies everything logged to b; a slot still with b's reclaimer answers
 * SG_EBUSY, and a quiesce (one grace period) frees it. */
static void pair_sync(struct pair *p)
{
	size_t i;
	for (i = 0; i < p->log.n; i++) {
		uint64_t seq;
		sg_status st;
		int tries = 0;
		while ((st = sgi_repl_apply(p->b, p->log.buf[i], p->log.len[i], &seq)) == SG_EBUSY && tries++ < 100) {
			p->log.busy++;
			OK(sg_scene_quiesce(p->b));
		}
		OK(st);
		free(p->log.buf[i]);
	}
	p->log.n = 0;
	{
		sg_scene_stats sa, sb;
		OK(sg_scene_stats_get(p->a, &sa));
		OK(sg_scene_stats_get(p->b, &sb));
		assert_int_equal(sa.seq, sb.seq);
	}
	if (sgi_repl_digest(p->a) != sgi_repl_digest(p->b))
		fail_msg("replicas differ at seq %llu", (unsigned long long)sg_read_seq(p->a));
}

static void pair_close(struct pair *p)
{
	size_t i;
	for (i = 0; i < p->log.n; i++)
		free(p->log.buf[i]);
	free(p->log.buf);
	free(p->log.len);
	OK(sg_scene_destroy(p->a));
	OK(sg_scene_destroy(p->b));
}

static const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};

static void test_attach_rules(void **state)
{
	sg_scene *s;
	sg_node n;
	struct log l = {0};
	(void)state;
	OK(sg_scene_create(NULL, &s));
	EXPECT(SG_EINVAL, sgi_repl_attach(s, &ops, &l, 0));
	OK(sg_node_create(s, &n));
	EXPECT(SG_ESTATE, sgi_repl_attach(s, &ops, &l, 5)); /* has objects */
	OK(sg_scene_destroy(s));
}

/* Every kind of writer call, one by one; equal after each. */
static void test_calls_replicate(void **state)
{
	struct pair p;
	sg_node root, a, b, sub;
	sg_prim pr;
	sg_texture tx;
	sg_camera3d cam = {{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, SG_PERSPECTIVE, 45, 0, 0, 0.1f, 100, 0, 0};
	sg_props props = {.set = SG_PROP_DIFFUSE, .diffuse = {1, 0, 0, 1}};
	unsigned char texels[4 * 4 * 4] = {1, 2, 3, 4};
	char name[32];
	float t[3] = {1, 2, 3}, min[3], max[3];
	(void)state;
	pair_open(&p);
	OK(sg_node_create(p.a, &root));
	OK(sg_node_create(p.a, &a));
	OK(sg_node_add_child(p.a, root, a));
	pair_sync(&p);
	OK(sg_node_set_name(p.a, a, "arm"));
	OK(sg_node_set_translate(p.a, a, t));
	OK(sg_node_set_camera3d(p.a, root, &cam));
	OK(sg_node_set_props(p.a, a, &props));
	OK(sg_node_set_mask(p.a, a, 6));
	OK(sg_node_set_user(p.a, a, 42));
	pair_sync(&p);
	{
		/* A packing past the small class travels in a full version, and
		 * shrinking it brings the replica's back (internal.h). */
		sg_props big = {.set = SG_PROP_ALL & ~(uint32_t)SG_PROP_SHADING, .ambient = {0.5f, 0, 0, 1},
		                .diffuse = {0, 0.5f, 0, 1}, .specular = {0, 0, 0.5f, 1}, .emission = {0.1f, 0.1f, 0.1f, 1},
		                .shininess = 10, .opacity = 0.5f, .line_width = 2, .point_size = 4, .lighting = 1},
		        got;
		OK(sg_node_set_props(p.a, root, &big));
		pair_sync(&p);
		OK(sg_node_get_props(p.b, root, &got));
		assert_memory_equal(&got, &big, sizeof got);
		big.specular[1] = 0.25f; /* past the small class's bytes: digested too */
		OK(sg_node_set_props(p.a, root, &big));
		assert_true(sgi_repl_digest(p.a) != sgi_repl_digest(p.b));
		pair_sync(&p);
		OK(sg_node_set_props(p.a, root, &props));
		pair_sync(&p);
		OK(sg_node_get_props(p.b, root, &got));
		assert_memory_equal(&got, &props, sizeof got);
	}
	OK(sg_prim_create(p.a, SG_TRIANGLES, &pr));
	OK(sg_prim_set_array(p.a, pr, SG_ATTR_POSITION, tri, 3, SG_COPY, NULL, NULL));
	OK(sg_node_add_prim(p.a, a, pr));
	OK(sg_texture_create(p.a, 4, 4, texels, SG_COPY, NULL, NULL, &tx));
	OK(sg_prim_set_texture(p.a, pr, tx));
	pair_sync(&p);
	/* The writer's handles name the same objects on the replica. */
	OK(sg_node_get_name(p.b, a, name, sizeof name));
	assert_string_equal(name, "arm");
	OK(sg_prim_get_bounds(p.b, pr, min, max));
	assert_true(max[0] == 1 && max[1] == 1);
	{
		/* Keys are each process's own (unique across its scenes), but an
		 * edit must give the replica's pipes a new one too. */
		uint64_t k0, k1;
		OK(sg_prim_get_key(p.b, pr, &k0));
		OK(sg_prim_edit_array(p.a, pr, SG_ATTR_POSITION, 0, tri + 3, 1));
		pair_sync(&p);
		OK(sg_prim_get_key(p.b, pr, &k1));
		assert_true(k1 != k0);
	}
	/* Refused calls and aborted transactions replicate as nothing (or as
	 * burnt generations). */
	EXPECT(SG_ECYCLE, sg_node_add_child(p.a, a, root));
	OK(sg_txn_begin(p.a));
	OK(sg_node_create(p.a, &b));
	OK(sg_node_add_child(p.a, a, b));
	OK(sg_txn_abort(p.a));
	pair_sync(&p);
	EXPECT(SG_ESTALE, sg_node_set_mask(p.b, b, 1)); /* burnt there too */
	OK(sg_txn_begin(p.a));
	OK(sg_node_create(p.a, &b));
	OK(sg_node_create(p.a, &sub));
	OK(sg_node_add_child(p.a, b, sub));
	OK(sg_node_merge(p.a, a, b));
	OK(sg_txn_commit(p.a));
	pair_sync(&p);
	OK(sg_node_remove_prim(p.a, a, pr));
	OK(sg_prim_destroy(p.a, pr));
	OK(sg_texture_destroy(p.a, tx));
	OK(sg_node_destroy(p.a, a));
	pair_sync(&p);
	EXPECT(SG_ESTALE, sg_node_set_mask(p.b, a, 1));
	pair_close(&p);
}

/* A group of N children and a primitive of N users: one edit's change set
 * carries what changed (ids.c's diff), not the lists; replicas still agree
 * on children, order and bounds; and a replica's own edits get keys above
 * the origin's (else its lists would leave key order and the origin would
 * refuse them). */
#ifdef SGT_TSAN
#define HUGE_N 5000 /* bounded time under TSan */
#else
#define HUGE_N 20000
#endif
static void expect_same_group(struct pair *p, sg_node g)
{
	static sg_node ka[HUGE_N + 64], kb[HUGE_N + 64];
	size_t ca, cb;
	sg_bounds ba, bb;
	OK(sg_node_get_children(p->a, g, ka, HUGE_N + 64, &ca));
	OK(sg_node_get_children(p->b, g, kb, HUGE_N + 64, &cb));
	assert_int_equal(ca, cb);
	assert_memory_equal(ka, kb, ca * sizeof *ka);
	OK(sg_node_get_bounds(p->a, g, &ba));
	OK(sg_node_get_bounds(p->b, g, &bb));
	assert_memory_equal(&ba, &bb, sizeof ba);
}

static void test_huge_lists_travel_as_changes(void **state)
{
	struct pair p;
	sg_node g, x, kid[HUGE_N];
	sg_prim q;
	size_t i;
	(void)state;
	pair_open(&p);
	OK(sg_node_create(p.a, &g));
	OK(sg_prim_create(p.a, SG_TRIANGLES, &q));
	OK(sg_prim_set_array(p.a, q, SG_ATTR_POSITION, tri, 3, SG_COPY, NULL, NULL));
	for (i = 0; i < HUGE_N; i++) {
		float t[3] = {(float)(i % 100), (float)(i / 100), 0};
		if (i % 1024 == 0)
			OK(sg_txn_begin(p.a));
		OK(sg_node_create(p.a, &kid[i]));
		OK(sg_node_set_translate(p.a, kid[i], t));
		OK(sg_node_add_prim(p.a, kid[i], q));
		OK(sg_node_add_child(p.a, g, kid[i]));
		if (i % 1024 == 1023 || i == HUGE_N - 1)
			OK(sg_txn_commit(p.a));
	}
	OK(sg_node_create(p.a, &x));
	pair_sync(&p);
	expect_same_group(&p, g);
	/* Each edit alone: a few versions' bytes, far below the N * 12 bytes
	 * a list would take. */
	{
		float t[3] = {-5, 7, 0};
		OK(sg_node_add_child(p.a, g, x));
		assert_int_equal(p.log.n, 1);
		assert_true(p.log.len[0] < 4096);
		pair_sync(&p);
		OK(sg_node_remove_child(p.a, g, kid[HUGE_N / 2]));
		assert_true(p.log.len[0] < 4096);
		pair_sync(&p);
		OK(sg_node_add_prim(p.a, x, q));
		assert_true(p.log.len[0] < 4096);
		pair_sync(&p);
		OK(sg_txn_begin(p.a));
		OK(sg_node_set_translate(p.a, kid[77], t));
		OK(sg_txn_commit(p.a));
		assert_true(p.log.len[0] < 4096);
		pair_sync(&p);
		expect_same_group(&p, g);
	}
	/* Churn in one transaction, then the replica writes. */
	OK(sg_txn_begin(p.a));
	for (i = 0; i < 300; i++) {
		OK(sg_node_remove_child(p.a, g, kid[(i * 7919) % HUGE_N]));
		OK(sg_node_add_child(p.a, g, kid[(i * 7919) % HUGE_N]));
	}
	OK(sg_txn_commit(p.a));
	pair_sync(&p);
	expect_same_group(&p, g);
	OK(sg_node_remove_child(p.b, g, kid[3]));
	OK(sg_node_add_child(p.b, g, kid[3]));
	assert_int_equal(p.log.n, 2);
	for (i = 0; i < p.log.n; i++) {
		uint64_t seq;
		OK(sgi_repl_apply(p.a, p.log.buf[i], p.log.len[i], &seq));
		free(p.log.buf[i]);
	}
	p.log.n = 0;
	assert_true(sgi_repl_digest(p.a) == sgi_repl_digest(p.b));
	expect_same_group(&p, g);
	pair_close(&p);
}

static sg_cb_result no_cb(sg_node n, const sg_view_info *info, void *user)
{
	(void)n, (void)info, (void)user;
	return SG_CB_CONTINUE;
}

/* Callbacks are each process's own, so a replica can hold a block for
 * them alone where the origin has none: here the replica's commit that
 * set them is still on its way when the origin's translation, of a node
 * with no block, arrives.  That version decodes into a block of the
 * replica's, whose local matrix must be the translation (repl.c,
 * get_node_ext: with no block the matrix lives in the version's col). */
static void test_callback_block_on_replica(void **state)
{
	struct pair p;
	sg_node g, n;
	sg_prim pr;
	sg_bounds b;
	float l[16], t[3] = {4, -5, 6};
	size_t i;
	(void)state;
	pair_open(&p);
	OK(sg_node_create(p.a, &g));
	OK(sg_node_create(p.a, &n));
	OK(sg_node_add_child(p.a, g, n));
	OK(sg_prim_create(p.a, SG_TRIANGLES, &pr));
	OK(sg_prim_set_array(p.a, pr, SG_ATTR_POSITION, tri, 3, SG_COPY, NULL, NULL));
	OK(sg_node_add_prim(p.a, n, pr));
	pair_sync(&p);
	OK(sg_node_set_view_callbacks(p.b, n, no_cb, NULL, NULL));
	assert_int_equal(p.log.n, 1);
	free(p.log.buf[0]); /* in flight: the origin has not seen it */
	p.log.n = 0;
	OK(sg_node_set_translate(p.a, n, t));
	assert_int_equal(p.log.n, 1);
	{
		uint64_t seq;
		OK(sgi_repl_apply(p.b, p.log.buf[0], p.log.len[0], &seq));
		free(p.log.buf[0]);
		p.log.n = 0;
	}
	OK(sg_node_get_local_matrix(p.b, n, l));
	for (i = 0; i < 16; i++)
		assert_true(l[i] == (i >= 12 && i < 15 ? t[i - 12] : i % 5 == 0 ? 1.0f : 0.0f));
	OK(sg_node_get_bounds(p.b, g, &b));
	assert_true(b.min[0] == 4 && b.max[0] == 5 && b.min[1] == -5 && b.max[2] == 6);
	pair_close(&p);
}

/* Random churn: creates, destroys (so slots come back from the reclaimers
 * at different times on the two sides), edits, topology, transactions. */
static void test_random_churn(void **state)
{
	struct pair p;
	enum { N = 64 };
	sg_node nodes[N] = {{0}};
	sg_prim prims[N] = {{0}};
	unsigned seed = 12345;
	int step;
	(void)state;
	pair_open(&p);
	for (step = 0; step < 3000; step++) {
		int i = rand_r(&seed) % N, j = rand_r(&seed) % N, op = rand_r(&seed) % 9;
		float v[3] = {(float)(rand_r(&seed) % 10), 1, 2};
		switch (op) {
		case 0:
			if (!nodes[i].id)
				(void)sg_node_create(p.a, &nodes[i]);
			break;
		case 1:
			if (nodes[i].id && sg_node_destroy(p.a, nodes[i]) == SG_OK)
				nodes[i].id = 0;
			break;
		case 2:
			(void)sg_node_add_child(p.a, nodes[i], nodes[j]); /* cycles refused */
			break;
		case 3:
			(void)sg_node_remove_child(p.a, nodes[i], nodes[j]);
			break;
		case 4:
			(void)sg_node_set_translate(p.a, nodes[i], v);
			break;
		case 5:
			if (!prims[i].id && sg_prim_create(p.a, SG_TRIANGLES, &prims[i]) == SG_OK)
				(void)sg_prim_set_array(p.a, prims[i], SG_ATTR_POSITION, tri, 3, SG_COPY, NULL, NULL);
			break;
		case 6:
			(void)sg_node_add_prim(p.a, nodes[i], prims[j]);
			break;
		case 7:
			if (prims[i].id && sg_prim_destroy(p.a, prims[i]) == SG_OK)
				prims[i].id = 0;
			break;
		case 8: /* a transaction of several calls, committed or aborted */
			OK(sg_txn_begin(p.a));
			(void)sg_node_set_translate(p.a, nodes[i], v);
			(void)sg_node_add_child(p.a, nodes[j], nodes[i]);
			if (!nodes[j].id)
				(void)sg_node_create(p.a, &nodes[j]);
			if (rand_r(&seed) % 3)
				OK(sg_txn_commit(p.a));
			else {
				OK(sg_txn_abort(p.a));
				nodes[j].id = 0; /* maybe created inside: gone */
			}
			break;
		}
		if (step % 50 == 0)
			pair_sync(&p);
	}
	pair_sync(&p);
	assert_true(p.log.turns > 3000 / 2);
	printf("random churn: %ld applies waited for the replica's reclaimer\n", p.log.busy);
	pair_close(&p);
}

/* The origin reuses a slot its reclaimer gave back while the replica's
 * reclaimer still holds it for an old frame (a pin): the replica answers
 * SG_EBUSY, changes nothing, and applies once the pin is gone. */
static void test_reuse_waits_for_replica_reclaimer(void **state)
{
	struct pair p;
	sg_node n, m;
	int pin;
	uint64_t seq, before;
	(void)state;
	pair_open(&p);
	OK(sg_node_create(p.a, &n));
	pair_sync(&p);
	OK(sgi_pin_acquire(p.b, &pin)); /* an old frame on the replica */
	sgi_pin_set(p.b, pin, sgi_core_read_begin(p.b));
	sgi_core_read_end(p.b);
	OK(sg_node_destroy(p.a, n));
	OK(sgi_repl_apply(p.b, p.log.buf[0], p.log.len[0], &seq)); /* the destroy */
	OK(sg_scene_quiesce(p.a));                                 /* origin: slot back */
	OK(sg_node_create(p.a, &m));
	assert_int_equal((uint32_t)m.id, (uint32_t)n.id); /* same slot, new generation */
	before = sgi_repl_digest(p.b);
	EXPECT(SG_EBUSY, sgi_repl_apply(p.b, p.log.buf[1], p.log.len[1], &seq));
	assert_true(sgi_repl_digest(p.b) == before);
	sgi_pin_release(p.b, pin);
	OK(sg_scene_quiesce(p.b));
	OK(sgi_repl_apply(p.b, p.log.buf[1], p.log.len[1], &seq));
	free(p.log.buf[0]);
	free(p.log.buf[1]);
	p.log.n = 0;
	assert_true(sgi_repl_digest(p.a) == sgi_repl_digest(p.b));
	EXPECT(SG_ESTALE, sg_node_set_mask(p.b, n, 1));
	OK(sg_node_set_mask(p.b, m, 1));
	pair_close(&p);
}

/* A change set that is cut short or damaged is refused whole. */
static void test_malformed_refused(void **state)
{
	struct pair p;
	sg_node n, c;
	unsigned char *cs;
	size_t len, cut;
	uint64_t before, seq;
	(void)state;
	pair_open(&p);
	OK(sg_node_create(p.a, &n));
	pair_sync(&p);
	OK(sg_txn_begin(p.a));
	OK(sg_node_create(p.a, &c));
	OK(sg_node_add_child(p.a, n, c));
	OK(sg_node_set_name(p.a, c, "child"));
	OK(sg_txn_commit(p.a));
	assert_int_equal(p.log.n, 1);
	cs = p.log.buf[0];
	len = p.log.len[0];
	before = sgi_repl_digest(p.b);
	for (cut = 0; cut < len; cut += 7) {
		EXPECT(SG_EREMOTE, sgi_repl_apply(p.b, cs, cut, &seq));
		assert_true(sgi_repl_digest(p.b) == before);
	}
	cs[0] ^= 0xFF; /* magic */
	EXPECT(SG_EREMOTE, sgi_repl_apply(p.b, cs, len, &seq));
	cs[0] ^= 0xFF;
	cs[12] = 9; /* a record's kind */
	EXPECT(SG_EREMOTE, sgi_repl_apply(p.b, cs, len, &seq));
	assert_true(sgi_repl_digest(p.b) == before);
	assert_string_not_equal(sg_errmsg(), "");
	pair_close(&p); /* frees the damaged one */
}

static const struct sgi_props_blk *props_of(sg_scene *s, sg_node n)
{
	uint64_t snap = sgi_core_read_begin(s);
	const struct sgi_ver *v = sgi_read_ver(s, SGI_K_NODE, sgi_handle_idx(n.id), snap);
	const struct sgi_props_blk *b = v ? SGI_CNODE(v)->props : NULL;
	sgi_core_read_end(s);
	return b;
}

/* A node's props travel as their packing, which the replica interns: in
 * one process both scenes' nodes then hold the one block.  A packing
 * whose set mask no setter makes is refused and changes nothing. */
static void test_props_travel_interned(void **state)
{
	struct pair p;
	sg_node n;
	sg_props pr, got;
	unsigned char *cs, *at = NULL;
	size_t len, i;
	uint64_t before, seq;
	/* The first keeps the packing's length, so only the mask check
	 * refuses it; the second has none. */
	const uint32_t bad[2] = {SG_PROP_SHININESS | (SG_PROP_ALL + 1), 0};
	(void)state;
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_SHININESS;
	pr.shininess = 77.25f;
	pair_open(&p);
	OK(sg_node_create(p.a, &n));
	pair_sync(&p);
	OK(sg_node_set_props(p.a, n, &pr));
	assert_int_equal(p.log.n, 1);
	cs = p.log.buf[0];
	len = p.log.len[0];
	for (i = 0; i + 8 <= len && !at; i++) /* the packing: mask, then the value */
		if (!memcmp(cs + i, &pr.set, 4) && !memcmp(cs + i + 4, &pr.shininess, 4))
			at = cs + i;
	assert_non_null(at);
	before = sgi_repl_digest(p.b);
	for (i = 0; i < 2; i++) {
		memcpy(at, &bad[i], 4);
		EXPECT(SG_EREMOTE, sgi_repl_apply(p.b, cs, len, &seq));
		assert_true(sgi_repl_digest(p.b) == before);
	}
	memcpy(at, &pr.set, 4);
	pair_sync(&p);
	assert_non_null(props_of(p.a, n));
	assert_ptr_equal(props_of(p.b, n), props_of(p.a, n));
	OK(sg_node_get_props(p.b, n, &got));
	assert_memory_equal(&got, &pr, sizeof got);
	pair_close(&p);
}

/* A change set that edits an object the replica does not have (replicas
 * diverged) is refused, not applied to whatever holds the slot. */
static void test_divergence_detected(void **state)
{
	struct pair p;
	sg_node n;
	uint64_t seq;
	(void)state;
	pair_open(&p);
	OK(sg_node_create(p.a, &n));
	OK(sg_node_set_mask(p.a, n, 3));
	/* Skip the create: b never saw the node. */
	EXPECT(SG_EREMOTE, sgi_repl_apply(p.b, p.log.buf[1], p.log.len[1], &seq));
	assert_non_null(strstr(sg_errmsg(), "does not have"));
	pair_close(&p);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_attach_rules),
		cmocka_unit_test(test_calls_replicate),
		cmocka_unit_test(test_random_churn),
		cmocka_unit_test(test_huge_lists_travel_as_changes),
		cmocka_unit_test(test_callback_block_on_replica),
		cmocka_unit_test(test_reuse_waits_for_replica_reclaimer),
		cmocka_unit_test(test_malformed_refused),
		cmocka_unit_test(test_props_travel_interned),
		cmocka_unit_test(test_divergence_detected),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
