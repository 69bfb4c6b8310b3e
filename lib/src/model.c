/*
 * model.c — model files through Assimp, levels of detail through
 * meshoptimizer.  See sg/model.h for what is built.
 *
 * The file is imported before any writer work (no lock is held while
 * Assimp parses); the scene objects are then created in one transaction,
 * so a failure anywhere creates nothing.
 */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <float.h>
#include <math.h>
#include <meshoptimizer.h>
#include <stdio.h>
#include <stdlib.h>

#include "internal.h"
#include "sg/model.h"

void sg_model_options_default(sg_model_options *o)
{
	if (!o)
		return;
	o->lod_levels = 1;
	o->lod_ratio = 0.25f;
	o->lod_pixels[0] = 240;
	o->lod_pixels[1] = 80;
	o->lod_pixels[2] = 24;
	o->size = 1;
}

struct mesh {
	float *pos, *nrm;   /* nv * 3 */
	uint32_t nv;
	uint32_t *idx[SG_MODEL_MAX_LODS];
	uint32_t ni[SG_MODEL_MAX_LODS];
	float colour[4];
};

static void meshes_free(struct mesh *m, unsigned n)
{
	unsigned i, k;
	for (i = 0; m && i < n; i++) {
		sg_free(m[i].pos);
		sg_free(m[i].nrm);
		for (k = 0; k < SG_MODEL_MAX_LODS; k++)
			sg_free(m[i].idx[k]);
	}
	sg_free(m);
}

/* Copies the triangle meshes out of Assimp's scene; 0 meshes is an error. */
static sg_status extract(const struct aiScene *sc, const sg_model_options *o, struct mesh **out, unsigned *count,
                         sg_model_info *info)
{
	struct mesh *m;
	unsigned i, n = 0, k;
	if (!(m = sg_calloc(sc->mNumMeshes ? sc->mNumMeshes : 1, sizeof *m)))
		return sg_err(SG_ENOMEM, "sg_model_load");
	for (i = 0; i < 3; i++) {
		info->min[i] = FLT_MAX;
		info->max[i] = -FLT_MAX;
	}
	for (i = 0; i < sc->mNumMeshes; i++) {
		const struct aiMesh *am = sc->mMeshes[i];
		struct mesh *me = &m[n];
		unsigned f, v, ni = 0;
		struct aiColor4D c = {0.8f, 0.8f, 0.8f, 1};
		if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || !am->mNumVertices || !am->mNormals)
			continue;
		me->nv = am->mNumVertices;
		me->pos = sg_malloc((size_t)me->nv * 3 * sizeof(float));
		me->nrm = sg_malloc((size_t)me->nv * 3 * sizeof(float));
		me->idx[0] = sg_malloc((size_t)am->mNumFaces * 3 * sizeof(uint32_t));
		if (!me->pos || !me->nrm || !me->idx[0]) {
			meshes_free(m, n + 1);
			return sg_err(SG_ENOMEM, "sg_model_load");
		}
		for (v = 0; v < me->nv; v++) {
			const float p[3] = {am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z};
			const float nn[3] = {am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z};
			for (k = 0; k < 3; k++) {
				if (!isfinite(p[k]) || !isfinite(nn[k])) {
					meshes_free(m, n + 1);
					return sg_err(SG_EIO, "sg_model_load: mesh %u has non-finite vertices", i);
				}
				me->pos[3 * v + k] = p[k];
				me->nrm[3 * v + k] = nn[k];
				if (p[k] < info->min[k])
					info->min[k] = p[k];
				if (p[k] > info->max[k])
					info->max[k] = p[k];
			}
		}
		for (f = 0; f < am->mNumFaces; f++) {
			const struct aiFace *af = &am->mFaces[f];
			if (af->mNumIndices != 3)
				continue; /* points and lines of a mixed mesh */
			for (k = 0; k < 3; k++) {
				if (af->mIndices[k] >= me->nv) {
					meshes_free(m, n + 1);
					return sg_err(SG_EIO, "sg_model_load: mesh %u has an index out of range", i);
				}
				me->idx[0][ni++] = af->mIndices[k];
			}
		}
		if (!ni) {
			sg_free(me->pos);
			sg_free(me->nrm);
			sg_free(me->idx[0]);
			memset(me, 0, sizeof *me);
			continue;
		}
		me->ni[0] = ni;
		if (am->mMaterialIndex < sc->mNumMaterials)
			aiGetMaterialColor(sc->mMaterials[am->mMaterialIndex], AI_MATKEY_COLOR_DIFFUSE, &c);
		me->colour[0] = c.r;
		me->colour[1] = c.g;
		me->colour[2] = c.b;
		me->colour[3] = 1;
		/* Coarser levels: meshoptimizer keeps the shape while dropping
		 * triangles; the vertex arrays are shared between levels. */
		for (k = 1; k < (unsigned)o->lod_levels; k++) {
			size_t target = (size_t)((float)me->ni[k - 1] * o->lod_ratio) / 3 * 3;
			if (!(me->idx[k] = sg_malloc((size_t)me->ni[k - 1] * sizeof(uint32_t)))) {
				meshes_free(m, n + 1);
				return sg_err(SG_ENOMEM, "sg_model_load");
			}
			if (target < 3)
				target = 3;
			me->ni[k] = (uint32_t)meshopt_simplify(me->idx[k], me->idx[k - 1], me->ni[k - 1], me->pos, me->nv,
			                                       3 * sizeof(float), target, 0.05f, 0, NULL);
			if (me->ni[k] == 0) { /* nothing left: keep the previous level */
				memcpy(me->idx[k], me->idx[k - 1], (size_t)me->ni[k - 1] * sizeof(uint32_t));
				me->ni[k] = me->ni[k - 1];
			}
		}
		info->vertices += me->nv;
		info->triangles += ni / 3;
		for (k = 0; k < (unsigned)o->lod_levels; k++)
			info->lod_triangles[k] += me->ni[k] / 3;
		n++;
	}
	if (!n) {
		sg_free(m);
		return sg_err(SG_EIO, "sg_model_load: the file holds no triangle mesh with normals");
	}
	info->meshes = n;
	*out = m;
	*count = n;
	return SG_OK;
}

/*
 * Assimp 5.2.5 loops for ever on a binary PLY file whose body is shorter
 * than its header declares (measured: a cube cut to a third of its size).
 * Before handing such a file over, check that the body can hold every
 * element the header declares, counting a list at its smallest (no
 * entries).  Returns SG_OK for anything that is not a binary PLY.
 */
static sg_status ply_guard(const char *path)
{
	static const struct { const char *name; int size; } types[] = {
		{"char", 1}, {"uchar", 1}, {"int8", 1}, {"uint8", 1}, {"short", 2}, {"ushort", 2},
		{"int16", 2}, {"uint16", 2}, {"int", 4}, {"uint", 4}, {"int32", 4}, {"uint32", 4},
		{"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8},
	};
	FILE *f = fopen(path, "rb");
	char line[512];
	long long need = 0, count = 0, body;
	int binary = 0, ok = 0;
	size_t i;
	if (!f)
		return SG_OK; /* Assimp reports it */
	if (!fgets(line, sizeof line, f) || strncmp(line, "ply", 3)) {
		fclose(f);
		return SG_OK;
	}
	while (fgets(line, sizeof line, f)) {
		char a[64], b[64], c[64];
		if (!strncmp(line, "end_header", 10)) {
			ok = 1;
			break;
		}
		if (sscanf(line, "format %63s", a) == 1)
			binary = strncmp(a, "binary", 6) == 0;
		else if (sscanf(line, "element %63s %lld", a, &count) == 2) {
			if (count < 0)
				count = 0;
		} else if (sscanf(line, "property list %63s %63s %63s", a, b, c) == 3) {
			for (i = 0; i < sizeof types / sizeof types[0]; i++)
				if (!strcmp(a, types[i].name))
					need += count * types[i].size;
		} else if (sscanf(line, "property %63s %63s", a, b) == 2) {
			for (i = 0; i < sizeof types / sizeof types[0]; i++)
				if (!strcmp(a, types[i].name))
					need += count * types[i].size;
		}
	}
	body = ok ? ftell(f) : 0;
	if (ok && fseek(f, 0, SEEK_END) == 0)
		body = ftell(f) - body;
	fclose(f);
	if (!ok)
		return sg_err(SG_EIO, "sg_model_load: %s: PLY header has no end_header line", path);
	if (binary && body < need)
		return sg_err(SG_EIO, "sg_model_load: %s: binary PLY body holds %lld bytes, its header needs at least %lld",
		              path, body, need);
	return SG_OK;
}

#define TRY(x)                                      \
	do {                                        \
		if ((st = (x)) != SG_OK)            \
			goto fail;                  \
	} while (0)

static sg_status build(sg_scene *s, const struct mesh *m, unsigned n, const sg_model_options *o,
                       const sg_model_info *info, sg_node *out)
{
	sg_node top, lod = SG_NULL_NODE, level, mn;
	sg_prim p;
	sg_status st;
	unsigned i;
	int k;
	TRY(sg_node_create(s, &top));
	if (o->size > 0) {
		float ext = 0, c[3], sc[3], t[3];
		for (i = 0; i < 3; i++) {
			c[i] = 0.5f * (info->min[i] + info->max[i]);
			if (info->max[i] - info->min[i] > ext)
				ext = info->max[i] - info->min[i];
		}
		if (ext > 0) {
			for (i = 0; i < 3; i++) {
				sc[i] = o->size / ext;
				t[i] = -c[i] * sc[i];
			}
			TRY(sg_node_set_scale(s, top, sc));
			TRY(sg_node_set_translate(s, top, t));
		}
	}
	if (o->lod_levels > 1) {
		TRY(sg_node_create(s, &lod));
		TRY(sg_node_add_child(s, top, lod));
		TRY(sg_node_set_lod(s, lod, SG_LOD_PIXELS, o->lod_pixels, o->lod_levels - 1));
	}
	for (k = 0; k < o->lod_levels; k++) {
		if (lod.id) {
			TRY(sg_node_create(s, &level));
			TRY(sg_node_add_child(s, lod, level));
		} else
			level = top;
		for (i = 0; i < n; i++) {
			sg_props pr;
			memset(&pr, 0, sizeof pr);
			pr.set = SG_PROP_DIFFUSE;
			memcpy(pr.diffuse, m[i].colour, sizeof pr.diffuse);
			TRY(sg_node_create(s, &mn));
			TRY(sg_node_set_props(s, mn, &pr));
			TRY(sg_node_add_child(s, level, mn));
			TRY(sg_prim_create(s, SG_INDEXED_TRIANGLES, &p));
			TRY(sg_prim_set_array(s, p, SG_ATTR_POSITION, m[i].pos, m[i].nv, SG_COPY, NULL, NULL));
			TRY(sg_prim_set_array(s, p, SG_ATTR_NORMAL, m[i].nrm, m[i].nv, SG_COPY, NULL, NULL));
			TRY(sg_prim_set_array(s, p, SG_ATTR_INDEX, m[i].idx[k], m[i].ni[k], SG_COPY, NULL, NULL));
			TRY(sg_node_add_prim(s, mn, p));
		}
	}
	*out = top;
	return SG_OK;
fail:
	return st;
}

sg_status sg_model_load(sg_scene *s, const char *path, const sg_model_options *opts, sg_node *out,
                        sg_model_info *info)
{
	sg_model_options o;
	sg_model_info inf;
	const struct aiScene *sc;
	struct mesh *m = NULL;
	unsigned n = 0;
	int own_txn;
	sg_status st;
	if (!s || !path || !out)
		return sg_err(SG_EINVAL, "sg_model_load: NULL argument");
	if (opts)
		o = *opts;
	else
		sg_model_options_default(&o);
	if (o.lod_levels < 1 || o.lod_levels > SG_MODEL_MAX_LODS || !(o.lod_ratio > 0 && o.lod_ratio < 1) ||
	    !(o.size >= 0) || !isfinite(o.size))
		return sg_err(SG_EINVAL, "sg_model_load: lod_levels 1..%d, lod_ratio in (0,1), size >= 0",
		              SG_MODEL_MAX_LODS);
	memset(&inf, 0, sizeof inf);
	if ((st = ply_guard(path)) != SG_OK)
		return st;
	sc = aiImportFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
	                            aiProcess_PreTransformVertices | aiProcess_SortByPType |
	                            aiProcess_ValidateDataStructure | aiProcess_FindInvalidData);
	if (!sc)
		return sg_err(SG_EIO, "sg_model_load: %s: %s", path, aiGetErrorString());
	st = extract(sc, &o, &m, &n, &inf);
	aiReleaseImport(sc);
	if (st)
		return st;
	/* One transaction: all of it or nothing.  Inside the caller's own
	 * transaction the caller decides; a failure then aborts only if we
	 * opened it. */
	own_txn = !sg_txn_active(s);
	if (own_txn && (st = sg_txn_begin(s)) != SG_OK) {
		meshes_free(m, n);
		return st;
	}
	st = build(s, m, n, &o, &inf, out);
	meshes_free(m, n);
	if (own_txn) {
		if (st == SG_OK)
			st = sg_txn_commit(s);
		else
			sg_txn_abort(s);
	}
	if (st == SG_OK && info)
		*info = inf;
	return st;
}
