/*
 * exec.c — the render stage (paper 5) and the context cache (4.1, 4.3).
 *
 * Runs with the pipe's context current, in the one thread that owns it.
 * It executes draw lists with no scene traversal, and changes GL state only
 * where the state actually changes.  Retained objects live in per-pipe
 * tables indexed by slot: an entry holds the context cache key it was
 * built from; a draw whose primitive carries another key rebuilds it
 * (paper 4.3).  Objects destroyed in the graph are deleted here later, in
 * this context, from the deletion queue the reclaimer fills, a bounded
 * number per frame.  The cache never holds another context's names.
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

/* Render-stage counters: touched by the context's thread alone and
 * published under stats_mtx once per frame (pipe.c). */
#define stat_add(p, field, n) ((p)->rstats.field += (uint64_t)(int64_t)(n))

static void default_light(struct sg_pipe *p)
{
	static const float pos[4] = {0.3f, 0.5f, 1.0f, 0.0f}; /* eye space, towards the light */
	static const float white[4] = {1, 1, 1, 1}, black[4] = {0, 0, 0, 1};
	int i;
	p->glf->PushMatrix();
	p->glf->LoadIdentity();
	p->glf->Lightfv(GL_LIGHT0, GL_POSITION, pos);
	p->glf->Lightfv(GL_LIGHT0, GL_DIFFUSE, white);
	p->glf->Lightfv(GL_LIGHT0, GL_SPECULAR, white);
	p->glf->Lightfv(GL_LIGHT0, GL_AMBIENT, black);
	p->glf->Lightf(GL_LIGHT0, GL_SPOT_CUTOFF, 180);
	p->glf->Lightf(GL_LIGHT0, GL_CONSTANT_ATTENUATION, 1);
	p->glf->Lightf(GL_LIGHT0, GL_LINEAR_ATTENUATION, 0);
	p->glf->Lightf(GL_LIGHT0, GL_QUADRATIC_ATTENUATION, 0);
	p->glf->Enable(GL_LIGHT0);
	for (i = 1; i < SG_MAX_LIGHTS; i++)
		p->glf->Disable(GL_LIGHT0 + i);
	p->glf->PopMatrix();
}

sg_status sg_gl_init(struct sg_pipe *p)
{
	p->glf->Enable(GL_DEPTH_TEST);
	p->glf->DepthFunc(GL_LESS);
	p->glf->LightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
	p->glf->ColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
	p->glf->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
	/* Colour blends; destination alpha stays the clear alpha, so images
	 * read back are opaque where the background is. */
	p->glf->BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
	p->glf->MatrixMode(GL_MODELVIEW);
	default_light(p);
	memset(&p->gl, 0, sizeof p->gl);
	return p->glf->GetError() == GL_NO_ERROR ? SG_OK : sg_err(SG_EGL, "sg_pipe_create: GL setup failed");
}

/* ------------------------------------------------------------ state */
/*
 * Material and friends, changing only what differs from what GL has: a
 * scene of many leaves that differ in diffuse colour alone costs one
 * glMaterial and one glColor per leaf, as a hand-written program would.
 */
static void apply_props(struct sg_pipe *p, const sg_props *pr)
{
	sg_props *cur = &p->gl.cur;
	int all = !p->gl.valid;
	if (p->gl.props == pr)
		return;
	p->gl.props = pr;
#define CHANGED(f) (all || memcmp(&cur->f, &pr->f, sizeof pr->f))
	if (CHANGED(ambient))
		p->glf->Materialfv(GL_FRONT_AND_BACK, GL_AMBIENT, pr->ambient);
	if (CHANGED(diffuse) || CHANGED(opacity) || p->gl.color_dirty) {
		float d[4] = {pr->diffuse[0], pr->diffuse[1], pr->diffuse[2], pr->opacity};
		p->glf->Materialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, d);
		p->glf->Color4fv(d); /* unlit drawing uses the current colour */
		p->gl.color_dirty = 0;
	}
	if (CHANGED(specular))
		p->glf->Materialfv(GL_FRONT_AND_BACK, GL_SPECULAR, pr->specular);
	if (CHANGED(emission))
		p->glf->Materialfv(GL_FRONT_AND_BACK, GL_EMISSION, pr->emission);
	if (CHANGED(shininess))
		p->glf->Materialf(GL_FRONT_AND_BACK, GL_SHININESS, pr->shininess);
	if (CHANGED(lighting)) {
		if (pr->lighting)
			p->glf->Enable(GL_LIGHTING);
		else
			p->glf->Disable(GL_LIGHTING);
	}
	if (CHANGED(line_width))
		p->glf->LineWidth(pr->line_width);
	if (CHANGED(point_size))
		p->glf->PointSize(pr->point_size);
	if (CHANGED(shading))
		p->glf->ShadeModel(pr->shading == SG_SHADE_FLAT ? GL_FLAT : GL_SMOOTH);
#undef CHANGED
	*cur = *pr;
	p->gl.valid = 1;
}

static void apply_lights(struct sg_pipe *p, const struct sg_params *pa, const float *m)
{
	int i;
	p->glf->PushMatrix();
	p->glf->LoadMatrixf(m);
	for (i = 0; i < SG_MAX_LIGHTS; i++) {
		const sg_light *l = &pa->lights[i];
		GLenum g = GL_LIGHT0 + (GLenum)i;
		float pos[4];
		if (!pa->light_on[i]) {
			p->glf->Disable(g);
			continue;
		}
		if (l->type == SG_LIGHT_DIRECTIONAL) {
			memcpy(pos, l->direction, 3 * sizeof(float));
			pos[3] = 0;
		} else {
			memcpy(pos, l->position, 3 * sizeof(float));
			pos[3] = 1;
		}
		p->glf->Lightfv(g, GL_POSITION, pos);
		p->glf->Lightfv(g, GL_AMBIENT, l->ambient);
		p->glf->Lightfv(g, GL_DIFFUSE, l->diffuse);
		p->glf->Lightfv(g, GL_SPECULAR, l->specular);
		p->glf->Lightf(g, GL_SPOT_CUTOFF, l->type == SG_LIGHT_SPOT ? l->spot_cutoff_deg : 180.0f);
		if (l->type == SG_LIGHT_SPOT) {
			p->glf->Lightfv(g, GL_SPOT_DIRECTION, l->direction);
			p->glf->Lightf(g, GL_SPOT_EXPONENT, l->spot_exponent);
		}
		p->glf->Lightf(g, GL_CONSTANT_ATTENUATION, l->attenuation[0] > 0 || l->attenuation[1] > 0 || l->attenuation[2] > 0 ? l->attenuation[0] : 1.0f);
		p->glf->Lightf(g, GL_LINEAR_ATTENUATION, l->attenuation[1]);
		p->glf->Lightf(g, GL_QUADRATIC_ATTENUATION, l->attenuation[2]);
		p->glf->Enable(g);
	}
	p->glf->PopMatrix();
}

static void apply_fog(struct sg_pipe *p, const struct sg_params *pa)
{
	static const GLint mode[] = {GL_LINEAR, GL_EXP, GL_EXP2};
	if (!pa) {
		p->glf->Disable(GL_FOG);
		return;
	}
	p->glf->Fogi(GL_FOG_MODE, mode[pa->fog.mode]);
	p->glf->Fogf(GL_FOG_START, pa->fog.start);
	p->glf->Fogf(GL_FOG_END, pa->fog.end);
	p->glf->Fogf(GL_FOG_DENSITY, pa->fog.density);
	p->glf->Fogfv(GL_FOG_COLOR, pa->fog.color);
	p->glf->Enable(GL_FOG);
}

static void apply_clip(struct sg_pipe *p, const struct sg_params *pa, const float *m)
{
	int i;
	if (!pa) {
		for (i = 0; i < SG_MAX_CLIP_PLANES; i++)
			p->glf->Disable(GL_CLIP_PLANE0 + (GLenum)i);
		return;
	}
	p->glf->PushMatrix();
	p->glf->LoadMatrixf(m);
	for (i = 0; i < SG_MAX_CLIP_PLANES; i++) {
		if (pa->clip_on[i]) {
			double eq[4] = {pa->clip[i][0], pa->clip[i][1], pa->clip[i][2], pa->clip[i][3]};
			p->glf->ClipPlane(GL_CLIP_PLANE0 + (GLenum)i, eq);
			p->glf->Enable(GL_CLIP_PLANE0 + (GLenum)i);
		} else
			p->glf->Disable(GL_CLIP_PLANE0 + (GLenum)i);
	}
	p->glf->PopMatrix();
}

/* ------------------------------------------------------- context cache */
/* The highest name generated, so that teardown can check that none is
 * left (sg_gl_names_alive); GL hands names out from 1 upwards. */
static void note_name(struct sg_pipe *p, uint32_t name)
{
	if (name > p->max_name)
		p->max_name = name;
}

uint32_t sg_gl_names_alive(struct sg_pipe *p)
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
	if (!(nt = sg_realloc(*tab, (size_t)nn * elem)))
		return -1;
	memset((char *)nt + (size_t)*n * elem, 0, (size_t)(nn - *n) * elem);
	*tab = nt;
	*n = nn;
	return 0;
}

static void prim_delete(struct sg_pipe *p, struct sg_cache_prim *c)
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
	stat_add(p, deletions, 1);
	stat_add(p, gl_alive, -1);
}

static void tex_delete(struct sg_pipe *p, struct sg_cache_tex *c)
{
	if (!c->key_id)
		return;
	p->glf->DeleteTextures(1, &c->name);
	if (p->gl.tex_name == c->name)
		p->gl.tex_name = 0;
	memset(c, 0, sizeof *c);
	stat_add(p, deletions, 1);
	stat_add(p, gl_alive, -1);
}

/* A primitive drawable as given?  Counts must agree; indices in range. */
static int prim_valid(const struct sg_prim_ver *pv, uint32_t *count)
{
	uint32_t nv = pv->a[SG_ATTR_POSITION]->count, i;
	for (i = SG_ATTR_NORMAL; i <= SG_ATTR_TEXCOORD; i++)
		if (pv->a[i] && pv->a[i]->count != nv)
			return 0;
	if (pv->type == SG_INDEXED_TRIANGLES) {
		const struct sg_blob *ix = pv->a[SG_ATTR_INDEX];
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

static void client_arrays(struct sg_pipe *p, const struct sg_prim_ver *pv, const struct sg_cache_prim *c, int buffers)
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

static void draw_arrays(struct sg_pipe *p, const struct sg_prim_ver *pv, const struct sg_cache_prim *c, int buffers)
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

static int prim_build(struct sg_pipe *p, struct sg_cache_prim *c, const struct sg_prim_ver *pv)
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
			const struct sg_blob *b = pv->a[i];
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

static void bind_texture(struct sg_pipe *p, const struct sg_tex_ver *tv, uint32_t slot)
{
	struct sg_cache_tex *c;
	if (!tv) {
		if (p->gl.texture) {
			p->glf->Disable(GL_TEXTURE_2D);
			p->gl.texture = 0;
		}
		return;
	}
	if (grow_cache((void **)&p->tc, &p->ntc, slot, sizeof *p->tc)) {
		stat_add(p, errors, 1);
		return;
	}
	c = &p->tc[slot];
	if (c->key_id != tv->key_id || c->gen != tv->v.gen) {
		tex_delete(p, c);
		p->glf->GenTextures(1, &c->name);
		note_name(p, c->name);
		c->key_id = tv->key_id;
		c->gen = tv->v.gen;
		c->key_data = 0;
		stat_add(p, gl_alive, 1);
	}
	p->glf->BindTexture(GL_TEXTURE_2D, c->name);
	p->gl.tex_name = c->name;
	if (c->key_data != tv->key_data) {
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
		stat_add(p, rebuilds, 1);
	}
	if (!p->gl.texture) {
		p->glf->Enable(GL_TEXTURE_2D);
		p->gl.texture = 1;
	}
}

static void draw(struct sg_pipe *p, uint32_t slot, const struct sg_prim_ver *pv, const struct sg_tex_ver *tv)
{
	struct sg_cache_prim *c;
	int colors = pv->a[SG_ATTR_COLOR] != NULL;
	if (grow_cache((void **)&p->pc, &p->npc, slot, sizeof *p->pc)) {
		stat_add(p, errors, 1);
		return;
	}
	c = &p->pc[slot];
	if (c->key != pv->key || c->gen != pv->v.gen || c->mode != p->cfg.retained) {
		/* Stale (paper 4.3): the object changed since we built it. */
		prim_delete(p, c);
		if (prim_build(p, c, pv) != 0) {
			stat_add(p, errors, 1);
			return;
		}
		stat_add(p, rebuilds, 1);
		stat_add(p, gl_alive, 1);
	} else
		stat_add(p, cache_hits, 1);
	bind_texture(p, pv->tex ? tv : NULL, pv->tex ? pv->tex - 1 : 0);
	if (colors != p->gl.color_material) {
		if (colors)
			p->glf->Enable(GL_COLOR_MATERIAL);
		else
			p->glf->Disable(GL_COLOR_MATERIAL);
		p->gl.color_material = colors;
	}
	if (c->list)
		p->glf->CallList(c->list);
	else {
		client_arrays(p, pv, c, 1);
		draw_arrays(p, pv, c, 1);
	}
	if (colors) { /* the list left its last vertex colour current */
		p->gl.props = NULL;
		p->gl.color_dirty = 1;
	}
}

/* -------------------------------------------------------------- lists */
/* Normals need renormalizing only under a scaling modelview. */
static void set_normalize(struct sg_pipe *p, int on)
{
	if (on == p->gl.normalize)
		return;
	p->gl.normalize = on;
	if (on)
		p->glf->Enable(GL_NORMALIZE);
	else
		p->glf->Disable(GL_NORMALIZE);
}

uint32_t sg_exec_entry(struct sg_pipe *p, struct sg_dlist *d, const struct sg_dl_entry *e)
{
	switch (e->op) {
	case OP_PROJECTION:
		p->glf->MatrixMode(GL_PROJECTION);
		p->glf->LoadMatrixf(d->mat[e->value]);
		p->glf->MatrixMode(GL_MODELVIEW);
		break;
	case OP_MATRIX:
		p->glf->LoadMatrixf(d->mat[e->value]);
		set_normalize(p, e->aux != NULL);
		break;
	case OP_XLATE: {
		float m[16];
		memcpy(m, d->mat[e->value & ~SG_DL_SCALES], 12 * sizeof *m);
		memcpy(m + 12, e->col, sizeof e->col);
		p->glf->LoadMatrixf(m);
		set_normalize(p, (e->value & SG_DL_SCALES) != 0);
		break;
	}
	case OP_PROPS:
		apply_props(p, &d->props[e->value]);
		break;
	case OP_PROPS_SET: {
		/* A local copy: not a list address for apply_props to remember. */
		sg_props pr;
		uint32_t len = sg_props_unpack(&pr, &d->props[e->value],
		                               (const unsigned char *)e + offsetof(struct sg_dl_entry, pack));
		p->gl.props = NULL;
		apply_props(p, &pr);
		p->gl.props = NULL;
		return (uint32_t)SG_DL_PROPS_ENTRIES(len);
	}
	case OP_DRAW:
		draw(p, e->value, e->data, e->aux);
		break;
	case OP_LIGHTS:
		apply_lights(p, e->data, d->mat[e->value]);
		break;
	case OP_LIGHTS_OFF:
		default_light(p);
		break;
	case OP_FOG:
		apply_fog(p, e->data);
		break;
	case OP_CLIP:
		apply_clip(p, e->data, e->data ? d->mat[e->value] : NULL);
		break;
	case OP_CALLBACK: {
		const struct sg_node_ver *n = e->data;
		sg_node h = {sg_handle_make(e->value, n->v.gen)};
		if (e->aux) /* has_cb: n->ext is set */
			n->ext->render_post(h, n->ext->render_user);
		else
			n->ext->render_pre(h, n->ext->render_user);
		break;
	}
	}
	return 1;
}

void sg_exec_drain(struct sg_pipe *p)
{
	int budget = p->cfg.delete_budget;
	pthread_mutex_lock(&p->delq_mtx);
	while (p->ndelq && budget-- > 0) {
		struct sg_delq_item it = p->delq[--p->ndelq];
		pthread_mutex_unlock(&p->delq_mtx);
		if (it.kind == SG_K_PRIM && it.idx < p->npc && p->pc[it.idx].key && p->pc[it.idx].gen == it.gen)
			prim_delete(p, &p->pc[it.idx]);
		else if (it.kind == SG_K_TEX && it.idx < p->ntc && p->tc[it.idx].key_id && p->tc[it.idx].gen == it.gen)
			tex_delete(p, &p->tc[it.idx]);
		pthread_mutex_lock(&p->delq_mtx);
	}
	pthread_mutex_unlock(&p->delq_mtx);
}

void sg_exec_begin_channel(struct sg_pipe *p, struct sg_dlist *d, int ch)
{
	int anaglyph = p->cfg.stereo == SG_STEREO_ANAGLYPH;
	if (ch == 0)
		sg_exec_drain(p);
	p->glf->Viewport(0, 0, p->cfg.width, p->cfg.height);
	if (anaglyph)
		p->glf->ColorMask(ch == 0, ch == 1, ch == 1, GL_TRUE);
	p->glf->DepthMask(GL_TRUE);
	p->glf->Disable(GL_BLEND);
	if (anaglyph && ch == 1) {
		p->glf->Clear(GL_DEPTH_BUFFER_BIT);
	} else {
		p->glf->ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
		p->glf->ClearColor(d->clear[0], d->clear[1], d->clear[2], d->clear[3]);
		p->glf->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
		if (anaglyph)
			p->glf->ColorMask(GL_TRUE, GL_FALSE, GL_FALSE, GL_TRUE);
	}
	p->glf->MatrixMode(GL_PROJECTION);
	p->glf->LoadIdentity();
	p->glf->MatrixMode(GL_MODELVIEW);
	p->glf->LoadIdentity();
	default_light(p);
	p->glf->Disable(GL_FOG);
	apply_clip(p, NULL, NULL);
	p->gl.props = NULL;
	p->gl.valid = 0;
	p->gl.normalize = 0;
	p->glf->Disable(GL_NORMALIZE);
}

void sg_render_rest(struct sg_pipe *p, struct sg_dlist *d, int c)
{
	struct sg_dl_chan *ch = &d->ch[c];
	uint32_t i;
	const struct sg_params *lights = NULL;
	if (ch->ntrans) {
		/* Transparent pass: back to front, blended, depth-tested but not
		 * depth-written so that farther transparent surfaces show through. */
		p->glf->Enable(GL_BLEND);
		p->glf->DepthMask(GL_FALSE);
		default_light(p);
		p->glf->Disable(GL_FOG);
		apply_clip(p, NULL, NULL);
		if (ch->proj != UINT32_MAX) {
			p->glf->MatrixMode(GL_PROJECTION);
			p->glf->LoadMatrixf(d->mat[ch->proj]);
			p->glf->MatrixMode(GL_MODELVIEW);
		}
		for (i = 0; i < ch->ntrans; i++) {
			const struct sg_dl_sorted *t = &ch->trans[i];
			if (t->lights != lights) {
				if (t->lights)
					apply_lights(p, t->lights, d->mat[t->lights_mat]);
				else
					default_light(p);
				lights = t->lights;
			}
			apply_props(p, &d->props[t->props]);
			p->glf->LoadMatrixf(d->mat[t->matrix]);
			set_normalize(p, t->normalize);
			draw(p, t->slot, t->prim, t->tex);
		}
		p->glf->DepthMask(GL_TRUE);
		p->glf->Disable(GL_BLEND);
	}
	if (ch->overlay.n) {
		/* 2D pass: over everything, in the 2D camera's square. */
		p->glf->Disable(GL_DEPTH_TEST);
		p->glf->Enable(GL_BLEND);
		p->glf->MatrixMode(GL_PROJECTION);
		p->glf->LoadMatrixf(d->mat[ch->proj2d]);
		p->glf->MatrixMode(GL_MODELVIEW);
		for (i = 0; i < ch->overlay.n;)
			i += sg_exec_entry(p, d, &ch->overlay.e[i]);
		p->glf->Disable(GL_BLEND);
		p->glf->Enable(GL_DEPTH_TEST);
	}
}

void sg_render_channel(struct sg_pipe *p, struct sg_dlist *d, int c)
{
	struct sg_dl_chan *ch = &d->ch[c];
	uint32_t i;
	sg_exec_begin_channel(p, d, c);
	for (i = 0; i < ch->opaque.n;)
		i += sg_exec_entry(p, d, &ch->opaque.e[i]);
	sg_render_rest(p, d, c);
}

void sg_gl_delete_all(struct sg_pipe *p)
{
	uint32_t i;
	for (i = 0; i < p->npc; i++)
		prim_delete(p, &p->pc[i]);
	for (i = 0; i < p->ntc; i++)
		tex_delete(p, &p->tc[i]);
	sg_free(p->pc);
	sg_free(p->tc);
	p->pc = NULL;
	p->tc = NULL;
	p->npc = p->ntc = 0;
}
