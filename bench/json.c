/* json.c — see json.h. */
#include "json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int bj_tag_add(const char **tags, int *n, const char *kv)
{
	const char *eq = strchr(kv, '=');
	if (!eq || eq == kv || *n >= BJ_MAX_TAGS)
		return -1;
	tags[(*n)++] = kv;
	return 0;
}

static void put_str(FILE *f, const char *s, size_t len)
{
	size_t i;
	fputc('"', f);
	for (i = 0; i < len; i++) {
		unsigned char c = (unsigned char)s[i];
		if (c == '"' || c == '\\')
			fprintf(f, "\\%c", c);
		else if (c < 0x20)
			fprintf(f, "\\u%04x", c);
		else
			fputc(c, f);
	}
	fputc('"', f);
}

/* Starts a field; 0 when a tag of that name has it already. */
static int key(struct bj *j, const char *k)
{
	int i;
	for (i = 0; i < j->ntags; i++) {
		size_t len = (size_t)(strchr(j->tags[i], '=') - j->tags[i]);
		if (strlen(k) == len && !strncmp(j->tags[i], k, len))
			return 0;
	}
	fputc(j->n++ ? ',' : '{', j->f);
	put_str(j->f, k, strlen(k));
	fputc(':', j->f);
	return 1;
}

void bj_begin(struct bj *j, FILE *f, const char *const *tags, int ntags)
{
	int i;
	j->f = f;
	j->n = 0;
	j->tags = NULL;
	j->ntags = 0;
	for (i = 0; i < ntags; i++) {
		const char *eq = strchr(tags[i], '=');
		char *end;
		double v = strtod(eq + 1, &end);
		fputc(j->n++ ? ',' : '{', f);
		put_str(f, tags[i], (size_t)(eq - tags[i]));
		fputc(':', f);
		/* A number as JSON spells it (no hex, no leading '+'), else a string. */
		if ((eq[1] == '-' || (eq[1] >= '0' && eq[1] <= '9')) && !*end && isfinite(v) &&
		    strspn(eq + 1, "-0123456789.eE+") == strlen(eq + 1))
			fputs(eq + 1, f);
		else
			put_str(f, eq + 1, strlen(eq + 1));
	}
	j->tags = tags;
	j->ntags = ntags;
}

void bj_str(struct bj *j, const char *k, const char *val)
{
	if (key(j, k))
		put_str(j->f, val ? val : "", val ? strlen(val) : 0);
}

void bj_int(struct bj *j, const char *k, long long val)
{
	if (key(j, k))
		fprintf(j->f, "%lld", val);
}

void bj_num(struct bj *j, const char *k, double val)
{
	if (key(j, k)) {
		if (isfinite(val))
			fprintf(j->f, "%.7g", val);
		else
			fputs("null", j->f);
	}
}

void bj_end(struct bj *j)
{
	fputs(j->n ? "}\n" : "{}\n", j->f);
	fflush(j->f);
}
