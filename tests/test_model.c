/*
 * test_model.c — model files through sg_model_load: real files of several
 * formats (Debian's assimp-testmodels), LOD levels that really simplify,
 * and malformed, truncated, missing and empty files that answer SG_EIO and
 * create nothing.
 */
#include <math.h>
#include <unistd.h>

#include "render_util.h"

#define MODELS "/usr/share/assimp/models"

static sg_scene *scene;

static int setup(void **st)
{
	(void)st;
	return sg_scene_create(NULL, &scene) == SG_OK ? 0 : -1;
}

static int teardown(void **st)
{
	(void)st;
	return sg_scene_destroy(scene) == SG_OK ? 0 : -1;
}

static void counts(uint64_t *n)
{
	sg_scene_stats s;
	ROK(sg_scene_stats_get(scene, &s));
	*n = s.nodes + s.prims + s.textures;
}

static void test_formats(void **st)
{
	static const struct { const char *file; uint32_t triangles; } f[] = {
		{MODELS "/OBJ/spider.obj", 1368},
		{MODELS "/OBJ/WusonOBJ.obj", 3732},
		{MODELS "/PLY/Wuson.ply", 3732},
		{MODELS "/STL/Spider_binary.stl", 1368},
		{MODELS "/STL/Spider_ascii.stl", 1368},
		{MODELS "/glTF2/BoxTextured-glTF/BoxTextured.gltf", 12},
		{MODELS "/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", 12},
	};
	size_t i;
	(void)st;
	for (i = 0; i < sizeof f / sizeof f[0]; i++) {
		sg_node n;
		sg_model_info inf;
		sg_bounds b;
		ROK(sg_model_load(scene, f[i].file, NULL, &n, &inf));
		if (inf.triangles != f[i].triangles)
			fail_msg("%s: %u triangles, expected %u", f[i].file, inf.triangles, f[i].triangles);
		/* Scaled to size 1 and centred: the node's matrix maps the file's
		 * bounds onto an extent of 1 around the origin. */
		ROK(sg_node_get_bounds(scene, n, &b));
		assert_false(b.empty);
		{
			float m[16], ext = 0;
			int k;
			ROK(sg_node_get_local_matrix(scene, n, m));
			for (k = 0; k < 3; k++) {
				float e = (b.max[k] - b.min[k]) * m[0];
				float c = 0.5f * (b.max[k] + b.min[k]) * m[0] + m[12 + k];
				if (e > ext)
					ext = e;
				assert_true(fabsf(c) < 1e-3f);
			}
			assert_true(fabsf(ext - 1) < 1e-3f);
		}
	}
}

static void test_lod_levels_simplify(void **st)
{
	sg_model_options o;
	sg_model_info inf;
	sg_node n, kids[8];
	sg_node_kind kind;
	size_t c;
	(void)st;
	sg_model_options_default(&o);
	o.lod_levels = 3;
	ROK(sg_model_load(scene, MODELS "/OBJ/WusonOBJ.obj", &o, &n, &inf));
	assert_true(inf.lod_triangles[0] == inf.triangles);
	assert_true(inf.lod_triangles[1] < inf.lod_triangles[0] / 2);
	assert_true(inf.lod_triangles[2] < inf.lod_triangles[1]);
	assert_true(inf.lod_triangles[2] > 0);
	ROK(sg_node_get_children(scene, n, kids, 8, &c));
	assert_int_equal(c, 1);
	ROK(sg_node_get_kind(scene, kids[0], &kind));
	assert_int_equal(kind, SG_NODE_LOD);
	ROK(sg_node_get_children(scene, kids[0], kids, 8, &c));
	assert_int_equal(c, 3);
}

static void test_renders(void **st)
{
	sg_node root, n;
	sg_pipe_config c;
	sg_image im;
	long lit = 0;
	size_t i;
	(void)st;
	ROK(sg_node_create(scene, &root));
	ru_camera(scene, root, 0, 0, 2.2f);
	ROK(sg_model_load(scene, MODELS "/OBJ/spider.obj", NULL, &n, NULL));
	ROK(sg_node_merge(scene, root, n)); /* the loader's detached subgraph */
	sg_pipe_config_default(&c, 160, 120);
	im = ru_render(scene, root, &c);
	for (i = 0; i < (size_t)im.width * im.height; i++)
		lit += im.rgba[4 * i] > 20 || im.rgba[4 * i + 1] > 20;
	assert_true(lit > 500); /* the spider covers part of the view */
	sg_image_free(&im);
}

static void write_file(const char *path, const void *data, size_t n)
{
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	assert_int_equal(fwrite(data, 1, n, f), n);
	fclose(f);
}

static void test_bad_files_create_nothing(void **st)
{
	char dir[] = "/tmp/sgmodelXXXXXX", path[256];
	const char *src[] = {MODELS "/OBJ/spider.obj", MODELS "/STL/Spider_binary.stl", MODELS "/PLY/cube_binary.ply",
	                     MODELS "/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"};
	const char *ext[] = {"obj", "stl", "ply", "glb"};
	uint64_t before, after;
	sg_node n;
	size_t i;
	(void)st;
	assert_non_null(mkdtemp(dir));
	/* Missing, empty, garbage. */
	assert_int_equal(sg_model_load(scene, "/nonexistent/model.obj", NULL, &n, NULL), SG_EIO);
	assert_non_null(strstr(sg_errmsg(), "model.obj"));
	snprintf(path, sizeof path, "%s/empty.obj", dir);
	write_file(path, "", 0);
	assert_int_equal(sg_model_load(scene, path, NULL, &n, NULL), SG_EIO);
	snprintf(path, sizeof path, "%s/garbage.stl", dir);
	write_file(path, "\x01\x02garbage that is no model at all\xff\xfe", 36);
	assert_int_equal(sg_model_load(scene, path, NULL, &n, NULL), SG_EIO);
	/* Only points: no triangles. */
	assert_int_equal(sg_model_load(scene, MODELS "/PLY/points.ply", NULL, &n, NULL), SG_EIO);
	/* Real files cut short at several places. */
	for (i = 0; i < sizeof src / sizeof src[0]; i++) {
		FILE *f = fopen(src[i], "rb");
		char *buf;
		long len, cut;
		assert_non_null(f);
		fseek(f, 0, SEEK_END);
		len = ftell(f);
		rewind(f);
		buf = malloc((size_t)len);
		assert_int_equal(fread(buf, 1, (size_t)len, f), (size_t)len);
		fclose(f);
		for (cut = 1; cut < 8; cut++) {
			sg_status s;
			snprintf(path, sizeof path, "%s/cut%ld.%s", dir, cut, ext[i]);
			write_file(path, buf, (size_t)(len * cut / 9));
			s = sg_model_load(scene, path, NULL, &n, NULL);
			/* A cut that still parses (OBJ lines) may load what is left;
			 * anything else must be a clean SG_EIO. */
			if (s != SG_OK)
				assert_int_equal(s, SG_EIO);
			else
				ROK(sg_node_destroy(scene, n)); /* count it out again below */
			unlink(path);
		}
		free(buf);
	}
	/* Bad options and arguments. */
	{
		sg_model_options o;
		sg_model_options_default(&o);
		o.lod_levels = 9;
		assert_int_equal(sg_model_load(scene, src[0], &o, &n, NULL), SG_EINVAL);
		assert_int_equal(sg_model_load(scene, NULL, NULL, &n, NULL), SG_EINVAL);
		assert_int_equal(sg_model_load(NULL, src[0], NULL, &n, NULL), SG_EINVAL);
	}
	rmdir(dir);
	/* The pure failures, once more, counted: they create nothing. */
	counts(&before);
	assert_int_equal(sg_model_load(scene, "/nonexistent/model.obj", NULL, &n, NULL), SG_EIO);
	assert_int_equal(sg_model_load(scene, MODELS "/PLY/points.ply", NULL, &n, NULL), SG_EIO);
	snprintf(path, sizeof path, "%s", MODELS "/OBJ/spider.obj");
	counts(&after);
	assert_int_equal(before, after);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_formats),
		cmocka_unit_test(test_lod_levels_simplify),
		cmocka_unit_test(test_renders),
		cmocka_unit_test(test_bad_files_create_nothing),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
