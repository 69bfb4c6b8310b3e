/*
 * opts.c — sgview's command line (getopt_long) and its --out pattern.
 */
#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sgview.h"

static void help(FILE *f)
{
	fprintf(f,
	        "usage: sgview [OPTIONS] [MODEL]\n"
	        "Renders MODEL (any file Assimp reads: OBJ, PLY, STL, glTF, 3DS...) or, without one,\n"
	        "the benchmark scene of boxes, and writes PNG frames; prints a stats line a second.\n"
	        "The backend is the library's this program was linked with (printed at start).\n"
	        "\n"
	        "  -m, --model FILE       the model (as MODEL)\n"
	        "  -b, --boxes N          benchmark scene of N leaves when no model (default 10000)\n"
	        "  -s, --size WxH         image size (default 800x600)\n"
	        "  -p, --pipes N          N pipes (1-8), each in its own thread, each drawing the\n"
	        "                         whole view; images are pipe 0's (default 1)\n"
	        "  -w, --wall CxR         a wall of C x R tiles (each a pipe) making up the image\n"
	        "      --mode M           serial | multistage (default) | parallel | viewparallel\n"
	        "                         (the last two: one frame of latency; a wall then\n"
	        "                         writes all frames but the last)\n"
	        "      --stereo S         mono (default) | anaglyph | pair (right eye: NAME-right.png)\n"
	        "      --retained R       dl (display lists, default) | vbo\n"
	        "  -n, --frames N         frames to render (default 100)\n"
	        "      --orbit DEG        camera orbit over all frames, degrees (default 360; 0: still)\n"
	        "      --writers K        K writer threads animating the scene (default 0)\n"
	        "      --rate R           each writer's transactions per second (default 200; 0: flat out)\n"
	        "  -o, --out PATTERN      write frame i to PATTERN with one %%d, e.g. frame%%04d.png\n"
	        "  -q, --quiet            no stats lines\n"
	        "      --window           show the frames in an X11 window ($DISPLAY) until it is\n"
	        "                         closed (or --frames run out); the camera stays still unless\n"
	        "                         --orbit is given. Mouse: drag with button 1 to orbit, wheel\n"
	        "                         or button 3 drag to zoom. Keys: m next processing mode,\n"
	        "                         s stereo mono/anaglyph, o stats overlay on/off, r home\n"
	        "                         view, q or Esc quit\n"
	        "  -h, --help             this text\n"
	        "\n"
	        "Stats line: frames/s and frame time p50 over the last second, view and render stage\n"
	        "of the last frame (pipe 0; a wall: render only), writer latency p50/max.\n"
	        "Exit status: 0 done; 1 a failure while rendering or writing; 2 bad option, number\n"
	        "or model file.\n");
}

static int bad(const char *opt, const char *v)
{
	fprintf(stderr, "sgview: bad value for %s: '%s' (sgview --help)\n", opt, v ? v : "");
	return SGV_USAGE;
}

/* A whole number in [lo, hi]; nothing else on the string. */
static int num_long(const char *v, long lo, long hi, long *out)
{
	char *end;
	long x;
	errno = 0;
	x = strtol(v, &end, 10);
	if (errno || end == v || *end || x < lo || x > hi)
		return -1;
	*out = x;
	return 0;
}

static int num_double(const char *v, double lo, double hi, double *out)
{
	char *end;
	double x;
	errno = 0;
	x = strtod(v, &end);
	if (errno || end == v || *end || !(x >= lo && x <= hi))
		return -1;
	*out = x;
	return 0;
}

static int pair(const char *v, char sep, long lo, long hi, int *a, int *b)
{
	char buf[64], *x;
	long p, q;
	if (strlen(v) >= sizeof buf)
		return -1;
	strcpy(buf, v);
	if (!(x = strchr(buf, sep)))
		return -1;
	*x++ = 0;
	if (num_long(buf, lo, hi, &p) || num_long(x, lo, hi, &q))
		return -1;
	*a = (int)p;
	*b = (int)q;
	return 0;
}

static int pick(const char *v, const char *const *names, int n)
{
	int i;
	for (i = 0; i < n; i++)
		if (!strcmp(v, names[i]))
			return i;
	return -1;
}

/* One %d (with an optional 0 flag and width), %% allowed, nothing else:
 * the pattern becomes a format string. */
static int pattern_ok(const char *p)
{
	int convs = 0;
	for (; *p; p++) {
		if (*p != '%')
			continue;
		if (p[1] == '%') {
			p++;
			continue;
		}
		p++;
		while (isdigit((unsigned char)*p))
			p++;
		if (*p != 'd')
			return 0;
		convs++;
	}
	return convs == 1;
}

int sgv_out_name(const char *pattern, long frame, const char *suffix, char *buf, size_t cap)
{
	char name[4096];
	size_t n;
	int k;
	if (!pattern_ok(pattern))
		return -1;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
	k = snprintf(name, sizeof name, pattern, (int)frame);
#pragma GCC diagnostic pop
	if (k < 0 || (size_t)k >= sizeof name)
		return -1;
	n = strlen(name);
	if (*suffix && n > 4 && !strcmp(name + n - 4, ".png"))
		k = snprintf(buf, cap, "%.*s%s.png", (int)(n - 4), name, suffix);
	else
		k = snprintf(buf, cap, "%s%s", name, suffix);
	return k < 0 || (size_t)k >= cap ? -1 : 0;
}

int sgv_parse(int argc, char **argv, struct sgv_opts *o, int *done)
{
	static const struct option lo[] = {
		{"model", required_argument, NULL, 'm'}, {"boxes", required_argument, NULL, 'b'},
		{"size", required_argument, NULL, 's'},  {"pipes", required_argument, NULL, 'p'},
		{"wall", required_argument, NULL, 'w'},  {"mode", required_argument, NULL, 1},
		{"stereo", required_argument, NULL, 2},  {"retained", required_argument, NULL, 3},
		{"frames", required_argument, NULL, 'n'}, {"orbit", required_argument, NULL, 4},
		{"writers", required_argument, NULL, 5}, {"rate", required_argument, NULL, 6},
		{"out", required_argument, NULL, 'o'},   {"quiet", no_argument, NULL, 'q'},
		{"window", no_argument, NULL, 7},        {"help", no_argument, NULL, 'h'},
		{0, 0, 0, 0}};
	static const char *const modes[] = {"serial", "multistage", "parallel", "viewparallel"};
	static const char *const stereos[] = {"mono", "anaglyph", "pair"};
	static const char *const retained[] = {"dl", "vbo"};
	int c, k;
	long x;
	memset(o, 0, sizeof *o);
	o->boxes = 10000;
	o->width = 800;
	o->height = 600;
	o->pipes = 1;
	o->mode = SG_MODE_MULTISTAGE;
	o->frames = 100;
	o->orbit_deg = 360;
	o->rate = 200;
	*done = 0;
	opterr = 0; /* our own messages */
	optind = 1;
	while ((c = getopt_long(argc, argv, ":m:b:s:p:w:n:o:qh", lo, NULL)) != -1) {
		const char *v = optarg, *name = optind > 0 && optind <= argc ? argv[optind - 1] : "?";
		switch (c) {
		case 'm': o->model = v; break;
		case 'b':
			if (num_long(v, 1, 10000000, &o->boxes))
				return bad("--boxes", v);
			break;
		case 's':
			if (pair(v, 'x', 1, 8192, &o->width, &o->height))
				return bad("--size", v);
			break;
		case 'p':
			if (num_long(v, 1, 8, &x))
				return bad("--pipes", v);
			o->pipes = (int)x;
			break;
		case 'w':
			if (pair(v, 'x', 1, 8, &o->cols, &o->rows))
				return bad("--wall", v);
			break;
		case 1:
			if ((k = pick(v, modes, 4)) < 0)
				return bad("--mode", v);
			o->mode = (sg_mode)k;
			break;
		case 2:
			if ((k = pick(v, stereos, 3)) < 0)
				return bad("--stereo", v);
			o->stereo = (sg_stereo)k;
			break;
		case 3:
			if ((k = pick(v, retained, 2)) < 0)
				return bad("--retained", v);
			o->retained = (sg_retained)k;
			break;
		case 'n':
			if (num_long(v, 1, 100000000, &o->frames))
				return bad("--frames", v);
			o->frames_set = 1;
			break;
		case 4:
			if (num_double(v, -36000, 36000, &o->orbit_deg))
				return bad("--orbit", v);
			o->orbit_set = 1;
			break;
		case 5:
			if (num_long(v, 0, 64, &x))
				return bad("--writers", v);
			o->writers = (int)x;
			break;
		case 6:
			if (num_double(v, 0, 1e6, &o->rate))
				return bad("--rate", v);
			break;
		case 'o':
			if (!pattern_ok(v)) {
				fprintf(stderr, "sgview: --out wants a file name with one %%d (the frame), e.g. frame%%04d.png: '%s'\n", v);
				return SGV_USAGE;
			}
			o->out = v;
			break;
		case 'q': o->quiet = 1; break;
		case 7: o->window = 1; break;
		case 'h':
			help(stdout);
			*done = 1;
			return SGV_OK;
		case ':':
			fprintf(stderr, "sgview: %s wants a value (sgview --help)\n", name);
			return SGV_USAGE;
		default:
			fprintf(stderr, "sgview: unknown option '%s' (sgview --help)\n", name);
			return SGV_USAGE;
		}
	}
	if (optind < argc) {
		if (o->model || optind + 1 < argc) {
			fprintf(stderr, "sgview: one model at most (sgview --help)\n");
			return SGV_USAGE;
		}
		o->model = argv[optind];
	}
	if (o->cols && o->pipes > 1) {
		fprintf(stderr, "sgview: --wall and --pipes exclude each other\n");
		return SGV_USAGE;
	}
	if (o->cols && (o->width % o->cols || o->height % o->rows)) {
		fprintf(stderr, "sgview: --size %dx%d does not divide into %dx%d tiles\n", o->width, o->height, o->cols,
		        o->rows);
		return SGV_USAGE;
	}
	if (o->cols && o->stereo == SG_STEREO_PAIR) {
		fprintf(stderr, "sgview: a wall draws mono or anaglyph, not --stereo pair\n");
		return SGV_USAGE;
	}
	if (o->window && !o->frames_set)
		o->frames = 100000000; /* until the window closes */
	if (o->window && !o->orbit_set)
		o->orbit_deg = 0;      /* the mouse turns it */
	if (o->model && access(o->model, R_OK)) {
		fprintf(stderr, "sgview: cannot read model '%s': %s\n", o->model, strerror(errno));
		return SGV_USAGE;
	}
	return SGV_OK;
}
