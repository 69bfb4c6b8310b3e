/*
 * model.c — model files through Assimp, levels of detail through
 * meshoptimizer.  See sg/model.h for what is built.
 *
 * The file is imported before any writer work (no lock is held while
 * Assimp parses); the scene objects are then created in one transaction,
 * so a failure anywhere creates nothing.
 */
#include <assimp/postprocess.h>
#include <float.h>
#include <math.h>
#include <meshoptimizer.h>
#include <stdio.h>
#include <stdlib.h>

#include "internal.h"
#include "model_io.h"
#include "sg/model.h"

void sg_model_options_default(sg_model_options *o)
{
	if (!o)
		return;
	memset(o, 0, sizeof *o); /* limits 0: the workstation defaults */
	o->lod_levels = 1;
	o->lod_ratio = 0.25f;
	o->lod_pixels[0] = 240;
	o->lod_pixels[1] = 80;
	o->lod_pixels[2] = 24;
	o->size = 1;
}

/*
 * Checks the meshes the importer sent (finite values, indices in range),
 * takes their bounds and makes the coarser levels.  A mesh left with no
 * triangle is dropped; none left is an error.
 */
static sg_status finish(struct mesh *m, unsigned *count, const sg_model_options *o, sg_model_info *info)
{
	unsigned i, j, n = 0, k;
	for (i = 0; i < 3; i++) {
		info->min[i] = FLT_MAX;
		info->max[i] = -FLT_MAX;
	}
	for (i = 0; i < *count; i++) {
		struct mesh *me = &m[i];
		uint32_t v, f;
		for (v = 0; v < 3 * me->nv; v++)
			if (!isfinite(me->pos[v]) || !isfinite(me->nrm[v]))
				return sgi_err(SG_EIO, "sg_model_load: mesh %u has non-finite vertices", i);
		for (v = 0; v < 3 * me->nv; v++) {
			if (me->pos[v] < info->min[v % 3])
				info->min[v % 3] = me->pos[v];
			if (me->pos[v] > info->max[v % 3])
				info->max[v % 3] = me->pos[v];
		}
		for (f = 0; f < me->ni[0]; f++)
			if (me->idx[0][f] >= me->nv)
				return sgi_err(SG_EIO, "sg_model_load: mesh %u has an index out of range", i);
		/* Coarser levels: meshoptimizer keeps the shape while dropping
		 * triangles; the vertex arrays are shared between levels. */
		for (k = 1; me->ni[0] && k < (unsigned)o->lod_levels; k++) {
			size_t target = (size_t)((float)me->ni[k - 1] * o->lod_ratio) / 3 * 3;
			if (!(me->idx[k] = sgi_malloc((size_t)me->ni[k - 1] * sizeof(uint32_t))))
				return sgi_err(SG_ENOMEM, "sg_model_load");
			if (target < 3)
				target = 3;
			me->ni[k] = (uint32_t)meshopt_simplify(me->idx[k], me->idx[k - 1], me->ni[k - 1], me->pos, me->nv,
			                                       3 * sizeof(float), target, 0.05f, 0, NULL);
			if (me->ni[k] == 0) { /* nothing left: keep the previous level */
				memcpy(me->idx[k], me->idx[k - 1], (size_t)me->ni[k - 1] * sizeof(uint32_t));
				me->ni[k] = me->ni[k - 1];
			}
		}
		if (!me->ni[0])
			continue;
		info->vertices += me->nv;
		info->triangles += me->ni[0] / 3;
		for (k = 0; k < (unsigned)o->lod_levels; k++)
			info->lod_triangles[k] += me->ni[k] / 3;
		n++;
	}
	if (!n)
		return sgi_err(SG_EIO, "sg_model_load: the file holds no triangle mesh with normals");
	/* Drop the empty meshes: move the others down. */
	for (i = 0, j = 0; i < *count; i++) {
		if (!m[i].ni[0]) {
			sgi_free(m[i].pos);
			sgi_free(m[i].nrm);
			for (k = 0; k < SG_MODEL_MAX_LODS; k++)
				sgi_free(m[i].idx[k]);
			continue;
		}
		m[j++] = m[i];
	}
	*count = n;
	info->meshes = n;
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
		/* In double: max - min of floats near FLT_MAX overflows float, and
		 * size / a denormal extent is inf.  A model whose normalising
		 * scale or shift would not be a finite non-zero float is refused
		 * (the library's rule: no derived state is non-finite). */
		double ext = 0, c[3], sc, t[3];
		for (i = 0; i < 3; i++) {
			c[i] = 0.5 * ((double)info->min[i] + (double)info->max[i]);
			if ((double)info->max[i] - (double)info->min[i] > ext)
				ext = (double)info->max[i] - (double)info->min[i];
		}
		if (ext > 0) {
			float fs[3], ft[3];
			sc = o->size / ext;
			for (i = 0; i < 3; i++) {
				t[i] = -c[i] * sc;
				fs[i] = (float)sc;
				ft[i] = (float)t[i];
				if (!isfinite(fs[i]) || fs[i] == 0 || !isfinite(ft[i]))
					return sgi_err(SG_EIO, "sg_model_load: extent %g cannot be scaled to size %g in float", ext,
					              (double)o->size);
			}
			TRY(sg_node_set_scale(s, top, fs));
			TRY(sg_node_set_translate(s, top, ft));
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
	struct mio io;
	struct mio_file *mf;
	struct mesh *m = NULL;
	unsigned n = 0;
	int own_txn;
	sg_status st;
	if (!s || !path || !out)
		return sgi_err(SG_EINVAL, "sg_model_load: NULL argument");
	if (opts)
		o = *opts;
	else
		sg_model_options_default(&o);
	if (o.lod_levels < 1 || o.lod_levels > SG_MODEL_MAX_LODS || !(o.lod_ratio > 0 && o.lod_ratio < 1) ||
	    !(o.size >= 0) || !isfinite(o.size))
		return sgi_err(SG_EINVAL, "sg_model_load: lod_levels 1..%d, lod_ratio in (0,1), size >= 0",
		              SG_MODEL_MAX_LODS);
	memset(&inf, 0, sizeof inf);
	/* Every byte Assimp sees comes through io: regular files only, each
	 * within the limits, the model's declared counts checked first. */
	mio_init(&io, &o.limits);
	if ((st = mio_read(&io, path, &mf)) != SG_OK || (st = mio_prescan(&io, mf)) != SG_OK) {
		mio_free(&io);
		return st;
	}
	st = mio_import(&io, path,
	                aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
	                        aiProcess_PreTransformVertices | aiProcess_SortByPType |
	                        aiProcess_ValidateDataStructure | aiProcess_FindInvalidData,
	                &m, &n);
	mio_free(&io);
	if (st == SG_OK && (st = finish(m, &n, &o, &inf)) != SG_OK)
		meshes_free(m, n);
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
