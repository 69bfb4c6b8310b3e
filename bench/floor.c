/*
 * floor.c — the "floor": the fastest plain OSMesa or EGL program for the benchmark
 * scene, written by hand with no scene graph.  The scene graph's renderer is
 * measured against it; whatever the scene graph costs above this program is
 * its overhead.
 *
 *   floor --leaves N --threads T --frames F --mode dl|vbo
 *         [--width 800] [--height 600] [--png PATH] [--verbose]
 *         [--tile COLS ROWS INDEX]   (draw tile INDEX of a COLS x ROWS wall of
 *                                     width x height tiles, row-major from
 *                                     the top left, culled to the tile)
 *
 * prints one JSON line on stdout:
 *   {"program":"floor","leaves":N,"threads":T,"mode":"dl","width":800,
 *    "height":600,"frames":F,"frame_ms_p50":..,"fps_aggregate":..,
 *    "cpu_cores":..}  (the process's CPU time over thread 0's timed
 *    frames, divided by their wall time: the cores it kept busy)
 *
 * THE SCENE (the scene graph's benchmark builds exactly the same one)
 *
 *   Leaves.  N leaves, numbered i = 0 .. N-1.  Each is the same unit box:
 *   12 triangles, 36 vertices (GL_TRIANGLES, no indices), positions in
 *   [-0.5, 0.5]^3, flat per-face normals; see build_box() for the exact
 *   vertex order (counter-clockwise seen from outside).  A leaf is the box
 *   under a translation (tx, ty, tz) and nothing else.
 *
 *   Visible half.  V = N - N/2 = ceil(N/2) leaves, i = 0 .. V-1, lie on a
 *   square grid of S columns, S = ceil(sqrt(N/2)) (computed exactly, in
 *   integers, as the least S with S*S >= V, which is the same number), in
 *   the plane z = 0, spacing 1.5:
 *       tx = 1.5 * (i % S),  ty = 1.5 * (i / S),  tz = 0
 *   Row 0 is the bottom row; when V < S*S the top row is partly empty.
 *
 *   Hidden half.  The other N/2 leaves, i = V + k for k = 0 .. N/2-1, repeat
 *   the grid behind the camera:
 *       tx = 1.5 * (k % S),  ty = 1.5 * (k / S),  tz = 2 * d
 *   They lie d units behind the eye, entirely outside the view volume.
 *
 *   Colour.  Leaf i has colour (glColor3ub, through GL_COLOR_MATERIAL
 *   ambient+diffuse of the front face):
 *       r = 64 + (97 * i) % 192
 *       g = 64 + (57 * i + 64) % 192
 *       b = 64 + (23 * i + 128) % 192
 *   (i as a 64-bit integer; always 64..255, never too dark under the light).
 *
 *   Camera.  Perspective: fovy 45 degrees, aspect = width / height, near
 *   0.1, far 1000 (glFrustum with top = near * tan(22.5 deg), right = top *
 *   aspect).  The eye is at (cx, cy, d), looking down -z, y up, with the
 *   grid centre cx = cy = 0.75 * (S - 1).  d is chosen so that the grid
 *   exactly spans the viewport in its narrower direction: the grid's
 *   half-extent is h = 0.75 * (S - 1) + 0.5 and its nearest faces are at
 *   z = 0.5, so
 *       d = 0.5 + h / (tan(22.5 deg) * min(1, aspect))
 *   (vertically for landscape viewports: at 800x600 the grid touches the top
 *   and bottom edges, with margins left and right).  Since far is 1000, the
 *   grid is clipped by the far plane once d + 0.5 > 1000, about N > 600000;
 *   the program warns then.
 *
 *   Light and state.  GL_LIGHTING with GL_LIGHT0 only: a directional light
 *   (w = 0) at eye-space direction (0.3, 0.5, 1.0) (set under an identity
 *   modelview, so it stays fixed relative to the eye), diffuse and specular
 *   (1, 1, 1, 1), ambient (0, 0, 0, 1); GL's default light model (global
 *   ambient 0.2); GL_COLOR_MATERIAL (front, ambient and diffuse); smooth
 *   shading; GL_DEPTH_TEST (GL_LESS); no face culling, no GL_NORMALIZE (the
 *   modelview only translates).  Clear colour (0.1, 0.1, 0.15, 1), depth 1.
 *
 * WHY THE FLOOR DRAWS ONLY THE VISIBLE HALF
 *
 *   This program has no scene graph, so it has no view-frustum culling: it
 *   would hand every leaf to GL, and Mesa would transform and clip the
 *   hidden half only to throw it away.  The scene graph culls those leaves
 *   (that is why the scene has them), so a floor that drew them would be
 *   slower than a good scene graph for reasons that are not per-draw
 *   overhead.  To stay a lower bound for a culling scene graph, the floor
 *   draws exactly the leaves a perfect culler would keep: the visible half,
 *   and never touches the hidden half at all.  The JSON still reports
 *   "leaves": N, the size of the scene.
 *
 * PER FRAME, PER THREAD
 *
 *   glClear(colour | depth); modelview = translate(-cx, -cy, -d); then per
 *   visible leaf one draw: glPushMatrix, glTranslatef(tx, ty, tz),
 *   glColor3ub, glCallList(box) (dl) or glDrawArrays(GL_TRIANGLES, 0, 36)
 *   from the box VBO (vbo), glPopMatrix; finally glFinish, which is also when
 *   OSMesa copies the picture into the thread's buffer.
 *
 *   dl: one display list per context, compiled once from glDrawArrays over
 *   client arrays (the fastest retained path measured on this Mesa).
 *   vbo: one GL_ARRAY_BUFFER per context, interleaved normal + position,
 *   bound once; client array state set up once per context.
 *   Nothing is shared between contexts (shared display lists have crashed
 *   Mesa 22.3 under 8 threads, see shared/notes/osmesa.md).
 *
 * THREADS AND TIMING
 *
 *   Each of the T threads creates its own context
 *   (OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, NULL)) and RGBA8 buffer,
 *   builds its box, renders 2 warm-up frames (shader compilation happens
 *   there), waits at a barrier with the others, then renders F frames,
 *   timing each (clear to glFinish) with clock_gettime(CLOCK_MONOTONIC).
 *   frame_ms_p50 is the median of all T * F frame times; fps_aggregate is
 *   T * F divided by the time from the earliest thread's start to the
 *   latest thread's end of the timed frames.
 *
 *   --start-at T --seconds S time the window [T, T+S] of the wall clock
 *   (CLOCK_REALTIME), frames at most F: several processes started together
 *   then share one window, so none is timed while another is still
 *   starting or already done (which would lend it the other's CPU).
 *   fps_aggregate is then the frames done divided by S.
 *
 *   --png PATH writes thread 0's last frame.
 *
 *   --platform osmesa (the default) | egl | egl-device[:N] | auto: where the
 *   contexts come from, through the library's platform layer
 *   (lib/src/render/platform.h; SG_PLATFORM overrides it, as for pipes).
 *   An EGL context draws into a framebuffer object and every frame ends
 *   reading it back (glReadPixels), as an EGL pipe's does; on OSMesa the
 *   frame ends at glFinish, which writes the thread's buffer.
 *
 *   Built with the library (bench/CMakeLists.txt): GL entry points come
 *   from the platform's get-proc-address, never from linked gl* symbols;
 *   it takes the library's malloc setting (sg/pipe.h, "Memory"), as a pipe does.
 */
#if !defined(_GNU_SOURCE) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif

#define GL_GLEXT_PROTOTYPES 1

#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "json.h"
#include "render/platform.h"
#include "malloc_tune.h"
#include "sg/image.h"

/* This thread's GL entry points, from its platform (render/gl_fns.h): the
 * floor calls GL as the render stage does, through a table. */
static _Thread_local const struct sgi_gl *F;

#define WARMUP_FRAMES 2
#define FOVY_DEG 45.0
#define Z_NEAR 0.1
#define Z_FAR 1000.0
#define SPACING 1.5
#define PI 3.14159265358979323846 /* M_PI is not ISO C */

enum mode { MODE_DL, MODE_VBO };

struct options {
	long leaves;
	int threads;
	int frames;
	enum mode mode;
	int width, height;
	const char *png;
	int verbose;
	int colormaterial; /* --colour colormaterial: glColor + GL_COLOR_MATERIAL */
	int tile_cols, tile_rows, tile; /* --tile C R I: tile I of a C x R wall */
	double start_at; /* --start-at: CLOCK_REALTIME second to start timing */
	double seconds;  /* --seconds: time this long (frames: at most) */
	sg_platform platform; /* --platform (SG_PLATFORM overrides it) */
	int device;
	const char *tags[BJ_MAX_TAGS]; /* --tag KEY=VALUE: leading fields of the record (json.h) */
	int ntags;
};

/* The visible half of the scene, shared read-only by all threads. */
struct scene {
	long n_leaves;  /* N */
	long n_visible; /* V = N - N/2 */
	long side;      /* S */
	double cx, cy, d;
	GLfloat *pos;   /* 3 per visible leaf */
	GLubyte *col;   /* 3 per visible leaf */
};

struct worker {
	int id;
	const struct options *opt;
	const struct scene *scene;
	const GLfloat *box; /* 36 x (normal xyz, position xyz) */
	pthread_barrier_t *barrier;
	double *frame_ms;   /* opt->frames entries */
	int nframes;        /* timed frames done */
	double t_start, t_end;
	double cpu_start, cpu_end; /* the process's CPU seconds, all threads */
	sg_image image;     /* the frame's pixels; thread 0's is kept */
	struct sgi_plat *plat;
	long *draw, ndraw;  /* --tile: the leaves a perfect culler keeps */
	char err[256];
	char renderer[128];
	sg_platform plat_kind; /* the platform it rendered on */
};

static double cpu_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static double now_ms(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* ---- scene ------------------------------------------------------------ */

/*
 * The unit box, 36 vertices, interleaved (nx, ny, nz, x, y, z).  Face f has
 * normal n and tangents u, v with u x v = n; its corners, in the order
 * (-u-v), (+u-v), (+u+v), (-u+v), make triangles (0,1,2) and (0,2,3), so
 * every triangle is counter-clockwise seen from outside.  Faces in order
 * +X, -X, +Y, -Y, +Z, -Z.
 */
static void build_box(GLfloat out[36 * 6])
{
	static const int face[6][3][3] = {
		/* normal      u             v */
		{{1, 0, 0},  {0, 1, 0}, {0, 0, 1}},
		{{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
		{{0, 1, 0},  {0, 0, 1}, {1, 0, 0}},
		{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
		{{0, 0, 1},  {1, 0, 0}, {0, 1, 0}},
		{{0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
	};
	static const int corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
	static const int tri[6] = {0, 1, 2, 0, 2, 3};
	GLfloat *p = out;
	for (int f = 0; f < 6; f++) {
		for (int k = 0; k < 6; k++) {
			const int *c = corner[tri[k]];
			for (int a = 0; a < 3; a++)
				*p++ = (GLfloat)face[f][0][a];
			for (int a = 0; a < 3; a++)
				*p++ = 0.5f * (GLfloat)(face[f][0][a] +
							c[0] * face[f][1][a] +
							c[1] * face[f][2][a]);
		}
	}
}

static void leaf_colour(long i, GLubyte rgb[3])
{
	int64_t k = i;
	rgb[0] = (GLubyte)(64 + (97 * k) % 192);
	rgb[1] = (GLubyte)(64 + (57 * k + 64) % 192);
	rgb[2] = (GLubyte)(64 + (23 * k + 128) % 192);
}

static int scene_build(struct scene *s, long n, int width, int height)
{
	memset(s, 0, sizeof *s);
	s->n_leaves = n;
	s->n_visible = n - n / 2;
	long side = 1;
	while (side * side < s->n_visible)
		side++;
	s->side = side;
	s->cx = s->cy = 0.75 * (double)(side - 1);
	double aspect = (double)width / (double)height;
	double tan_half = tan(FOVY_DEG * 0.5 * PI / 180.0);
	double half_extent = 0.75 * (double)(side - 1) + 0.5;
	s->d = 0.5 + half_extent / (tan_half * (aspect < 1.0 ? aspect : 1.0));

	s->pos = malloc((size_t)s->n_visible * 3 * sizeof *s->pos);
	s->col = malloc((size_t)s->n_visible * 3 * sizeof *s->col);
	if (s->pos == NULL || s->col == NULL)
		return -1;
	for (long i = 0; i < s->n_visible; i++) {
		s->pos[3 * i + 0] = (GLfloat)(SPACING * (double)(i % side));
		s->pos[3 * i + 1] = (GLfloat)(SPACING * (double)(i / side));
		s->pos[3 * i + 2] = 0.0f;
		leaf_colour(i, &s->col[3 * i]);
	}
	/* The hidden half (tz = 2d) is never drawn here: see the comment at
	 * the top.  Its leaves would be i = V .. N-1. */
	return 0;
}

static void scene_free(struct scene *s)
{
	free(s->pos);
	free(s->col);
}

/* ---- rendering -------------------------------------------------------- */

/* The leaves whose boxes reach into the tile's part of the near plane:
 * what a perfect per-tile culler would draw (see the header: the floor
 * stays a lower bound for a culling scene graph). */
static void tile_cull(struct worker *w, double l, double r, double b, double t)
{
	const struct scene *s = w->scene;
	long i;
	w->draw = malloc((size_t)(s->n_visible ? s->n_visible : 1) * sizeof *w->draw);
	w->ndraw = 0;
	if (!w->draw)
		return;
	for (i = 0; i < s->n_visible; i++) {
		double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
		int c;
		for (c = 0; c < 8; c++) {
			double ex = s->pos[3 * i] + (c & 1 ? .5 : -.5) - s->cx;
			double ey = s->pos[3 * i + 1] + (c & 2 ? .5 : -.5) - s->cy;
			double ez = s->pos[3 * i + 2] + (c & 4 ? .5 : -.5) - s->d;
			double px = Z_NEAR * ex / -ez, py = Z_NEAR * ey / -ez;
			x0 = px < x0 ? px : x0;
			x1 = px > x1 ? px : x1;
			y0 = py < y0 ? py : y0;
			y1 = py > y1 ? py : y1;
		}
		if (x1 >= l && x0 <= r && y1 >= b && y0 <= t)
			w->draw[w->ndraw++] = i;
	}
}

static void gl_setup(struct worker *w, GLuint *list, GLuint *vbo)
{
	const struct options *o = w->opt;
	const GLsizei stride = 6 * sizeof(GLfloat);

	F->Viewport(0, 0, o->width, o->height);
	F->MatrixMode(GL_PROJECTION);
	F->LoadIdentity();
	double aspect = (double)o->width * o->tile_cols / ((double)o->height * o->tile_rows);
	double top = Z_NEAR * tan(FOVY_DEG * 0.5 * PI / 180.0);
	double right = top * aspect;
	/* A tile is its part of the display's frustum (row 0 at the top). */
	double tw = 2 * right / o->tile_cols, th = 2 * top / o->tile_rows;
	double l = -right + tw * (o->tile % o->tile_cols), t = top - th * (o->tile / o->tile_cols);
	F->Frustum(l, l + tw, t - th, t, Z_NEAR, Z_FAR);
	if (o->tile_cols * o->tile_rows > 1)
		tile_cull(w, l, l + tw, t - th, t);

	F->MatrixMode(GL_MODELVIEW);
	F->LoadIdentity();
	static const GLfloat light_dir[4] = {0.3f, 0.5f, 1.0f, 0.0f};
	static const GLfloat white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
	static const GLfloat black[4] = {0.0f, 0.0f, 0.0f, 1.0f};
	F->Lightfv(GL_LIGHT0, GL_POSITION, light_dir);
	F->Lightfv(GL_LIGHT0, GL_DIFFUSE, white);
	F->Lightfv(GL_LIGHT0, GL_SPECULAR, white);
	F->Lightfv(GL_LIGHT0, GL_AMBIENT, black);
	F->Enable(GL_LIGHTING);
	F->Enable(GL_LIGHT0);
	/* Per-leaf colour: by default as material (glMaterial ambient and
	 * diffuse per leaf), the GL path the scene graph's render stage takes,
	 * which on llvmpipe is also the faster one; --colour colormaterial uses
	 * glColor with GL_COLOR_MATERIAL instead. */
	if (o->colormaterial) {
		F->ColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
		F->Enable(GL_COLOR_MATERIAL);
	}
	F->ShadeModel(GL_SMOOTH);
	F->Enable(GL_DEPTH_TEST);
	F->DepthFunc(GL_LESS);
	F->Disable(GL_CULL_FACE);
	F->ClearColor(0.1f, 0.1f, 0.15f, 1.0f);
	F->ClearDepth(1.0);

	*list = 0;
	*vbo = 0;
	if (o->mode == MODE_DL) {
		/* Client arrays are read at compile time; the list keeps its
		 * own copy of the 36 vertices. */
		F->EnableClientState(GL_NORMAL_ARRAY);
		F->EnableClientState(GL_VERTEX_ARRAY);
		F->NormalPointer(GL_FLOAT, stride, w->box);
		F->VertexPointer(3, GL_FLOAT, stride, w->box + 3);
		*list = F->GenLists(1);
		F->NewList(*list, GL_COMPILE);
		F->DrawArrays(GL_TRIANGLES, 0, 36);
		F->EndList();
		F->DisableClientState(GL_NORMAL_ARRAY);
		F->DisableClientState(GL_VERTEX_ARRAY);
	} else {
		F->GenBuffers(1, vbo);
		F->BindBuffer(GL_ARRAY_BUFFER, *vbo);
		F->BufferData(GL_ARRAY_BUFFER, 36 * 6 * sizeof(GLfloat), w->box,
			     GL_STATIC_DRAW);
		F->EnableClientState(GL_NORMAL_ARRAY);
		F->EnableClientState(GL_VERTEX_ARRAY);
		F->NormalPointer(GL_FLOAT, stride, (const void *)0);
		F->VertexPointer(3, GL_FLOAT, stride,
				(const void *)(3 * sizeof(GLfloat)));
	}
}

static void render_frame(const struct worker *w, GLuint list)
{
	const struct scene *s = w->scene;
	const GLfloat *pos = s->pos;
	const GLubyte *col = s->col;
	const long n = w->draw ? w->ndraw : s->n_visible;
#define LEAF(k) (w->draw ? w->draw[k] : (k))

	F->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	F->MatrixMode(GL_MODELVIEW);
	F->LoadIdentity();
	F->Translated(-s->cx, -s->cy, -s->d);
	if (!w->opt->colormaterial) {
		for (long k = 0; k < n; k++) {
			long i = LEAF(k);
			GLfloat c[4] = {col[3 * i] / 255.0f, col[3 * i + 1] / 255.0f, col[3 * i + 2] / 255.0f, 1.0f};
			F->PushMatrix();
			F->Translatef(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
			F->Materialfv(GL_FRONT_AND_BACK, GL_AMBIENT, c);
			F->Materialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, c);
			if (w->opt->mode == MODE_DL)
				F->CallList(list);
			else
				F->DrawArrays(GL_TRIANGLES, 0, 36);
			F->PopMatrix();
		}
	} else if (w->opt->mode == MODE_DL) {
		for (long k = 0; k < n; k++) {
			long i = LEAF(k);
			F->PushMatrix();
			F->Translatef(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
			F->Color3ubv(&col[3 * i]);
			F->CallList(list);
			F->PopMatrix();
		}
	} else {
		for (long k = 0; k < n; k++) {
			long i = LEAF(k);
			F->PushMatrix();
			F->Translatef(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
			F->Color3ubv(&col[3 * i]);
			F->DrawArrays(GL_TRIANGLES, 0, 36);
			F->PopMatrix();
		}
	}
	sgi_plat_read_image(w->plat, w->image.rgba); /* OSMesa: glFinish; EGL: read back */
#undef LEAF
}

static void *worker_main(void *arg)
{
	struct worker *w = arg;
	const struct options *o = w->opt;
	GLuint list = 0, vbo = 0;
	GLenum e;
	int ready = 0;

	if (sg_image_alloc(&w->image, o->width, o->height) != SG_OK) {
		snprintf(w->err, sizeof w->err, "cannot allocate %dx%d buffer",
			 o->width, o->height);
		goto wait;
	}
	{
		sg_pipe_config pc;
		sg_platform kind;
		int device;
		sg_pipe_config_default(&pc, o->width, o->height);
		pc.platform = o->platform;
		pc.device = o->device;
		if (sgi_plat_resolve(&pc, &kind, &device, "floor") != SG_OK ||
		    sgi_plat_create(&w->plat, kind, device, o->width, o->height, w->image.rgba) != SG_OK) {
			snprintf(w->err, sizeof w->err, "%s", sg_errmsg());
			goto wait;
		}
		F = &w->plat->gl;
		w->plat_kind = w->plat->kind;
	}
	const char *r = (const char *)F->GetString(GL_RENDERER);
	snprintf(w->renderer, sizeof w->renderer, "%s", r ? r : "(null)");
	gl_setup(w, &list, &vbo);
	for (int f = 0; f < WARMUP_FRAMES; f++)
		render_frame(w, list);
	e = F->GetError();
	if (e != GL_NO_ERROR) {
		snprintf(w->err, sizeof w->err, "GL error 0x%04x in warm-up",
			 (unsigned)e);
		goto wait;
	}
	ready = 1;

wait:
	/* Everyone reaches the barrier, failed or not, or the others hang. */
	pthread_barrier_wait(w->barrier);
	if (ready && o->start_at > 0) {
		struct timespec at = {(time_t)o->start_at,
				      (long)((o->start_at - (double)(time_t)o->start_at) * 1e9)};
		while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &at, NULL) == EINTR)
			;
	}
	if (ready) {
		w->t_start = now_ms();
		w->cpu_start = cpu_s();
		for (int f = 0; f < o->frames; f++) {
			double t0 = now_ms(), t1;
			render_frame(w, list);
			t1 = now_ms();
			/* Only frames that end inside the window count. */
			if (o->seconds > 0 && t1 - w->t_start > o->seconds * 1e3)
				break;
			w->frame_ms[f] = t1 - t0;
			w->nframes = f + 1;
		}
		w->t_end = now_ms();
		w->cpu_end = cpu_s();
		e = F->GetError();
		if (e != GL_NO_ERROR)
			snprintf(w->err, sizeof w->err,
				 "GL error 0x%04x while timing", (unsigned)e);
	}
	if (w->plat != NULL) {
		if (list != 0)
			F->DeleteLists(list, 1);
		if (vbo != 0) {
			F->BindBuffer(GL_ARRAY_BUFFER, 0);
			F->DeleteBuffers(1, &vbo);
		}
		/* Released and destroyed in the thread that used it. */
		sgi_plat_destroy(w->plat);
		w->plat = NULL;
	}
	if (w->id != 0 || o->png == NULL)
		sg_image_free(&w->image);
	free(w->draw);
	w->draw = NULL;
	return NULL;
}

/* ---- command line ----------------------------------------------------- */

static void usage(FILE *f)
{
	fprintf(f,
		"usage: floor --leaves N --threads T --frames F --mode dl|vbo\n"
		"             [--width 800] [--height 600] [--png PATH] "
		"[--verbose]\n"
		"             [--tile C R I] [--start-at EPOCH_S --seconds S] [--tag KEY=VALUE]...\n"
		"Renders the benchmark scene's visible half (ceil(N/2) unit "
		"boxes)\nwith plain OSMesa in T threads, one context each, and "
		"prints one JSON line.\n");
}

static int parse_long(const char *name, const char *s, long lo, long hi,
		      long *out)
{
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
		fprintf(stderr, "floor: %s must be an integer in %ld..%ld, "
				"not '%s'\n",
			name, lo, hi, s);
		return -1;
	}
	*out = v;
	return 0;
}

enum {
	OPT_LEAVES = 256, OPT_THREADS, OPT_FRAMES, OPT_WIDTH, OPT_HEIGHT, OPT_MODE, OPT_COLOUR, OPT_PLATFORM,
	OPT_PNG, OPT_START_AT, OPT_SECONDS, OPT_TILE, OPT_TAG,
};

static int parse_platform(const char *v, struct options *o)
{
	if (strcmp(v, "osmesa") == 0)
		o->platform = SG_PLATFORM_OSMESA;
	else if (strcmp(v, "egl") == 0)
		o->platform = SG_PLATFORM_EGL_SURFACELESS;
	else if (strncmp(v, "egl-device", 10) == 0 && (!v[10] || v[10] == ':')) {
		o->platform = SG_PLATFORM_EGL_DEVICE;
		o->device = v[10] ? atoi(v + 11) : -1;
	} else if (strcmp(v, "auto") == 0)
		o->platform = SG_PLATFORM_AUTO;
	else {
		fprintf(stderr, "floor: --platform osmesa|egl|egl-device[:N]|auto, not '%s'\n", v);
		return -1;
	}
	return 0;
}

static int parse_seconds(const char *name, const char *v, double *out)
{
	char *end;
	double x = strtod(v, &end);
	if (*end || !(x > 0)) {
		fprintf(stderr, "floor: --%s wants a positive number of seconds\n", name);
		return -1;
	}
	*out = x;
	return 0;
}

/* --tile COLS ROWS INDEX: v is COLS, argv[i + 1] and argv[i + 2] the rest. */
static int parse_tile(const char *v, int argc, char **argv, int i, struct options *o)
{
	if (i + 2 >= argc || sscanf(v, "%d", &o->tile_cols) != 1 || sscanf(argv[i + 1], "%d", &o->tile_rows) != 1 ||
	    sscanf(argv[i + 2], "%d", &o->tile) != 1 || o->tile_cols < 1 || o->tile_rows < 1 || o->tile < 0 ||
	    o->tile >= o->tile_cols * o->tile_rows) {
		fprintf(stderr, "floor: --tile COLS ROWS INDEX, INDEX < COLS*ROWS\n");
		return -1;
	}
	optind += 2;
	return 0;
}

static int parse_int(const char *name, const char *v, long lo, long hi, int *out)
{
	char a[32];
	long x;
	snprintf(a, sizeof a, "--%s", name);
	if (parse_long(a, v, lo, hi, &x))
		return -1;
	*out = (int)x;
	return 0;
}

/* One option c with value v (argv[i] is v). */
static int parse_one(int c, const char *name, const char *v, int argc, char **argv, int i, struct options *o)
{
	int n;
	switch (c) {
	case OPT_LEAVES:
		if (parse_int(name, v, 1, 100000000L, &n))
			return -1;
		o->leaves = n;
		return 0;
	case OPT_THREADS: return parse_int(name, v, 1, 256, &o->threads);
	case OPT_FRAMES: return parse_int(name, v, 1, 1000000, &o->frames);
	case OPT_WIDTH: return parse_int(name, v, 1, 16384, &o->width);
	case OPT_HEIGHT: return parse_int(name, v, 1, 16384, &o->height);
	case OPT_MODE:
		if (strcmp(v, "dl") == 0 || strcmp(v, "vbo") == 0) {
			o->mode = v[0] == 'd' ? MODE_DL : MODE_VBO;
			return 0;
		}
		fprintf(stderr, "floor: --mode is dl or vbo, not '%s'\n", v);
		return -1;
	case OPT_COLOUR:
		if (strcmp(v, "material") == 0 || strcmp(v, "colormaterial") == 0) {
			o->colormaterial = v[0] == 'c';
			return 0;
		}
		fprintf(stderr, "floor: --colour is material or colormaterial, not '%s'\n", v);
		return -1;
	case OPT_PLATFORM: return parse_platform(v, o);
	case OPT_PNG: o->png = v; return 0;
	case OPT_START_AT: return parse_seconds(name, v, &o->start_at);
	case OPT_SECONDS: return parse_seconds(name, v, &o->seconds);
	case OPT_TILE: return parse_tile(v, argc, argv, i, o);
	case OPT_TAG:
		if (bj_tag_add(o->tags, &o->ntags, v)) {
			fprintf(stderr, "floor: --tag KEY=VALUE, at most %d\n", BJ_MAX_TAGS);
			return -1;
		}
		return 0;
	}
	return -1;
}

static int parse_args(int argc, char **argv, struct options *o)
{
	*o = (struct options){.leaves = 1000, .threads = 1, .frames = 50,
			      .mode = MODE_DL, .width = 800, .height = 600,
			      .tile_cols = 1, .tile_rows = 1,
			      .platform = SG_PLATFORM_OSMESA, .device = -1};
	static const struct option longs[] = {
		{"help", no_argument, NULL, 'h'},                 {"verbose", no_argument, NULL, 'v'},
		{"leaves", required_argument, NULL, OPT_LEAVES},  {"threads", required_argument, NULL, OPT_THREADS},
		{"frames", required_argument, NULL, OPT_FRAMES},  {"width", required_argument, NULL, OPT_WIDTH},
		{"height", required_argument, NULL, OPT_HEIGHT},  {"mode", required_argument, NULL, OPT_MODE},
		{"colour", required_argument, NULL, OPT_COLOUR},  {"platform", required_argument, NULL, OPT_PLATFORM},
		{"png", required_argument, NULL, OPT_PNG},        {"start-at", required_argument, NULL, OPT_START_AT},
		{"seconds", required_argument, NULL, OPT_SECONDS}, {"tile", required_argument, NULL, OPT_TILE},
		{"tag", required_argument, NULL, OPT_TAG},        {NULL, 0, NULL, 0},
	};
	int c, li;
	/* "+": no permutation, so that --tile can take its other values. */
	while ((c = getopt_long(argc, argv, "+hv", longs, &li)) != -1) {
		if (c == 'h') {
			usage(stdout);
			exit(0);
		}
		if (c == 'v') {
			o->verbose = 1;
			continue;
		}
		if (c < OPT_LEAVES)
			return -1; /* getopt_long said why */
		if (parse_one(c, longs[li].name, optarg, argc, argv, optind - 1, o))
			return -1;
	}
	if (optind < argc) {
		fprintf(stderr, "floor: unexpected argument %s\n", argv[optind]);
		return -1;
	}
	return 0;
}

/* Mesa 22.3 segfaults in context creation for an unknown GALLIUM_DRIVER
 * instead of failing: refuse those before creating any context. */
static int check_gallium_driver(void)
{
	const char *g = getenv("GALLIUM_DRIVER");
	if (g == NULL || strcmp(g, "llvmpipe") == 0 ||
	    strcmp(g, "softpipe") == 0)
		return 0;
	fprintf(stderr, "floor: GALLIUM_DRIVER=%s is not llvmpipe or "
			"softpipe; OSMesa would crash\n", g);
	return -1;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
	struct options opt;
	struct bj j;
	if (parse_args(argc, argv, &opt) != 0) {
		usage(stderr);
		return 2;
	}
	if (check_gallium_driver() != 0)
		return 2;
	/* The library's own malloc setting (sg/pipe.h "Memory"), so that the
	 * floor is timed as a library program runs, not luckier or unluckier. */
	{
		sg_pipe_config c;
		sg_pipe_config_default(&c, 1, 1);
		sgi_malloc_tune(&c);
	}

	struct scene scene;
	if (scene_build(&scene, opt.leaves, opt.width * opt.tile_cols, opt.height * opt.tile_rows) != 0) {
		fprintf(stderr, "floor: out of memory building the scene\n");
		scene_free(&scene);
		return 1;
	}
	if (scene.d + 0.5 > Z_FAR)
		fprintf(stderr, "floor: warning: camera distance %.1f puts "
				"the grid beyond the far plane (%.0f)\n",
			scene.d, Z_FAR);
	GLfloat box[36 * 6];
	build_box(box);

	int status = 1;
	size_t nt = (size_t)opt.threads;
	size_t nf = (size_t)opt.frames;
	struct worker *w = calloc(nt, sizeof *w);
	pthread_t *tid = calloc(nt, sizeof *tid);
	double *times = calloc(nt * nf, sizeof *times);
	pthread_barrier_t barrier;
	int barrier_ok = 0, started = 0;
	if (w == NULL || tid == NULL || times == NULL) {
		fprintf(stderr, "floor: out of memory\n");
		goto out;
	}
	if (pthread_barrier_init(&barrier, NULL, (unsigned)opt.threads) != 0) {
		fprintf(stderr, "floor: pthread_barrier_init failed\n");
		goto out;
	}
	barrier_ok = 1;
	for (size_t t = 0; t < nt; t++) {
		w[t].id = (int)t;
		w[t].opt = &opt;
		w[t].scene = &scene;
		w[t].box = box;
		w[t].barrier = &barrier;
		w[t].frame_ms = times + t * nf;
	}
	for (size_t t = 0; t < nt; t++) {
		int e = pthread_create(&tid[t], NULL, worker_main, &w[t]);
		if (e != 0) {
			/* Threads already started would wait forever at the
			 * barrier: nothing sane is left to do. */
			fprintf(stderr, "floor: pthread_create: %s\n",
				strerror(e));
			exit(1);
		}
		started++;
	}
	for (int t = 0; t < started; t++)
		pthread_join(tid[t], NULL);

	int failed = 0;
	for (size_t t = 0; t < nt; t++)
		if (w[t].err[0] != '\0') {
			fprintf(stderr, "floor: thread %zu: %s\n", t, w[t].err);
			failed = 1;
		}
	if (failed)
		goto out;

	double t_first = w[0].t_start, t_last = w[0].t_end;
	for (size_t t = 1; t < nt; t++) {
		if (w[t].t_start < t_first)
			t_first = w[t].t_start;
		if (w[t].t_end > t_last)
			t_last = w[t].t_end;
	}
	/* Each thread's frames, packed (a timed window may end early). */
	size_t n = 0;
	for (size_t t = 0; t < nt; t++)
		for (int f = 0; f < w[t].nframes; f++)
			times[n++] = w[t].frame_ms[f];
	if (n == 0) {
		fprintf(stderr, "floor: no frame timed\n");
		goto out;
	}
	qsort(times, n, sizeof *times, cmp_double);
	double p50 = n % 2 ? times[n / 2]
			   : 0.5 * (times[n / 2 - 1] + times[n / 2]);
	double fps = opt.seconds > 0 ? (double)n / opt.seconds
				     : (double)n / ((t_last - t_first) * 1e-3);

	if (opt.png != NULL) {
		errno = 0;
		int e = sg_image_write_png(&w[0].image, opt.png);
		if (e != SG_OK) {
			fprintf(stderr, "floor: cannot write %s: %s\n", opt.png,
				errno ? strerror(errno) : "encoding failed");
			goto out;
		}
	}
	if (opt.verbose)
		fprintf(stderr, "floor: renderer \"%s\", %ld of %ld leaves "
				"drawn, grid %ldx%ld, eye (%.3f, %.3f, %.3f)\n",
			w[0].renderer, scene.n_visible, scene.n_leaves,
			scene.side, scene.side, scene.cx, scene.cy, scene.d);
	bj_begin(&j, stdout, opt.tags, opt.ntags);
	bj_str(&j, "program", "floor");
	bj_str(&j, "platform", sg_platform_name(w[0].plat_kind));
	bj_int(&j, "leaves", opt.leaves);
	bj_int(&j, "threads", opt.threads);
	bj_str(&j, "mode", opt.mode == MODE_DL ? "dl" : "vbo");
	bj_int(&j, "width", opt.width);
	bj_int(&j, "height", opt.height);
	bj_int(&j, "frames", (int)(n / nt));
	bj_num(&j, "frame_ms_p50", p50);
	bj_num(&j, "fps_aggregate", fps);
	bj_num(&j, "cpu_cores", (w[0].cpu_end - w[0].cpu_start) / ((w[0].t_end - w[0].t_start) * 1e-3));
	bj_end(&j);
	if (fflush(stdout) != 0) {
		fprintf(stderr, "floor: writing stdout: %s\n", strerror(errno));
		goto out;
	}
	status = 0;

out:
	if (w != NULL)
		sg_image_free(&w[0].image);
	if (barrier_ok)
		pthread_barrier_destroy(&barrier);
	free(times);
	free(tid);
	free(w);
	scene_free(&scene);
	return status;
}
