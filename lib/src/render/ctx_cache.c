/*
 * ctx_cache.c — the context cache (paper 4.1, 4.3): per pipe, the GL
 * objects retained for primitives and textures, in tables indexed by slot.
 *
 * Runs with the pipe's context current, in the one thread that owns it.
 * An entry holds the context cache key it was built from; a draw whose
 * primitive carries another key rebuilds it (paper 4.3: the key is the
 * core's, compared here only).  Objects destroyed in the graph are deleted
 * here later, in this context, from the deletion queue the reclaimer fills,
 * a bounded number per frame.  The cache never holds another context's
 * names.
 */
#include <stdlib.h>

#include "platform.h"
#include "render.h"

static const GLenum gl_mode[SG_PRIM_TYPE_COUNT] = {
	[SG_POINTS] = GL_POINTS,
	[SG_LINES] = GL_LINES,
	[SG_LINE_STRIP] = GL_LINE_STRIP,
	[SG_TRIANGLES] = GL_TRIANGLES,
	[SG_TRIANGLE_STRIP] = GL_TRIANGLE_STRIP,
	[SG_INDEXED_TRIANGLES] = GL_TRIANGLES,
	[SG_QUADS] = GL_QUADS,
};

/* The highest name generated, so that teardown can check that none is
 * left (sgi_gl_names_alive); GL hands names out from 1 upwards. */
static void note_name(struct sg_pipe *p, uint32_t name)
{
	if (name > p->max_name)
		p->max_name = name;
}

uint32_t sgi_gl_names_alive(struct sg_pipe *p)
{
	uint32_t n = 0, i;
	for (i = 1; i <= p->max_name; i++)
		n += p->glf->IsList(i) + p->glf->IsBuffer(i) + p->glf->IsTexture(i);
	return n;
}

static int grow_cache(void **tab, uint32_t *n, uint32_t need, size_t elem)
{
	uint32_t nn = *n ? *n : 256;
	void *nt;
	if (need < *n)
		return 0;
	while (nn <= need)
		nn *= 2;
	if (!(nt = sgi_realloc(*tab, (size_t)nn * elem)))
		return -1;
	memset((char *)nt + (size_t)*n * elem, 0, (size_t)(nn - *n) * elem);
	*tab = nt;
	*n = nn;
	return 0;
}

static void prim_delete(struct sg_pipe *p, struct sgi_cache_prim *c)
{
	int i;
	if (!c->key)
		return;
	if (c->list)
		p->glf->DeleteLists(c->list, 1);
	for (i = 0; i < SG_ATTR_COUNT; i++)
		if (c->buf[i])
			p->glf->DeleteBuffers(1, &c->buf[i]);
	memset(c, 0, sizeof *c);
	sgi_stat_add(p, deletions, 1);
	sgi_stat_add(p, gl_alive, -1);
}

static void tex_delete(struct sg_pipe *p, struct sgi_cache_tex *c)
{
	if (!c->key_id)
		return;
	p->glf->DeleteTextures(1, &c->name);
	if (p->gl.tex_name == c->name)
		p->gl.tex_name = 0;
	memset(c, 0, sizeof *c);
	sgi_stat_add(p, deletions, 1);
	sgi_stat_add(p, gl_alive, -1);
}

/* A primitive drawable as given?  Counts must agree; indices in range. */
static int prim_valid(const struct sgi_prim_ver *pv, uint32_t *count)
{
	uint32_t nv = pv->a[SG_ATTR_POSITION]->count, i;
	for (i = SG_ATTR_NORMAL; i <= SG_ATTR_TEXCOORD; i++)
		if (pv->a[i] && pv->a[i]->count != nv)
			return 0;
	if (pv->type == SG_INDEXED_TRIANGLES) {
		const struct sgi_blob *ix = pv->a[SG_ATTR_INDEX];
		if (!ix)
			return 0;
		for (i = 0; i < ix->count; i++)
			if (((const uint32_t *)ix->data)[i] >= nv)
				return 0;
		*count = ix->count;
	} else
		*count = nv;
	return 1;
}

static void client_arrays(struct sg_pipe *p, const struct sgi_prim_ver *pv, const struct sgi_cache_prim *c, int buffers)
{
	static const GLint comps[SG_ATTR_COUNT] = {3, 3, 4, 2, 1};
	int i;
	for (i = 0; i < SG_ATTR_INDEX; i++) {
		const void *ptr;
		if (!pv->a[i]) {
			switch (i) {
			case SG_ATTR_NORMAL: p->glf->DisableClientState(GL_NORMAL_ARRAY); break;
			case SG_ATTR_COLOR: p->glf->DisableClientState(GL_COLOR_ARRAY); break;
			case SG_ATTR_TEXCOORD: p->glf->DisableClientState(GL_TEXTURE_COORD_ARRAY); break;
			}
			continue;
		}
		if (buffers)
			p->glf->BindBuffer(GL_ARRAY_BUFFER, c->buf[i]);
		ptr = buffers ? NULL : pv->a[i]->data;
		switch (i) {
		case SG_ATTR_POSITION:
			p->glf->EnableClientState(GL_VERTEX_ARRAY);
			p->glf->VertexPointer(comps[i], GL_FLOAT, 0, ptr);
			break;
		case SG_ATTR_NORMAL:
			p->glf->EnableClientState(GL_NORMAL_ARRAY);
			p->glf->NormalPointer(GL_FLOAT, 0, ptr);
			break;
		case SG_ATTR_COLOR:
			p->glf->EnableClientState(GL_COLOR_ARRAY);
			p->glf->ColorPointer(comps[i], GL_FLOAT, 0, ptr);
			break;
		case SG_ATTR_TEXCOORD:
			p->glf->EnableClientState(GL_TEXTURE_COORD_ARRAY);
			p->glf->TexCoordPointer(comps[i], GL_FLOAT, 0, ptr);
			break;
		}
	}
	if (buffers)
		p->glf->BindBuffer(GL_ARRAY_BUFFER, 0);
}

static void draw_arrays(struct sg_pipe *p, const struct sgi_prim_ver *pv, const struct sgi_cache_prim *c, int buffers)
{
	GLenum mode = gl_mode[pv->type];
	if (pv->type == SG_INDEXED_TRIANGLES) {
		if (buffers) {
			p->glf->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, c->buf[SG_ATTR_INDEX]);
			p->glf->DrawElements(mode, (GLsizei)c->count, GL_UNSIGNED_INT, NULL);
			p->glf->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
		} else
			p->glf->DrawElements(mode, (GLsizei)c->count, GL_UNSIGNED_INT, pv->a[SG_ATTR_INDEX]->data);
	} else
		p->glf->DrawArrays(mode, 0, (GLsizei)c->count);
}

static int prim_build(struct sg_pipe *p, struct sgi_cache_prim *c, const struct sgi_prim_ver *pv)
{
	int buffers = p->cfg.retained == SG_RETAINED_BUFFERS, i;
	uint32_t count;
	if (!prim_valid(pv, &count))
		return -1;
	memset(c, 0, sizeof *c);
	c->count = count;
	c->mode = (uint8_t)p->cfg.retained;
	for (i = 0; i < SG_ATTR_COUNT; i++)
		c->has[i] = pv->a[i] != NULL;
	if (buffers) {
		for (i = 0; i < SG_ATTR_COUNT; i++) {
			const struct sgi_blob *b = pv->a[i];
			GLenum target = i == SG_ATTR_INDEX ? GL_ELEMENT_ARRAY_BUFFER : GL_ARRAY_BUFFER;
			if (!b || (i == SG_ATTR_INDEX && pv->type != SG_INDEXED_TRIANGLES))
				continue;
			p->glf->GenBuffers(1, &c->buf[i]);
			note_name(p, c->buf[i]);
			p->glf->BindBuffer(target, c->buf[i]);
			p->glf->BufferData(target, (GLsizeiptr)b->count * b->elem, b->data, GL_STATIC_DRAW);
			p->glf->BindBuffer(target, 0);
		}
	} else {
		c->list = p->glf->GenLists(1);
		if (!c->list)
			return -1;
		note_name(p, c->list);
		client_arrays(p, pv, c, 0);
		p->glf->NewList(c->list, GL_COMPILE);
		draw_arrays(p, pv, c, 0);
		p->glf->EndList();
	}
	c->key = pv->key;
	c->gen = pv->v.gen;
	if (p->glf->GetError() != GL_NO_ERROR) {
		prim_delete(p, c);
		return -1;
	}
	return 0;
}

void sgi_cache_tex_bind(struct sg_pipe *p, const struct sgi_tex_ver *tv, uint32_t slot)
{
	struct sgi_cache_tex *c;
	if (!tv) {
		if (p->gl.texture) {
			p->glf->Disable(GL_TEXTURE_2D);
			p->gl.texture = 0;
		}
		return;
	}
	if (grow_cache((void **)&p->tc, &p->ntc, slot, sizeof *p->tc)) {
		sgi_stat_add(p, errors, 1);
		return;
	}
	c = &p->tc[slot];
	if (!sgi_cache_key_matches(c->key_id, c->gen, tv->key_id, tv->v.gen)) {
		tex_delete(p, c);
		p->glf->GenTextures(1, &c->name);
		note_name(p, c->name);
		c->key_id = tv->key_id;
		c->gen = tv->v.gen;
		c->key_data = 0;
		sgi_stat_add(p, gl_alive, 1);
	}
	p->glf->BindTexture(GL_TEXTURE_2D, c->name);
	p->gl.tex_name = c->name;
	if (!sgi_cache_key_matches(c->key_data, c->gen, tv->key_data, tv->v.gen)) {
		/* Same texture object, new texels or parameters. */
		const sg_texture_params *tp = &tv->params;
		GLint minf = tp->mipmap ? (tp->min_filter == SG_FILTER_LINEAR ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_NEAREST)
		                        : (tp->min_filter == SG_FILTER_LINEAR ? GL_LINEAR : GL_NEAREST);
		p->glf->TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, tv->width, tv->height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
		             tv->texels->data);
		if (tp->mipmap)
			p->glf->GenerateMipmap(GL_TEXTURE_2D);
		p->glf->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, minf);
		p->glf->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, tp->mag_filter == SG_FILTER_LINEAR ? GL_LINEAR : GL_NEAREST);
		p->glf->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, tp->wrap_s == SG_WRAP_CLAMP ? GL_CLAMP_TO_EDGE : GL_REPEAT);
		p->glf->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, tp->wrap_t == SG_WRAP_CLAMP ? GL_CLAMP_TO_EDGE : GL_REPEAT);
		p->glf->TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
		c->key_data = tv->key_data;
		sgi_stat_add(p, rebuilds, 1);
	}
	if (p->gl.texture != 1) { /* off, or unknown after a callback */
		p->glf->Enable(GL_TEXTURE_2D);
		p->gl.texture = 1;
	}
}

struct sgi_cache_prim *sgi_cache_prim_get(struct sg_pipe *p, uint32_t slot, const struct sgi_prim_ver *pv)
{
	struct sgi_cache_prim *c;
	if (grow_cache((void **)&p->pc, &p->npc, slot, sizeof *p->pc)) {
		sgi_stat_add(p, errors, 1);
		return NULL;
	}
	c = &p->pc[slot];
	if (!sgi_cache_key_matches(c->key, c->gen, pv->key, pv->v.gen) || c->mode != p->cfg.retained) {
		/* Stale (paper 4.3): the object changed since we built it. */
		prim_delete(p, c);
		if (prim_build(p, c, pv) != 0) {
			sgi_stat_add(p, errors, 1);
			return NULL;
		}
		sgi_stat_add(p, rebuilds, 1);
		sgi_stat_add(p, gl_alive, 1);
	} else
		sgi_stat_add(p, cache_hits, 1);
	return c;
}

void sgi_cache_prim_call(struct sg_pipe *p, const struct sgi_cache_prim *c, const struct sgi_prim_ver *pv)
{
	if (c->list)
		p->glf->CallList(c->list);
	else {
		client_arrays(p, pv, c, 1);
		draw_arrays(p, pv, c, 1);
	}
}

void sgi_exec_drain(struct sg_pipe *p)
{
	int budget = p->cfg.delete_budget;
	pthread_mutex_lock(&p->delq_mtx);
	while (p->ndelq && budget-- > 0) {
		struct sgi_delq_item it = p->delq[--p->ndelq];
		pthread_mutex_unlock(&p->delq_mtx);
		if (it.kind == SGI_K_PRIM && it.idx < p->npc && p->pc[it.idx].key && p->pc[it.idx].gen == it.gen)
			prim_delete(p, &p->pc[it.idx]);
		else if (it.kind == SGI_K_TEX && it.idx < p->ntc && p->tc[it.idx].key_id && p->tc[it.idx].gen == it.gen)
			tex_delete(p, &p->tc[it.idx]);
		pthread_mutex_lock(&p->delq_mtx);
	}
	pthread_mutex_unlock(&p->delq_mtx);
}

void sgi_gl_delete_all(struct sg_pipe *p)
{
	uint32_t i;
	for (i = 0; i < p->npc; i++)
		prim_delete(p, &p->pc[i]);
	for (i = 0; i < p->ntc; i++)
		tex_delete(p, &p->tc[i]);
	sgi_free(p->pc);
	sgi_free(p->tc);
	p->pc = NULL;
	p->tc = NULL;
	p->npc = p->ntc = 0;
}
