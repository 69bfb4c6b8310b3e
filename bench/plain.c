/*
 * plain — the benchmark scene as a user's own program would draw it: the
 * public API alone, one pipe of sg_pipe_config_default's settings, and no
 * process settings of its own (no mallopt, no environment): whatever speed
 * it gets is the speed the library gives any program.  scripts/compare
 * times it side by side with sgbench's read-only scenario.
 *
 *   plain [--leaves N] [--size WxH] [--seconds S] [--warmup S] [--frames F]
 *
 * Prints one JSON object (the fields the report reads from sgbench's).
 */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "json.h"
#include "scene_boxes.h"
#include "sg/sg.h"

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Peak resident set: what the process cost, whatever the library did to malloc. */
static double hwm_mb(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	double kb = 0;
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (!strncmp(line, "VmHWM:", 6))
			kb = atof(line + 6);
	fclose(f);
	return kb / 1024.0;
}

/* Minor page faults so far: the cost of a heap that gives its memory back
 * every frame (sg/pipe.h "Memory"), steadier than frame times here. */
static long minflt(void)
{
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	return ru.ru_minflt;
}

static int num(const char *v, double lo, double hi, double *out)
{
	char *end;
	double x = v ? strtod(v, &end) : 0;
	if (!v || end == v || *end || x < lo || x > hi)
		return -1;
	*out = x;
	return 0;
}

int main(int argc, char **argv)
{
	double leaves = 10000, seconds = 2, warmup = 0.5, frames = 0, t0, t, *ms;
	int w = 800, h = 600, i;
	long n = 0, cap = 1 << 16, f0;
	sg_scene *s;
	sg_pipe *p;
	sg_pipe_config c;
	struct boxes b;
	struct bj j;
	const char *tags[BJ_MAX_TAGS];
	int ntags = 0, li = 0;
	static const struct option longs[] = {
		{"leaves", required_argument, NULL, 'l'}, {"seconds", required_argument, NULL, 's'},
		{"warmup", required_argument, NULL, 'w'}, {"frames", required_argument, NULL, 'f'},
		{"size", required_argument, NULL, 'z'},   {"tag", required_argument, NULL, 't'},
		{NULL, 0, NULL, 0},
	};

	while ((i = getopt_long(argc, argv, "", longs, &li)) != -1) {
		int bad;
		const char *v = optarg;
		switch (i) {
		case 'l': bad = num(v, 1, 1e7, &leaves); break;
		case 's': bad = num(v, 0, 1e4, &seconds); break;
		case 'w': bad = num(v, 0, 1e4, &warmup); break;
		case 'f': bad = num(v, 0, 1e7, &frames); break;
		case 'z': bad = sscanf(v, "%dx%d", &w, &h) != 2 || w < 1 || h < 1 || w > 8192 || h > 8192; break;
		case 't': bad = bj_tag_add(tags, &ntags, v); break;
		default:
			fprintf(stderr, "usage: plain [--leaves N] [--size WxH] [--seconds S] [--warmup S] [--frames F] "
			                "[--tag KEY=VALUE]...\n");
			return 2;
		}
		if (bad) {
			fprintf(stderr, "plain: bad value for --%s\n", longs[li].name);
			return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "plain: unexpected argument %s\n", argv[optind]);
		return 2;
	}
	if (sg_scene_create(NULL, &s) || boxes_build(s, &b, (long)leaves, w, h)) {
		fprintf(stderr, "plain: cannot build the scene: %s\n", sg_errmsg());
		return 1;
	}
	sg_pipe_config_default(&c, w, h);
	if (sg_pipe_create(s, &c, &p)) {
		fprintf(stderr, "plain: %s\n", sg_errmsg());
		return 1;
	}
	ms = malloc(cap * sizeof *ms);
	for (t0 = now(); now() - t0 < warmup;)
		sg_pipe_frame(p, b.root);
	/* --frames F: F frames whatever the time (tests); else S seconds. */
	f0 = minflt();
	for (t0 = now(); ms && n < cap && (frames ? n < frames : now() - t0 < seconds);) {
		t = now();
		if (sg_pipe_frame(p, b.root)) {
			fprintf(stderr, "plain: %s\n", sg_errmsg());
			return 1;
		}
		ms[n++] = (now() - t) * 1e3;
	}
	t = now() - t0;
	qsort(ms, (size_t)n, sizeof *ms, cmp_double);
	bj_begin(&j, stdout, tags, ntags);
	bj_str(&j, "backend", sg_backend_name());
	bj_str(&j, "scenario", "plain");
	bj_int(&j, "leaves", (long)leaves);
	bj_int(&j, "frames", n);
	bj_num(&j, "fps", n / t);
	bj_num(&j, "frame_ms_p50", n ? ms[n / 2] : 0);
	bj_num(&j, "frame_ms_p99", n ? ms[(long)(n * 0.99)] : 0);
	bj_num(&j, "faults_per_frame", n ? (double)(minflt() - f0) / n : 0);
	bj_num(&j, "rss_mb", hwm_mb());
	bj_end(&j);
	free(ms);
	sg_pipe_destroy(p);
	boxes_free(&b);
	sg_scene_destroy(s);
	return n ? 0 : 1;
}
