/*
 * test_model.c — model files through sg_model_load: real files of several
 * formats (Debian's assimp-testmodels), LOD levels that really simplify,
 * and malformed, truncated, missing and empty files that answer SG_EIO and
 * create nothing; files that are not regular files (refused at once),
 * declared counts over the limits per format (refused before Assimp
 * allocates), a file that makes Assimp abort (its process ends, not
 * ours), a large well-formed model that loads, and loads that fork
 * beside the scene's reclaimer thread.
 */
#include <math.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "sgt_render.h"

#define MODELS "/usr/share/assimp/models"


static void counts(uint64_t *n)
{
	sg_scene_stats s;
	OK(sg_scene_stats_get(scene, &s));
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
		OK(sg_model_load(scene, f[i].file, NULL, &n, &inf));
		if (inf.triangles != f[i].triangles)
			fail_msg("%s: %u triangles, expected %u", f[i].file, inf.triangles, f[i].triangles);
		/* Scaled to size 1 and centred: the node's matrix maps the file's
		 * bounds onto an extent of 1 around the origin. */
		OK(sg_node_get_bounds(scene, n, &b));
		assert_false(b.empty);
		{
			float m[16], ext = 0;
			int k;
			OK(sg_node_get_local_matrix(scene, n, m));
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
	OK(sg_model_load(scene, MODELS "/OBJ/WusonOBJ.obj", &o, &n, &inf));
	assert_true(inf.lod_triangles[0] == inf.triangles);
	assert_true(inf.lod_triangles[1] < inf.lod_triangles[0] / 2);
	assert_true(inf.lod_triangles[2] < inf.lod_triangles[1]);
	assert_true(inf.lod_triangles[2] > 0);
	OK(sg_node_get_children(scene, n, kids, 8, &c));
	assert_int_equal(c, 1);
	OK(sg_node_get_kind(scene, kids[0], &kind));
	assert_int_equal(kind, SG_NODE_LOD);
	OK(sg_node_get_children(scene, kids[0], kids, 8, &c));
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
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 2.2f);
	OK(sg_model_load(scene, MODELS "/OBJ/spider.obj", NULL, &n, NULL));
	OK(sg_node_merge(scene, root, n)); /* the loader's detached subgraph */
	sg_pipe_config_default(&c, 160, 120);
	im = sgt_render(scene, root, &c);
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
				OK(sg_node_destroy(scene, n)); /* count it out again below */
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
	snprintf(path, sizeof path, "%s/empty.obj", dir);
	unlink(path);
	snprintf(path, sizeof path, "%s/garbage.stl", dir);
	unlink(path);
	assert_int_equal(rmdir(dir), 0);
	/* The pure failures, once more, counted: they create nothing. */
	counts(&before);
	assert_int_equal(sg_model_load(scene, "/nonexistent/model.obj", NULL, &n, NULL), SG_EIO);
	assert_int_equal(sg_model_load(scene, MODELS "/PLY/points.ply", NULL, &n, NULL), SG_EIO);
	snprintf(path, sizeof path, "%s", MODELS "/OBJ/spider.obj");
	counts(&after);
	assert_int_equal(before, after);
}



/* A FIFO blocked for ever in fopen; a device, socket or directory must
 * not be read either.  alarm: a regression hangs, and this ends it. */
static void test_not_regular_files(void **st)
{
	char dir[] = "/tmp/sgmodelXXXXXX", fifo[256], sock[256], gltf[256];
	const char *paths[4];
	struct sockaddr_un sa;
	uint64_t before, after;
	sg_node n;
	int fd, i;
	(void)st;
	assert_non_null(mkdtemp(dir));
	snprintf(fifo, sizeof fifo, "%s/m.obj", dir);
	assert_int_equal(mkfifo(fifo, 0600), 0);
	snprintf(sock, sizeof sock, "%s/s.ply", dir);
	fd = socket(AF_UNIX, SOCK_STREAM, 0);
	assert_true(fd >= 0);
	memset(&sa, 0, sizeof sa);
	sa.sun_family = AF_UNIX;
	assert_true(strlen(sock) < sizeof sa.sun_path);
	memcpy(sa.sun_path, sock, strlen(sock) + 1);
	assert_int_equal(bind(fd, (struct sockaddr *)&sa, sizeof sa), 0);
	paths[0] = fifo;
	paths[1] = "/dev/zero"; /* a device that never ends */
	paths[2] = sock;
	paths[3] = dir;
	alarm(60);
	counts(&before);
	for (i = 0; i < 4; i++) {
		double t0 = sgt_now();
		assert_int_equal(sg_model_load(scene, paths[i], NULL, &n, NULL), SG_EIO);
		assert_non_null(strstr(sg_errmsg(), i == 0 ? "FIFO" : i == 1 ? "device" : i == 2 ? "socket" : "directory"));
		assert_true(sgt_now() - t0 < 1.0);
	}
	/* A file the model refers to is checked the same way: a glTF whose
	 * buffer is the FIFO. */
	snprintf(gltf, sizeof gltf, "%s/ref.gltf", dir);
	{
		FILE *f = fopen(gltf, "w");
		assert_non_null(f);
		fprintf(f, "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":36,\"uri\":\"m.obj\"}],"
		           "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
		           "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
		           "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
		           "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0}");
		fclose(f);
	}
	assert_int_equal(sg_model_load(scene, gltf, NULL, &n, NULL), SG_EIO);
	assert_non_null(strstr(sg_errmsg(), "FIFO"));
	alarm(0);
	counts(&after);
	assert_int_equal(before, after);
	close(fd);
	unlink(sock);
	unlink(fifo);
	unlink(gltf);
	assert_int_equal(rmdir(dir), 0);
}

/* Declared counts over the limits, by format: refused before Assimp
 * allocates (the 2e9-vertex PLY used to reserve 23 GiB), each with the
 * limit's name in the message. */
static void test_declared_counts_bounded(void **st)
{
	static const struct {
		const char *ext, *text, *limit;
		sg_status want;
	} f[] = {
		{"ply", "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
		        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
		        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "vertices", SG_EIO},
		{"ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
		        "property float z\nelement face 900000000\nproperty list uchar int vertex_indices\nend_header\n"
		        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "faces", SG_EIO},
		{"ply", "ply\nformat ascii 1.0\nelement vertex 1000000\nproperty float x\nproperty float y\n"
		        "property float z\nend_header\n0 0 0\n", "body holds", SG_EIO},
		{"ply", "ply\nformat binary_little_endian 1.0\nelement vertex 40000000\nproperty float x\n"
		        "property float y\nproperty float z\nend_header\n\1\2\3\4", "body holds", SG_EIO},
		{"ply", "ply\nformat ascii 1.0\nelement junk 1000000000\nend_header\n", "vertices", SG_EIO},
		{"gltf", "{\"asset\":{\"version\":\"2.0\"},\"accessors\":[{\"count\":2000000000,\"type\":\"VEC3\","
		         "\"componentType\":5126}]}", "vertices", SG_EIO},
		{"gltf", "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":99999999999999}]}",
		 "file_bytes", SG_EIO},
		{"glb", "{\"asset\":{\"version\":\"2.0\"},\"accessors\":[{\"count\":3000000000,\"type\":\"VEC3\","
		        "\"componentType\":5126}]}", "vertices", SG_EIO}, /* written as a glb's JSON chunk */
		{"obj", NULL, "vertices", SG_EIO},   /* spider.obj with limits.vertices = 100 */
		{"obj", NULL, "memory", SG_ENOMEM},  /* spider.obj with limits.memory = 200 kB */
		{"obj", NULL, "file_bytes", SG_EIO}, /* spider.obj with limits.file_bytes = 1000 */
		{"stl", NULL, "faces", SG_EIO},      /* Spider_binary.stl with limits.faces = 100 */
	};
	char dir[] = "/tmp/sgmodelXXXXXX", path[256];
	uint64_t before, after;
	sg_node n;
	size_t i;
	(void)st;
	assert_non_null(mkdtemp(dir));
	counts(&before);
	for (i = 0; i < sizeof f / sizeof f[0]; i++) {
		sg_model_options o;
		double t0 = sgt_now();
		sg_model_options_default(&o);
		if (f[i].text && !strcmp(f[i].ext, "glb")) {
			/* glTF binary: 12-byte header, then the JSON chunk (padded to 4);
			 * glb is little-endian, as this machine is. */
			size_t n = (strlen(f[i].text) + 3) & ~(size_t)3;
			uint32_t hdr[5] = {0x46546c67u, 2, (uint32_t)(20 + n), (uint32_t)n, 0x4e4f534au};
			char *buf = calloc(1, 20 + n);
			assert_non_null(buf);
			memcpy(buf, hdr, sizeof hdr);
			memset(buf + 20, ' ', n);
			memcpy(buf + 20, f[i].text, strlen(f[i].text));
			snprintf(path, sizeof path, "%s/m%zu.%s", dir, i, f[i].ext);
			write_file(path, buf, 20 + n);
			free(buf);
		} else if (f[i].text) {
			snprintf(path, sizeof path, "%s/m%zu.%s", dir, i, f[i].ext);
			write_file(path, f[i].text, strlen(f[i].text));
		} else if (!strcmp(f[i].ext, "stl")) {
			snprintf(path, sizeof path, "%s", MODELS "/STL/Spider_binary.stl");
			o.limits.faces = 100;
		} else {
			snprintf(path, sizeof path, "%s", MODELS "/OBJ/spider.obj");
			if (!strcmp(f[i].limit, "vertices"))
				o.limits.vertices = 100;
			else if (!strcmp(f[i].limit, "memory"))
				o.limits.memory = 200000;
			else
				o.limits.file_bytes = 1000;
		}
		if (sg_model_load(scene, path, &o, &n, NULL) != f[i].want)
			fail_msg("case %zu (%s): expected %s, got: %s", i, f[i].ext, sgt_name(f[i].want), sg_errmsg());
		if (!strstr(sg_errmsg(), f[i].limit))
			fail_msg("case %zu: message does not name '%s': %s", i, f[i].limit, sg_errmsg());
		assert_true(sgt_now() - t0 < 5.0); /* refused, not parsed */
		if (f[i].text)
			unlink(path);
	}
	counts(&after);
	assert_int_equal(before, after);
	assert_int_equal(rmdir(dir), 0);
}

/* Assimp 5.2.5 aborts on its own assertion for this PLY (found by
 * fuzz_model: TriangulateProcess, numOut != mNumFaces), and leaks on a
 * truncated ASCII STL (assimp/assimp#5946): both in its own process now. */
static void test_assimp_failures_contained(void **st)
{
	char dir[] = "/tmp/sgmodelXXXXXX", path[256];
	const char *stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n";
	uint64_t before, after;
	sg_node n;
	(void)st;
	counts(&before);
	assert_int_equal(sg_model_load(scene, SG_TEST_MODELS "/assimp-assert.ply", NULL, &n, NULL), SG_EIO);
	assert_non_null(strstr(sg_errmsg(), "signal"));
	assert_non_null(mkdtemp(dir));
	snprintf(path, sizeof path, "%s/t.stl", dir);
	write_file(path, stl, strlen(stl));
	assert_int_equal(sg_model_load(scene, path, NULL, &n, NULL), SG_EIO);
	unlink(path);
	assert_int_equal(rmdir(dir), 0);
	counts(&after);
	assert_int_equal(before, after);
	/* The importer's process does not stay behind. */
	OK(sg_model_load(scene, MODELS "/PLY/cube.ply", NULL, &n, NULL));
}

/* Large and well-formed within the limits: a binary PLY grid of 360,000
 * vertices and 716,402 triangles loads whole. */
static void test_large_model_loads(void **st)
{
	enum { G = 600 };
	char dir[] = "/tmp/sgmodelXXXXXX", path[256];
	sg_model_info inf;
	sg_node n;
	FILE *f;
	int x, y;
	(void)st;
	assert_non_null(mkdtemp(dir));
	snprintf(path, sizeof path, "%s/grid.ply", dir);
	assert_non_null(f = fopen(path, "wb"));
	fprintf(f, "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
	           "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n",
	        G * G, 2 * (G - 1) * (G - 1));
	for (y = 0; y < G; y++)
		for (x = 0; x < G; x++) {
			float v[3] = {(float)x, (float)y, (float)((x * 7 + y * 3) % 5)};
			fwrite(v, sizeof v, 1, f);
		}
	for (y = 0; y < G - 1; y++)
		for (x = 0; x < G - 1; x++) {
			int32_t a = y * G + x, t1[3] = {a, a + 1, a + G}, t2[3] = {a + 1, a + G + 1, a + G};
			fputc(3, f);
			fwrite(t1, sizeof t1, 1, f);
			fputc(3, f);
			fwrite(t2, sizeof t2, 1, f);
		}
	fclose(f);
	OK(sg_model_load(scene, path, NULL, &n, &inf));
	assert_int_equal(inf.triangles, 2 * (G - 1) * (G - 1));
	unlink(path);
	assert_int_equal(rmdir(dir), 0);
}

/* Normalising must give finite, non-zero state: coordinates of +-3e38
 * overflowed the float extent (scale 0), a denormal extent made the
 * scale inf (found by fuzz_model). */
static void test_normalise_extremes(void **st)
{
	char dir[] = "/tmp/sgmodelXXXXXX", path[256];
	const char *huge = "v -3e38 -3e38 0\nv 3e38 -3e38 0\nv 0 3e38 0\nf 1 2 3\n";
	const char *tiny = "v 0 0 0\nv 1e-44 0 0\nv 0 1e-44 0\nf 1 2 3\n";
	uint64_t before, after;
	sg_bounds b;
	float m[16];
	sg_node n;
	int k;
	(void)st;
	assert_non_null(mkdtemp(dir));
	snprintf(path, sizeof path, "%s/huge.obj", dir);
	write_file(path, huge, strlen(huge));
	OK(sg_model_load(scene, path, NULL, &n, NULL));
	OK(sg_node_get_local_matrix(scene, n, m));
	for (k = 0; k < 16; k++)
		assert_true(isfinite(m[k]));
	assert_true(m[0] > 0);
	OK(sg_node_get_bounds(scene, n, &b));
	for (k = 0; k < 3; k++)
		assert_true(isfinite(b.min[k]) && isfinite(b.max[k]));
	snprintf(path, sizeof path, "%s/tiny.obj", dir);
	write_file(path, tiny, strlen(tiny));
	counts(&before);
	assert_int_equal(sg_model_load(scene, path, NULL, &n, NULL), SG_EIO);
	assert_non_null(strstr(sg_errmsg(), "scaled"));
	counts(&after);
	assert_int_equal(before, after);
	unlink(path);
	snprintf(path, sizeof path, "%s/huge.obj", dir);
	unlink(path);
	assert_int_equal(rmdir(dir), 0);
}

/* A load right after sg_scene_create, and one while the reclaimer frees
 * what the last transaction superseded.  The child is a fork of this
 * process; under GCC 12's ASan (no fork handlers in its allocator) a fork
 * that caught the reclaimer inside malloc left the child waiting for ever
 * on a lock (CI: "Assimp took more than 120 s"; here about 1 load in 300
 * on a loaded 2-core machine).  The fork gate keeps the reclaimer out of
 * the allocator at the fork.  The chance of catching it is small per
 * load, so this is a guard, not the proof (six runs of it without the gate
 * all passed; tsan/README.md has the measurement that shows the gate
 * works): none of many loads may fail, each within a deadline short
 * enough to tell a hang from a slow load. */
static void test_loads_beside_the_reclaimer(void **st)
{
	sg_model_options o;
	sg_node n, k[256];
	int i, j;
	(void)st;
	sg_model_options_default(&o);
	o.limits.seconds = 20;
	for (i = 0; i < 120; i++) {
		sg_scene *s;
		OK(sg_scene_create(NULL, &s));
		if (sg_model_load(s, MODELS "/OBJ/box.obj", &o, &n, NULL) != SG_OK)
			fail_msg("load %d right after create: %s", i, sg_errmsg());
		if (i % 4) { /* the new thread's first steps are the wider window */
			OK(sg_scene_destroy(s));
			continue;
		}
		OK(sg_txn_begin(s));
		for (j = 0; j < 256; j++)
			OK(sg_node_create(s, &k[j]));
		OK(sg_txn_commit(s));
		OK(sg_txn_begin(s));
		for (j = 0; j < 256; j++)
			OK(sg_node_destroy(s, k[j]));
		OK(sg_txn_commit(s));
		if (sg_model_load(s, MODELS "/OBJ/box.obj", &o, &n, NULL) != SG_OK)
			fail_msg("load %d beside the reclaimer: %s", i, sg_errmsg());
		OK(sg_scene_destroy(s));
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_formats),
		cmocka_unit_test(test_lod_levels_simplify),
		cmocka_unit_test(test_renders),
		cmocka_unit_test(test_bad_files_create_nothing),
		cmocka_unit_test(test_not_regular_files),
		cmocka_unit_test(test_declared_counts_bounded),
		cmocka_unit_test(test_assimp_failures_contained),
		cmocka_unit_test(test_large_model_loads),
		cmocka_unit_test(test_normalise_extremes),
		cmocka_unit_test(test_loads_beside_the_reclaimer),
	};
	return cmocka_run_group_tests(tests, sgt_group_setup, sgt_group_teardown);
}
