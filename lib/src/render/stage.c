/*
 * stage.c — the render stage (paper 5): executes draw lists, with the
 * pipe's context current, in the one thread that owns it.
 *
 * No scene traversal here, and GL state changes only where the state
 * actually changes.  Retained objects come from the context cache
 * (ctx_cache.c).  The serial executor at the end is this stage driven by
 * the view stage as it traverses (a view sink, view.h).
 */
#include <stdlib.h>

#include "platform.h"
#include "props_pack.h"
#include "render.h"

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

sg_status sgi_gl_init(struct sg_pipe *p)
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
	return p->glf->GetError() == GL_NO_ERROR ? SG_OK : sgi_err(SG_EGL, "sg_pipe_create: GL setup failed");
}

/* ------------------------------------------------------------ state */
/*
 * Material and friends, changing only what differs from what GL has: a
 * scene of many leaves that differ in diffuse colour alone costs one
 * glMaterial and one glColor per leaf, as a hand-written program would.
 */
/* GL's diffuse (and the current colour's): the props' with their opacity. */
static void diffuse_rgba(const sg_props *pr, float d[4])
{
	memcpy(d, pr->diffuse, 3 * sizeof *d);
	d[3] = pr->opacity;
}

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
	if (CHANGED(diffuse) || CHANGED(opacity)) {
		float d[4];
		diffuse_rgba(pr, d);
		p->glf->Materialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, d);
		p->gl.color_dirty = 1;
	}
	/* Only unlit drawing uses the current colour (lit, GL_COLOR_MATERIAL
	 * is off but for vertex colours, which set their own): it follows the
	 * diffuse when drawing needs it, one GL call less per lit leaf. */
	if (p->gl.color_dirty && !pr->lighting) {
		float d[4];
		diffuse_rgba(pr, d);
		p->glf->Color4fv(d);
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

static void apply_lights(struct sg_pipe *p, const struct sgi_params *pa, const float *m)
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

static void apply_fog(struct sg_pipe *p, const struct sgi_params *pa)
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

static void apply_clip(struct sg_pipe *p, const struct sgi_params *pa, const float *m)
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

static void draw(struct sg_pipe *p, uint32_t slot, const struct sgi_prim_ver *pv, const struct sgi_tex_ver *tv)
{
	const struct sgi_cache_prim *c = sgi_cache_prim_get(p, slot, pv);
	int colors = pv->a[SG_ATTR_COLOR] != NULL;
	if (!c)
		return;
	sgi_cache_tex_bind(p, pv->tex ? tv : NULL, pv->tex ? pv->tex - 1 : 0);
	if (colors != p->gl.color_material) {
		if (colors)
			p->glf->Enable(GL_COLOR_MATERIAL);
		else {
			/* While it was on, the material's ambient and diffuse
			 * followed the current colour, and GL ignored the props'
			 * Materialfv of both: put back what the props say. */
			p->glf->Disable(GL_COLOR_MATERIAL);
			if (p->gl.valid) { /* else the next props set all */
				float d[4];
				diffuse_rgba(&p->gl.cur, d);
				p->glf->Materialfv(GL_FRONT_AND_BACK, GL_AMBIENT, p->gl.cur.ambient);
				p->glf->Materialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, d);
			}
		}
		p->gl.color_material = colors;
	}
	sgi_cache_prim_call(p, c, pv);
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

/* The modelview: list matrix mat (| SGI_DL_SCALES if it scales). */
static void load_base(struct sg_pipe *p, const struct sgi_dlist *d, uint32_t mat)
{
	p->glf->LoadMatrixf(d->mat[mat & ~SGI_DL_SCALES]);
	set_normalize(p, (mat & SGI_DL_SCALES) != 0);
}

/* A node's packing over props base, applied. */
static void props_set(struct sg_pipe *p, const sg_props *base, const void *pset)
{
	/* A local copy: not a list address for apply_props to remember. */
	sg_props pr;
	sgi_props_unpack(&pr, base, pset);
	p->gl.props = NULL;
	apply_props(p, &pr);
	p->gl.props = NULL;
}

/*
 * A render callback may change any GL state (sg/params.h).  What the stage
 * sets per leaf — the props, colour material, texturing and its
 * environment, normalize, the modelview and the matrix mode — it assumes
 * nothing about afterwards: -1 is "unknown" to each cache, which then sets
 * its state at its next use.  A callback of a node with many leaves after
 * it costs their first leaf a full props set; callbacks are few.
 */
static void forget_gl_state(struct sg_pipe *p)
{
	p->glf->MatrixMode(GL_MODELVIEW);
	p->glf->TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
	p->gl.props = NULL;
	p->gl.valid = 0; /* the next props set all, the current colour too */
	p->gl.color_material = -1;
	p->gl.texture = -1;
	p->gl.normalize = -1;
	p->leaf.loaded = UINT32_MAX;
}

static void exec_entry(struct sg_pipe *p, struct sgi_dlist *d, const struct sgi_dl_entry *e)
{
	switch (e->op) {
	case SGI_OP_PROJECTION:
		p->glf->MatrixMode(GL_PROJECTION);
		p->glf->LoadMatrixf(d->mat[e->value]);
		p->glf->MatrixMode(GL_MODELVIEW);
		break;
	case SGI_OP_MATRIX:
		p->glf->LoadMatrixf(d->mat[e->value]);
		set_normalize(p, e->aux != NULL);
		p->leaf.loaded = UINT32_MAX;
		break;
	case SGI_OP_XLATE:
		/* GL translates, as for SGI_OP_LEAF: the same node drawn either
		 * way gets the same modelview, to the bit. */
		load_base(p, d, e->value);
		p->glf->Translatef(e->col[0], e->col[1], e->col[2]);
		p->leaf.loaded = UINT32_MAX;
		break;
	case SGI_OP_PROPS:
		apply_props(p, &d->props[e->value]);
		break;
	case SGI_OP_PROPS_SET:
		props_set(p, &d->props[e->value], e->data);
		break;
	case SGI_OP_DRAW:
		draw(p, e->value, e->data, e->aux);
		break;
	case SGI_OP_LEAF_BASE:
		p->leaf.mat = e->value;
		p->leaf.props = e->base;
		break;
	case SGI_OP_LEAF_PRIM:
		p->leaf.slot = e->value;
		p->leaf.pv = e->data;
		p->leaf.tex = e->aux;
		break;
	case SGI_OP_LEAF:
		/* The base once per run; each leaf pushes it and translates.
		 * Mesa's LoadMatrixf compares the whole matrix and classifies
		 * it again from scratch; a translation only updates a column
		 * and the flags, and a push copies: the hand-written floor drew
		 * 4 threads 2% slower with a LoadMatrixf per leaf. */
		if (e->pset)
			props_set(p, &d->props[p->leaf.props], e->pset);
		if (p->leaf.loaded != p->leaf.mat) {
			load_base(p, d, p->leaf.mat);
			p->leaf.loaded = p->leaf.mat;
		}
		p->glf->PushMatrix();
		p->glf->Translatef(e->x, e->yz[0], e->yz[1]);
		draw(p, p->leaf.slot, p->leaf.pv, p->leaf.tex);
		p->glf->PopMatrix();
		break;
	case SGI_OP_LIGHTS:
		apply_lights(p, e->data, d->mat[e->value]);
		break;
	case SGI_OP_LIGHTS_OFF:
		default_light(p);
		break;
	case SGI_OP_FOG:
		apply_fog(p, e->data);
		break;
	case SGI_OP_CLIP:
		apply_clip(p, e->data, e->data ? d->mat[e->value] : NULL);
		break;
	case SGI_OP_CALLBACK: {
		const struct sgi_node_ver *n = e->data;
		sg_node h = {sgi_handle_make(e->value, n->v.gen)};
		if (e->aux) /* has_cb: n->ext is set */
			n->ext->render_post(h, n->ext->render_user);
		else
			n->ext->render_pre(h, n->ext->render_user);
		forget_gl_state(p);
		break;
	}
	}
}

/* A node's packed props are first read here: the view stage lists them by
 * address (dlist.h).  Requested a few draws ahead, their lines are in when
 * reached (a draw is one entry, the common leaf's, or three or four; each
 * costs llvmpipe far more than a miss, so a dozen entries is early enough
 * either way). */
#define SGI_EXEC_AHEAD 12
static void exec_list(struct sg_pipe *p, struct sgi_dlist *d, const struct sgi_dl_vec *l)
{
	uint32_t i;
	for (i = 0; i < l->n; i++) {
		if (i + SGI_EXEC_AHEAD < l->n) {
			const struct sgi_dl_entry *a = &l->e[i + SGI_EXEC_AHEAD];
			if (a->op == SGI_OP_PROPS_SET)
				__builtin_prefetch(a->data);
			else if (a->op == SGI_OP_LEAF && a->pset)
				__builtin_prefetch(a->pset);
		}
		exec_entry(p, d, &l->e[i]);
	}
}

static void begin_channel(struct sg_pipe *p, struct sgi_dlist *d, int ch)
{
	int anaglyph = p->cfg.stereo == SG_STEREO_ANAGLYPH;
	if (ch == 0)
		sgi_exec_drain(p);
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
	p->leaf.loaded = UINT32_MAX;
	default_light(p);
	p->glf->Disable(GL_FOG);
	apply_clip(p, NULL, NULL);
	p->gl.props = NULL;
	p->gl.valid = 0;
	p->gl.normalize = 0;
	p->glf->Disable(GL_NORMALIZE);
}

static void render_rest(struct sg_pipe *p, struct sgi_dlist *d, int c)
{
	struct sgi_dl_chan *ch = &d->ch[c];
	uint32_t i;
	const struct sgi_params *lights = NULL;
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
			const struct sgi_dl_sorted *t = &ch->trans[i];
			if (t->lights != lights) {
				if (t->lights)
					apply_lights(p, t->lights, d->mat[t->lights_mat]);
				else
					default_light(p);
				lights = t->lights;
			}
			apply_props(p, &d->props[t->props]);
			p->glf->LoadMatrixf(d->mat[t->matrix]);
			p->leaf.loaded = UINT32_MAX;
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
		exec_list(p, d, &ch->overlay);
		p->glf->Disable(GL_BLEND);
		p->glf->Enable(GL_DEPTH_TEST);
	}
}

void sgi_render_channel(struct sg_pipe *p, struct sgi_dlist *d, int c)
{
	struct sgi_dl_chan *ch = &d->ch[c];
	begin_channel(p, d, c);
	exec_list(p, d, &ch->opaque);
	render_rest(p, d, c);
}


/* ------------------------------------------------------------ images */
/*
 * The finished buffer becomes the published image and the image's old
 * buffer the next target: no copy per frame on OSMesa (llvmpipe writes the
 * whole buffer at every finish, and never reads it: shared notes on
 * OSMesa); on EGL the frame is read back into it from the FBO.
 * Readers copy the image out under img_mtx.
 */
void sgi_publish_image(struct sg_pipe *p, int eye)
{
	sg_image *im = &p->img[eye];
	unsigned char *next;
	sgi_plat_read_image(p->plat, p->buf); /* waits for the frame */
	pthread_mutex_lock(&p->img_mtx);
	next = im->rgba;
	if (!next && !(next = sgi_malloc((size_t)p->cfg.width * p->cfg.height * 4))) {
		pthread_mutex_unlock(&p->img_mtx);
		p->rstats.errors++;
		return;
	}
	im->rgba = p->buf;
	im->width = p->cfg.width;
	im->height = p->cfg.height;
	p->buf = next;
	p->have_img |= 1 << eye;
	pthread_mutex_unlock(&p->img_mtx);
	sgi_plat_retarget(p->plat, p->buf);
}

/* ---------------------------------------------------- serial executor */
/*
 * Serial mode (paper Table 2) draws as the view stage traverses: each
 * opaque entry is executed where it is emitted, and a channel's
 * transparent and 2D passes when its traversal ends; a stereo pair's eyes
 * are published after each channel (the other images by the caller).
 */
static struct sg_pipe *serial_pipe(struct sgi_view_sink *k) { return ((struct sgi_serial_sink *)k)->p; }

static void serial_entry(struct sgi_view_sink *k, struct sgi_dlist *d, const struct sgi_dl_entry *e)
{
	exec_entry(serial_pipe(k), d, e);
}

static void serial_begin(struct sgi_view_sink *k, struct sgi_dlist *d, int ch) { begin_channel(serial_pipe(k), d, ch); }

static void serial_end(struct sgi_view_sink *k, struct sgi_dlist *d, int ch)
{
	struct sg_pipe *p = serial_pipe(k);
	if (d->status != SG_OK)
		return;
	render_rest(p, d, ch);
	if (p->cfg.stereo == SG_STEREO_PAIR)
		sgi_publish_image(p, ch);
}

void sgi_serial_sink_init(struct sgi_serial_sink *k, struct sg_pipe *p)
{
	memset(k, 0, sizeof *k);
	k->sink.entry = serial_entry;
	k->sink.channel_begin = serial_begin;
	k->sink.channel_end = serial_end;
	k->p = p;
}
