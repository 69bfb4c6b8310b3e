/*
 * fuzz_api.c — libFuzzer target: input bytes become a sequence of public
 * calls on one scene — creation, destruction, topology (cycles included),
 * attribute edits with arbitrary values, transactions, merges, locks,
 * frames and picks on a small pipe — with valid, stale, destroyed and
 * made-up handles and out-of-range enums and sizes.  Every call must
 * answer a known status; the graph's invariants must hold after each call;
 * ASan, UBSan and LeakSanitizer watch the rest.
 *
 *   build:  cmake --preset fuzz-mutex && cmake --build --preset fuzz-mutex --target fuzz_api
 *   run:    scripts/fuzz [SECONDS]      (corpus: tests/fuzz/corpus)
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sg/sg.h"

#define NN 12
#define NP 6
#define NT 3

struct in { const uint8_t *d; size_t n, i; };

static uint8_t u8(struct in *in) { return in->i < in->n ? in->d[in->i++] : 0; }
static uint32_t u32(struct in *in)
{
	uint32_t v = 0;
	int k;
	for (k = 0; k < 4; k++)
		v = v << 8 | u8(in);
	return v;
}
static float f32(struct in *in)
{
	/* Mostly small finite values, sometimes the awkward ones. */
	uint8_t k = u8(in);
	switch (k % 16) {
	case 0: return NAN;
	case 1: return INFINITY;
	case 2: return -0.0f;
	case 3: return 1e30f;
	default: return ((float)(int8_t)u8(in)) / 16.0f;
	}
}

static sg_node nodes[NN];
static sg_prim prims[NP];
static sg_texture texs[NT];

static sg_node node(struct in *in)
{
	uint8_t b = u8(in);
	if (b < 230)
		return nodes[b % NN];
	return (sg_node){(uint64_t)u32(in) << 32 | u32(in)}; /* made up */
}
static sg_prim prim(struct in *in)
{
	uint8_t b = u8(in);
	return b < 230 ? prims[b % NP] : (sg_prim){(uint64_t)u32(in) * 0x9E3779B97F4A7C15ull};
}
static sg_texture tex(struct in *in)
{
	uint8_t b = u8(in);
	return b < 230 ? texs[b % NT] : (sg_texture){u32(in)};
}

/* A borrowed array's free function (sg/prim.h). */
static void free_borrowed(void *data, void *arg)
{
	(void)arg;
	free(data);
}

static void check_status(sg_status s)
{
	if ((int)s < 0 || s >= SG_STATUS_COUNT) {
		fprintf(stderr, "unknown status %d\n", (int)s);
		abort();
	}
	if (s != SG_OK && !sg_errmsg()[0]) {
		fprintf(stderr, "status %d without a message\n", (int)s);
		abort();
	}
}

/* Links agree: every child of a live node lists it as a parent. */
static void check_graph(sg_scene *s)
{
	int i;
	if (sg_read_begin(s) != SG_OK)
		return; /* inside a transaction: checked after it */
	for (i = 0; i < NN; i++) {
		sg_node kids[64], par[64];
		size_t nk, np, k, j;
		if (sg_node_get_children(s, nodes[i], kids, 64, &nk) != SG_OK)
			continue;
		for (k = 0; k < nk && k < 64; k++) {
			int found = 0;
			if (sg_node_get_parents(s, kids[k], par, 64, &np) != SG_OK) {
				fprintf(stderr, "a child of a live node is stale\n");
				abort();
			}
			for (j = 0; j < np && j < 64; j++)
				found |= par[j].id == nodes[i].id;
			if (!found) {
				fprintf(stderr, "child does not list its parent\n");
				abort();
			}
		}
	}
	sg_read_end(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct in in = {data, size, 0};
	sg_scene_config cfg;
	sg_scene *s;
	sg_pipe *pipe = NULL;
	int locks[NN] = {0}, sublocks[NN] = {0}, steps = 0, i;
	sg_scene_config_default(&cfg);
	cfg.nodes.initial = 8; /* small pools: growth and exhaustion paths */
	cfg.nodes.block = 8;
	cfg.nodes.max = 64;
	cfg.prims.initial = 4;
	cfg.prims.block = 4;
	cfg.prims.max = 16;
	cfg.prims.grow = size & 1;
	int frames = size > 0 && (data[0] & 3) == 0; /* a pipe costs a context: a quarter of the inputs */
	if (sg_scene_create(&cfg, &s) != SG_OK)
		return 0;
	memset(nodes, 0, sizeof nodes);
	memset(prims, 0, sizeof prims);
	memset(texs, 0, sizeof texs);
	while (in.i < in.n && steps++ < 400) {
		uint8_t op = u8(&in);
		sg_status st = SG_OK;
		switch (op % 32) {
		case 0: st = sg_node_create(s, &nodes[u8(&in) % NN]); break;
		case 1: st = sg_node_destroy(s, node(&in)); break;
		case 2: st = sg_node_add_child(s, node(&in), node(&in)); break;
		case 3: st = sg_node_remove_child(s, node(&in), node(&in)); break;
		case 4: st = sg_node_add_prim(s, node(&in), prim(&in)); break;
		case 5: st = sg_node_remove_prim(s, node(&in), prim(&in)); break;
		case 6: st = sg_node_merge(s, node(&in), node(&in)); break;
		case 7: {
			float t[3] = {f32(&in), f32(&in), f32(&in)};
			st = sg_node_set_translate(s, node(&in), t);
			break;
		}
		case 8: {
			float m[16];
			for (i = 0; i < 16; i++)
				m[i] = f32(&in);
			st = sg_node_set_matrix(s, node(&in), m);
			break;
		}
		case 9: {
			float ax[3] = {f32(&in), f32(&in), f32(&in)}, sc[3] = {f32(&in), f32(&in), f32(&in)};
			sg_node n = node(&in);
			st = sg_node_set_rotate(s, n, f32(&in), ax);
			check_status(st);
			st = sg_node_set_scale(s, n, sc);
			break;
		}
		case 10: st = sg_node_set_mask(s, node(&in), u32(&in)); break;
		case 11: st = sg_node_set_switch(s, node(&in), (int)(int8_t)u8(&in)); break;
		case 12: {
			float t[8];
			int c = (int)(int8_t)u8(&in);
			for (i = 0; i < 8; i++)
				t[i] = f32(&in) + (float)i;
			st = sg_node_set_lod(s, node(&in), (sg_lod_mode)(u8(&in) % 3), t, c);
			break;
		}
		case 13: {
			char name[80];
			size_t len = u8(&in) % 80;
			for (i = 0; i < (int)len; i++)
				name[i] = (char)(u8(&in) | 1);
			name[len < 80 ? len : 79] = 0;
			st = sg_node_set_name(s, node(&in), name);
			break;
		}
		case 14: {
			sg_props pr;
			memset(&pr, 0, sizeof pr);
			pr.set = u32(&in);
			pr.opacity = f32(&in);
			pr.diffuse[0] = f32(&in);
			pr.shininess = f32(&in);
			pr.line_width = f32(&in);
			pr.point_size = f32(&in);
			pr.shading = (sg_shading)(u8(&in) % 3);
			st = sg_node_set_props(s, node(&in), &pr);
			break;
		}
		case 15: st = sg_prim_create(s, (sg_prim_type)(u8(&in) % 9), &prims[u8(&in) % NP]); break;
		case 16: {
			float buf[64 * 4];
			uint32_t count = u8(&in) % 64, k;
			sg_attrib a = (sg_attrib)(u8(&in) % 6);
			for (k = 0; k < count * 4; k++)
				buf[k] = a == SG_ATTR_INDEX ? 0 : f32(&in);
			if (a == SG_ATTR_INDEX)
				for (k = 0; k < count; k++)
					((uint32_t *)buf)[k] = u8(&in) % 40;
			{
				/* A borrowed array outlives this frame (sg/prim.h): a
				 * heap copy the library frees; mode 2 is refused. */
				sg_data_mode mode = (sg_data_mode)(u8(&in) % 3);
				void *data = count ? buf : NULL;
				if (mode == SG_BORROW && count) {
					if (!(data = malloc(sizeof buf)))
						break;
					memcpy(data, buf, sizeof buf);
				}
				st = sg_prim_set_array(s, prim(&in), a, data, count, mode,
				                       mode == SG_BORROW && count ? free_borrowed : NULL, NULL);
			}
			break;
		}
		case 17: {
			float buf[16 * 4];
			uint32_t first = u8(&in) % 40, count = u8(&in) % 16, k;
			for (k = 0; k < 16 * 4; k++)
				buf[k] = f32(&in);
			st = sg_prim_edit_array(s, prim(&in), (sg_attrib)(u8(&in) % 6), first, buf, count);
			break;
		}
		case 18: st = sg_prim_destroy(s, prim(&in)); break;
		case 19: {
			unsigned char px[8 * 8 * 4];
			int w = (int)(u8(&in) % 10) - 1, h = (int)(u8(&in) % 10) - 1;
			memset(px, u8(&in), sizeof px);
			if (w > 8 || h > 8)
				w = h = 8;
			st = sg_texture_create(s, w, h, px, SG_COPY, NULL, NULL, &texs[u8(&in) % NT]);
			break;
		}
		case 20: st = sg_texture_destroy(s, tex(&in)); break;
		case 21: st = sg_prim_set_texture(s, prim(&in), tex(&in)); break;
		case 22: st = sg_txn_begin(s); break;
		case 23: st = sg_txn_commit(s); break;
		case 24: st = sg_txn_abort(s); break;
		case 25: {
			uint8_t k = u8(&in) % NN;
			if (u8(&in) & 1) {
				if ((st = sg_node_trylock(s, nodes[k])) == SG_OK)
					locks[k]++;
			} else if (locks[k] && (st = sg_node_unlock(s, nodes[k])) == SG_OK)
				locks[k]--;
			break;
		}
		case 26: {
			uint8_t k = u8(&in) % NN;
			if (u8(&in) & 1) {
				if ((st = sg_subtree_trylock(s, nodes[k])) == SG_OK)
					sublocks[k]++;
			} else if (sublocks[k] && (st = sg_subtree_unlock(s, nodes[k])) == SG_OK)
				sublocks[k]--;
			break;
		}
		case 27: {
			sg_camera3d c;
			memset(&c, 0, sizeof c);
			c.eye[2] = f32(&in) + 5;
			c.up[1] = 1;
			c.fovy_deg = 45;
			c.znear = 0.1f;
			c.zfar = 100;
			c.projection = (sg_projection)(u8(&in) % 3);
			c.ortho_height = f32(&in);
			st = sg_node_set_camera3d(s, node(&in), &c);
			break;
		}
		case 28:
		case 29: {
			/* A frame on a tiny pipe: the renderer meets whatever the
			 * graph holds now (malformed primitives included). */
			if (sg_txn_active(s) || !frames)
				break;
			if (!pipe) {
				sg_pipe_config pc;
				sg_pipe_config_default(&pc, 16, 16);
				pc.mode = (sg_mode)(u8(&in) % 4);
				pc.retained = (sg_retained)(u8(&in) % 2);
				pc.stereo = (sg_stereo)(u8(&in) % 3);
				if (sg_pipe_create(s, &pc, &pipe) != SG_OK)
					pipe = NULL;
			}
			if (pipe) {
				st = sg_pipe_frame(pipe, node(&in));
				if (op % 32 == 29 && st == SG_OK) {
					sg_pick_hit hits[4];
					size_t n;
					check_status(sg_pipe_pick_all(pipe, node(&in), u8(&in) % 16, u8(&in) % 16, hits, 4, &n));
				}
			}
			break;
		}
		case 30: {
			sg_bounds b;
			uint64_t key;
			check_status(sg_node_get_bounds(s, node(&in), &b));
			st = sg_prim_get_key(s, prim(&in), &key);
			break;
		}
		case 31:
			if (!sg_txn_active(s))
				check_graph(s);
			break;
		}
		check_status(st);
	}
	/* Leave nothing behind: the transaction, the locks, the pipe, the scene. */
	if (sg_txn_active(s))
		sg_txn_abort(s);
	for (i = 0; i < NN; i++) {
		while (locks[i]-- > 0)
			sg_node_unlock(s, nodes[i]);
		while (sublocks[i]-- > 0)
			sg_subtree_unlock(s, nodes[i]);
	}
	check_graph(s);
	if (pipe && sg_pipe_destroy(pipe) != SG_OK)
		abort();
	if (sg_scene_destroy(s) != SG_OK)
		abort();
	return 0;
}
