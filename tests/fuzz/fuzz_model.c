/*
 * fuzz_model.c — libFuzzer target for model bytes: the first input byte
 * picks the format (OBJ, PLY, STL, glTF, glb: the file's extension, which
 * is how Assimp chooses its importer), the rest is the file, loaded with
 * sg_model_load under small limits.  Every load must answer SG_OK, SG_EIO
 * or SG_ENOMEM; a load that succeeds stays inside the limits; one that
 * fails creates nothing; ASan, UBSan and LeakSanitizer watch the rest.
 *
 *   build:  cmake --preset fuzz-mutex && cmake --build --preset fuzz-mutex --target fuzz_model
 *   run:    scripts/fuzz --model [SECONDS]      (corpus: tests/fuzz/corpus_model)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sg/sg.h"

static sg_scene *scene;
static char path[5][256];

static void die(const char *what, sg_status st)
{
	fprintf(stderr, "fuzz_model: %s: %s (%s)\n", what, sg_strerror(st), sg_errmsg());
	abort();
}

static uint64_t objects(void)
{
	sg_scene_stats s;
	sg_status st = sg_scene_stats_get(scene, &s);
	if (st)
		die("stats", st);
	return s.nodes + s.prims + s.textures;
}

/* The model's subgraph is a tree of its own (detached): children first,
 * then the node's primitives, then the node. */
static void destroy_tree(sg_node n)
{
	sg_node kids[4096];
	sg_prim prims[4096];
	size_t c, i;
	sg_status st;
	if ((st = sg_node_get_children(scene, n, kids, 4096, &c)))
		die("children", st);
	for (i = 0; i < c && i < 4096; i++)
		destroy_tree(kids[i]);
	if ((st = sg_node_get_prims(scene, n, prims, 4096, &c)))
		die("prims", st);
	if ((st = sg_node_destroy(scene, n)))
		die("destroy", st);
	for (i = 0; i < c && i < 4096; i++)
		if ((st = sg_prim_destroy(scene, prims[i])))
			die("destroy prim", st);
}

static void cleanup(void)
{
	int i;
	for (i = 0; i < 5; i++)
		unlink(path[i]);
	sg_scene_destroy(scene);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const char *ext[5] = {"obj", "ply", "stl", "gltf", "glb"};
	sg_model_options o;
	sg_model_info inf;
	sg_node n;
	sg_status st;
	uint64_t before;
	FILE *f;
	int k;
	if (!scene) {
		/* tmpfs when there is one: the run writes a file per input. */
		const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
		if ((st = sg_scene_create(NULL, &scene)))
			die("scene", st);
		for (k = 0; k < 5; k++)
			snprintf(path[k], sizeof path[k], "%s/sg-fuzz-model-%d.%s", dir, (int)getpid(), ext[k]);
		atexit(cleanup);
	}
	if (!size)
		return 0;
	k = data[0] % 5;
	if (!(f = fopen(path[k], "wb")))
		abort();
	if (size > 1 && fwrite(data + 1, 1, size - 1, f) != size - 1)
		abort();
	fclose(f);
	sg_model_options_default(&o);
	o.lod_levels = 1 + (data[0] / 5) % 2; /* some inputs go through meshoptimizer too */
	o.limits.file_bytes = 1u << 20;
	o.limits.vertices = 1u << 17;
	o.limits.faces = 1u << 17;
	o.limits.memory = 64u << 20;
	o.limits.seconds = 2; /* Assimp loops for ever on some inputs: well inside -timeout */
	before = objects();
	st = sg_model_load(scene, path[k], &o, &n, &inf);
	if (st == SG_OK) {
		if (inf.vertices > o.limits.vertices || inf.triangles > o.limits.faces || !inf.meshes)
			die("loaded past the limits", st);
		destroy_tree(n);
		if (objects() != before)
			die("the model's objects were not all found", SG_OK);
	} else if (st != SG_EIO && st != SG_ENOMEM)
		die("unexpected status", st);
	else if (!*sg_errmsg())
		die("no message", st);
	else if (objects() != before)
		die("a failed load created objects", st);
	return 0;
}
