/*
 * test_render_stress.c — 4 pipes (one per thread, one per processing mode)
 * render one scene while 2 writers edit transforms, colours and topology.
 * Bounded by time.  Afterwards every pipe, drawing the final scene, must
 * produce exactly the image a fresh pipe draws: no stale cache entry
 * survives the churn.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>

#include "sgt_render.h"

#define W 96
#define H 72
#define NBOX 16

static sg_node root, groups[2];
static sg_node leaf[NBOX];
static sg_prim prim[NBOX];
static atomic_int stop;
static atomic_int pipes_warm; /* pipes that drew MIN_FRAMES frames */
#define MIN_FRAMES 5
static atomic_int failures;
static double seconds = 1.5;



struct pipe_arg { sg_mode mode; uint64_t frames; sg_pipe_stats st; };

static void *pipe_thread(void *a)
{
	struct pipe_arg *pa = a;
	sg_pipe_config c;
	sg_pipe *p;
	sg_pipe_config_default(&c, W, H);
	c.mode = pa->mode;
	if (sg_pipe_create(scene, &c, &p) != SG_OK) {
		atomic_fetch_add(&failures, 1);
		return NULL;
	}
	while (!atomic_load(&stop)) {
		TOK(sg_pipe_frame(p, root));
		if (++pa->frames == MIN_FRAMES)
			atomic_fetch_add(&pipes_warm, 1);
	}
	TOK(sg_pipe_flush(p));
	TOK(sg_pipe_stats_get(p, &pa->st));
	TOK(sg_pipe_destroy(p));
	return NULL;
}

static void *writer_thread(void *a)
{
	int id = (int)(intptr_t)a;
	unsigned seed = 1234u + (unsigned)id;
	double start = sgt_now();
	/* At least `seconds`, and until every pipe drew a few frames under the
	 * churn (slow under TSan: the first frames compile shaders), at most 60 s. */
	while (sgt_now() < start + seconds || (atomic_load(&pipes_warm) < 4 && sgt_now() < start + 60)) {
		struct timespec pause = {0, 20000};
		int i = (int)(rand_r(&seed) % NBOX), op = (int)(rand_r(&seed) % 3);
		if (op == 0) {
			float t[3] = {(float)(i % 4) - 1.5f + (float)(rand_r(&seed) % 100) * 0.002f,
			              (float)(i / 4) - 1.5f, 0};
			TOK(sg_node_set_translate(scene, leaf[i], t));
		} else if (op == 1) {
			float col[36 * 4];
			int k;
			for (k = 0; k < 36 * 4; k++)
				col[k] = (k % 4 == 3) ? 1.0f : (float)(rand_r(&seed) % 256) / 255.0f;
			TOK(sg_prim_set_array(scene, prim[i], SG_ATTR_COLOR, col, 36, SG_COPY, NULL, NULL));
		} else {
			/* Move a leaf between the two groups, as one transaction. */
			sg_node from = groups[0], to = groups[1];
			size_t n;
			sg_node kids[NBOX];
			TOK(sg_txn_begin(scene));
			TOK(sg_node_get_children(scene, from, kids, NBOX, &n));
			if (n == 0 || (rand_r(&seed) & 1)) {
				from = groups[1];
				to = groups[0];
				TOK(sg_node_get_children(scene, from, kids, NBOX, &n));
			}
			if (n) {
				sg_node k = kids[rand_r(&seed) % n];
				TOK(sg_node_remove_child(scene, from, k));
				TOK(sg_node_add_child(scene, to, k));
			}
			TOK(sg_txn_commit(scene));
		}
		/* A writer at full rate with no pause would starve the baseline's
		 * readers (its rwlock prefers writers); 20 us between edits still
		 * gives tens of thousands of edits a second. */
		nanosleep(&pause, NULL);
	}
	return NULL;
}

static void test_pipes_and_writers(void **st)
{
	pthread_t pt[4], wt[2];
	struct pipe_arg pa[4];
	sg_pipe_config c;
	sg_image ref;
	int i;
	const char *scale = getenv("SG_STRESS_SCALE");
	(void)st;
	if (scale)
		seconds *= atof(scale);
	OK(sg_scene_create(NULL, &scene));
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 7);
	for (i = 0; i < 2; i++)
		groups[i] = sgt_node_at(scene, root, 0, 0, 0);
	for (i = 0; i < NBOX; i++) {
		float col[4] = {1, 1, 1, 1};
		leaf[i] = sgt_node_at(scene, groups[i % 2], (float)(i % 4) - 1.5f, (float)(i / 4) - 1.5f, 0);
		prim[i] = sgt_box_prim(scene, col);
		OK(sg_node_add_prim(scene, leaf[i], prim[i]));
	}
	for (i = 0; i < 4; i++) {
		pa[i].mode = (sg_mode)i;
		pa[i].frames = 0;
		assert_int_equal(pthread_create(&pt[i], NULL, pipe_thread, &pa[i]), 0);
	}
	for (i = 0; i < 2; i++)
		assert_int_equal(pthread_create(&wt[i], NULL, writer_thread, (void *)(intptr_t)i), 0);
	for (i = 0; i < 2; i++)
		pthread_join(wt[i], NULL);
	atomic_store(&stop, 1);
	for (i = 0; i < 4; i++) {
		pthread_join(pt[i], NULL);
		assert_true(pa[i].frames >= MIN_FRAMES);
		assert_int_equal(pa[i].st.errors, 0);
	}
	assert_int_equal(atomic_load(&failures), 0);
	assert_no_thread_failures();

	/* Every mode, after the churn, draws what a fresh pipe draws. */
	sg_pipe_config_default(&c, W, H);
	ref = sgt_render(scene, root, &c);
	for (i = 0; i < 4; i++) {
		sg_pipe *p;
		sg_image im = {0};
		long nd;
		int md, f;
		c.mode = (sg_mode)i;
		OK(sg_pipe_create(scene, &c, &p));
		for (f = 0; f < 2; f++)
			OK(sg_pipe_frame(p, root));
		OK(sg_pipe_flush(p));
		OK(sg_pipe_read_image(p, 0, &im));
		OK(sg_image_compare(&ref, &im, 0, &nd, &md));
		assert_int_equal(nd, 0);
		sg_image_free(&im);
		OK(sg_pipe_destroy(p));
	}
	sg_image_free(&ref);
	printf("frames per mode: %lu %lu %lu %lu\n", (unsigned long)pa[0].frames, (unsigned long)pa[1].frames,
	       (unsigned long)pa[2].frames, (unsigned long)pa[3].frames);
	OK(sg_scene_destroy(scene));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_pipes_and_writers),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
