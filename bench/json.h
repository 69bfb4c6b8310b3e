/*
 * json.h — the one-line JSON record every bench program prints (one object
 * per run, read by bench/report.py), written with escaping.
 *
 *   struct bj j;
 *   bj_begin(&j, stdout, tags, ntags);  // tags: "key=value" from --tag
 *   bj_str(&j, "backend", "rcu");
 *   bj_int(&j, "frames", 120);
 *   bj_num(&j, "fps", 55.5);            // NaN or infinity: null
 *   bj_end(&j);                         // "}\n"
 *
 * Tags come first and win: a later field of the same name is left out, so
 * a script labels or renames a run's fields (--tag rep=2, --tag
 * how=ranks-latency) without patching the output.  A tag's value is a
 * number when it reads whole as one, else a string.
 */
#ifndef BENCH_JSON_H
#define BENCH_JSON_H

#include <stdio.h>

#define BJ_MAX_TAGS 16

struct bj {
	FILE *f;
	int n;                      /* fields written so far */
	const char *const *tags;
	int ntags;
};

/* Adds "key=value" to tags[*n] (at most BJ_MAX_TAGS); 0, or -1 when it is
 * not key=value or there is no room. */
int bj_tag_add(const char **tags, int *n, const char *kv);

void bj_begin(struct bj *j, FILE *f, const char *const *tags, int ntags);
void bj_str(struct bj *j, const char *key, const char *val);
void bj_int(struct bj *j, const char *key, long long val);
void bj_num(struct bj *j, const char *key, double val);
void bj_end(struct bj *j);

#endif
