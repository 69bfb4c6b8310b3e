/*
 * model_io.c — bounded file access for sg_model_load (see model_io.h).
 *
 * Why everything is read through here rather than by Assimp: Assimp opens
 * any path with fopen, which blocks for ever on a FIFO and reads a device
 * until it ends, and several of its importers reserve what a header
 * declares before reading a byte of the body (an ASCII PLY declaring two
 * billion vertices reserves ~23 GiB).  So the library stats each path
 * before opening it, opens it non-blocking and checks it again (the path
 * may have changed in between), reads at most what fstat said, and scans
 * the declared counts of the formats it knows against the limits and
 * against what the bytes can hold.
 */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "model_io.h"

void mio_init(struct mio *io, const sg_model_limits *lim)
{
	memset(io, 0, sizeof *io);
	if (lim)
		io->lim = *lim;
	if (!io->lim.file_bytes)
		io->lim.file_bytes = SG_MODEL_DEFAULT_FILE_BYTES;
	if (!io->lim.vertices)
		io->lim.vertices = SG_MODEL_DEFAULT_VERTICES;
	if (!io->lim.faces)
		io->lim.faces = SG_MODEL_DEFAULT_FACES;
	if (!io->lim.memory)
		io->lim.memory = SG_MODEL_DEFAULT_MEMORY;
	if (!io->lim.seconds)
		io->lim.seconds = SG_MODEL_DEFAULT_SECONDS;
}

void mio_free(struct mio *io)
{
	struct mio_file *f = io->files, *nx;
	for (; f; f = nx) {
		nx = f->next;
		sgi_free(f->name);
		sgi_free(f->data);
		sgi_free(f);
	}
	io->files = NULL;
}

static const char *kind_of(mode_t m)
{
	return S_ISDIR(m) ? "a directory" : S_ISFIFO(m) ? "a FIFO" : S_ISSOCK(m) ? "a socket"
	     : S_ISCHR(m) || S_ISBLK(m) ? "a device" : "not a regular file";
}

sg_status mio_read(struct mio *io, const char *path, struct mio_file **out)
{
	struct mio_file *f;
	struct stat sb;
	size_t got = 0;
	int fd;
	for (f = io->files; f; f = f->next)
		if (!strcmp(f->name, path)) {
			*out = f;
			return SG_OK;
		}
	/* stat first: opening a device or FIFO may itself block or act. */
	if (stat(path, &sb) != 0)
		return sgi_err(SG_EIO, "sg_model_load: %s: %s", path, strerror(errno));
	if (!S_ISREG(sb.st_mode))
		return sgi_err(SG_EIO, "sg_model_load: %s is %s", path, kind_of(sb.st_mode));
	if ((fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)) < 0)
		return sgi_err(SG_EIO, "sg_model_load: %s: %s", path, strerror(errno));
	if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
		close(fd);
		return sgi_err(SG_EIO, "sg_model_load: %s is %s", path, kind_of(sb.st_mode));
	}
	if ((uint64_t)sb.st_size > io->lim.file_bytes) {
		close(fd);
		return sgi_err(SG_EIO, "sg_model_load: %s is %lld bytes, over limit file_bytes %llu", path,
		              (long long)sb.st_size, (unsigned long long)io->lim.file_bytes);
	}
	if (io->bytes + (uint64_t)sb.st_size > io->lim.memory) {
		close(fd);
		return sgi_err(SG_ENOMEM, "sg_model_load: files of %llu bytes, over limit memory %llu",
		              (unsigned long long)(io->bytes + (uint64_t)sb.st_size),
		              (unsigned long long)io->lim.memory);
	}
	if (!(f = sgi_calloc(1, sizeof *f)) || !(f->name = sgi_malloc(strlen(path) + 1)) ||
	    !(f->data = sgi_malloc((size_t)sb.st_size + 1))) {
		close(fd);
		if (f) {
			sgi_free(f->name);
			sgi_free(f);
		}
		return sgi_err(SG_ENOMEM, "sg_model_load");
	}
	strcpy(f->name, path);
	/* At most what fstat said: a file that grows while read is cut there. */
	while (got < (size_t)sb.st_size) {
		ssize_t r = read(fd, f->data + got, (size_t)sb.st_size - got);
		if (r < 0 && errno == EINTR)
			continue;
		if (r < 0) {
			int e = errno;
			close(fd);
			sgi_free(f->name);
			sgi_free(f->data);
			sgi_free(f);
			return sgi_err(SG_EIO, "sg_model_load: %s: %s", path, strerror(e));
		}
		if (r == 0)
			break;
		got += (size_t)r;
	}
	close(fd);
	f->data[got] = 0; /* the scans below may treat the text as a string */
	f->len = got;
	io->bytes += got;
	f->next = io->files;
	io->files = f;
	*out = f;
	return SG_OK;
}

/* ------------------------------------------------------- declared counts */

static uint64_t sat_add(uint64_t a, uint64_t b) { return a + b < a ? UINT64_MAX : a + b; }
static uint64_t sat_mul(uint64_t a, uint64_t b) { return b && a > UINT64_MAX / b ? UINT64_MAX : a * b; }

struct counts {
	uint64_t vertices, faces, other; /* other: elements of other kinds, memory only */
};

static const char *ext_of(const char *name)
{
	const char *dot = strrchr(name, '.'), *slash = strrchr(name, '/');
	return dot && (!slash || dot > slash) ? dot + 1 : "";
}

static int ext_is(const char *name, const char *e) { return !strcasecmp(ext_of(name), e); }

/* Next line of [p, end) into line (cut to its size); returns past it. */
static const unsigned char *next_line(const unsigned char *p, const unsigned char *end, char *line, size_t n)
{
	size_t k = 0;
	while (p < end && *p != '\n') {
		if (k + 1 < n)
			line[k++] = (char)*p;
		p++;
	}
	line[k] = 0;
	return p < end ? p + 1 : p;
}

static int ply_type_size(const char *t)
{
	static const struct { const char *name; int size; } types[] = {
		{"char", 1}, {"uchar", 1}, {"int8", 1}, {"uint8", 1}, {"short", 2}, {"ushort", 2},
		{"int16", 2}, {"uint16", 2}, {"int", 4}, {"uint", 4}, {"int32", 4}, {"uint32", 4},
		{"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8},
	};
	size_t i;
	for (i = 0; i < sizeof types / sizeof types[0]; i++)
		if (!strcmp(t, types[i].name))
			return types[i].size;
	return 0;
}

/*
 * PLY: every element's count against the limits, and against the body:
 * in binary each instance takes at least the sum of its scalar sizes and
 * list-count sizes (a list at its smallest, no entries; Assimp 5.2.5 also
 * loops for ever on a binary body shorter than its header says); in ASCII
 * each property takes at least one character and one separator.
 */
static sg_status scan_ply(const struct mio *io, const struct mio_file *f, struct counts *c)
{
	const unsigned char *p = f->data, *end = f->data + f->len;
	char line[512];
	uint64_t need = 0, count = 0, props = 0, minsize = 0;
	int binary = 0, ok = 0, vertex = 0, face = 0;
	p = next_line(p, end, line, sizeof line); /* "ply" */
	for (;;) {
		char a[64], b[64], d[64];
		long long n;
		int last = p >= end;
		if (!last)
			p = next_line(p, end, line, sizeof line);
		if (last || !strncmp(line, "element", 7) || !strncmp(line, "end_header", 10)) {
			/* close the element before */
			uint64_t per = binary ? minsize : 2 * props;
			need = sat_add(need, sat_mul(count, per ? per : 1));
			if (vertex)
				c->vertices = sat_add(c->vertices, count);
			else if (face)
				c->faces = sat_add(c->faces, count);
			else
				c->other = sat_add(c->other, count);
			count = props = minsize = 0;
			vertex = face = 0;
		}
		if (last)
			break;
		if (!strncmp(line, "end_header", 10)) {
			ok = 1;
			break;
		}
		if (sscanf(line, "format %63s", a) == 1)
			binary = strncmp(a, "binary", 6) == 0;
		else if (sscanf(line, "element %63s %lld", a, &n) == 2) {
			count = n < 0 ? 0 : (uint64_t)n;
			vertex = !strcmp(a, "vertex");
			face = !strcmp(a, "face") || !strcmp(a, "tristrips");
		} else if (sscanf(line, "property list %63s %63s %63s", a, b, d) == 3) {
			props++;
			minsize += (uint64_t)ply_type_size(a);
		} else if (sscanf(line, "property %63s %63s", a, b) == 2) {
			props++;
			minsize += (uint64_t)ply_type_size(a);
		}
	}
	if (!ok)
		return sgi_err(SG_EIO, "sg_model_load: %s: PLY header has no end_header line", f->name);
	/* The limits first: their message says more than the body's size. */
	{
		sg_status st = mio_check_counts(io, sat_add(c->vertices, c->other), c->faces, "the file declares");
		if (st != SG_OK)
			return st;
	}
	{
		uint64_t body = (uint64_t)(end - p);
		/* The last ASCII property needs no separator after it. */
		if (need > body + 1)
			return sgi_err(SG_EIO, "sg_model_load: %s: PLY body holds %llu bytes, its header needs at least %llu",
			              f->name, (unsigned long long)body, (unsigned long long)need);
	}
	return SG_OK;
}

/* STL: binary when the size is exactly 84 + 50 per facet (Assimp's own
 * test); ASCII otherwise, counted by its words. */
static void scan_stl(const struct mio_file *f, struct counts *c)
{
	const unsigned char *p = f->data, *end = f->data + f->len;
	if (f->len >= 84) {
		uint32_t n = (uint32_t)p[80] | (uint32_t)p[81] << 8 | (uint32_t)p[82] << 16 | (uint32_t)p[83] << 24;
		if (84 + 50 * (uint64_t)n == f->len) {
			c->faces = sat_add(c->faces, n);
			c->vertices = sat_add(c->vertices, 3 * (uint64_t)n);
			return;
		}
	}
	while (p < end) {
		while (p < end && isspace(*p))
			p++;
		if (end - p >= 6 && !memcmp(p, "vertex", 6))
			c->vertices++;
		else if (end - p >= 5 && !memcmp(p, "facet", 5))
			c->faces++;
		while (p < end && !isspace(*p))
			p++;
	}
}

/* OBJ: Assimp makes one vertex per face corner before joining them, and
 * triangulation makes n - 2 triangles of an n-gon. */
static void scan_obj(const struct mio_file *f, struct counts *c)
{
	const unsigned char *p = f->data, *end = f->data + f->len;
	while (p < end) {
		int kind = 0;
		uint64_t words = 0;
		while (p < end && (*p == ' ' || *p == '\t'))
			p++;
		if (end - p >= 2 && isspace(p[1]))
			kind = p[0] == 'v' ? 'v' : (p[0] == 'f' || p[0] == 'l' || p[0] == 'p') ? 'f' : 0;
		while (p < end && *p != '\n') {
			while (p < end && *p != '\n' && isspace(*p))
				p++;
			if (p < end && *p != '\n') {
				words++;
				while (p < end && !isspace(*p))
					p++;
			}
		}
		if (p < end)
			p++;
		if (kind == 'v')
			c->vertices++;
		else if (kind == 'f' && words > 1) {
			c->vertices = sat_add(c->vertices, words - 1);
			c->faces = sat_add(c->faces, words > 3 ? words - 3 : 1);
		}
	}
}

/* glTF, glb: every accessor's "count" and every buffer's "byteLength" in
 * the JSON, summed (an upper bound: not each accessor is a vertex array). */
static sg_status scan_gltf(const struct mio *io, const struct mio_file *f, struct counts *c)
{
	const unsigned char *p = f->data, *end = f->data + f->len;
	uint64_t bytes = 0;
	if (f->len >= 20 && !memcmp(p, "glTF", 4)) { /* glb: the JSON chunk */
		uint64_t jl = (uint64_t)p[12] | (uint64_t)p[13] << 8 | (uint64_t)p[14] << 16 | (uint64_t)p[15] << 24;
		p += 20;
		if (jl < (uint64_t)(end - p))
			end = p + jl;
	}
	for (; p < end; p++) {
		int cnt = end - p >= 7 && !memcmp(p, "\"count\"", 7);
		int bl = end - p >= 12 && !memcmp(p, "\"byteLength\"", 12);
		uint64_t v = 0;
		if (!cnt && !bl)
			continue;
		p += cnt ? 7 : 12;
		while (p < end && (isspace(*p) || *p == ':'))
			p++;
		while (p < end && isdigit(*p)) {
			v = sat_add(sat_mul(v, 10), (uint64_t)(*p - '0'));
			p++;
		}
		if (cnt) {
			c->vertices = sat_add(c->vertices, v);
			c->faces = sat_add(c->faces, v / 3);
		} else {
			if (v > io->lim.file_bytes)
				return sgi_err(SG_EIO, "sg_model_load: %s: a glTF buffer of %llu bytes, over limit file_bytes %llu",
				              f->name, (unsigned long long)v, (unsigned long long)io->lim.file_bytes);
			bytes = sat_add(bytes, v);
		}
		p--;
	}
	c->other = sat_add(c->other, bytes / SGI_MIO_VERTEX_BYTES + 1);
	return SG_OK;
}

sg_status mio_check_counts(const struct mio *io, uint64_t vertices, uint64_t faces, const char *what)
{
	uint64_t mem;
	if (vertices > io->lim.vertices)
		return sgi_err(SG_EIO, "sg_model_load: %s %llu vertices, over limit vertices %llu", what,
		              (unsigned long long)vertices, (unsigned long long)io->lim.vertices);
	if (faces > io->lim.faces)
		return sgi_err(SG_EIO, "sg_model_load: %s %llu faces, over limit faces %llu", what,
		              (unsigned long long)faces, (unsigned long long)io->lim.faces);
	mem = sat_add(io->bytes, sat_add(sat_mul(vertices, SGI_MIO_VERTEX_BYTES), sat_mul(faces, SGI_MIO_FACE_BYTES)));
	if (mem > io->lim.memory)
		return sgi_err(SG_ENOMEM, "sg_model_load: %s would need about %llu bytes, over limit memory %llu", what,
		              (unsigned long long)mem, (unsigned long long)io->lim.memory);
	return SG_OK;
}

sg_status mio_prescan(struct mio *io, const struct mio_file *f)
{
	struct counts c = {0, 0, 0};
	sg_status st;
	/* Each scanner that Assimp might pick runs: by extension first (as
	 * Assimp chooses), and by content. */
	if (f->len >= 3 && !memcmp(f->data, "ply", 3)) {
		if ((st = scan_ply(io, f, &c)) != SG_OK)
			return st;
	}
	if (ext_is(f->name, "stl") || (f->len >= 5 && !memcmp(f->data, "solid", 5)))
		scan_stl(f, &c);
	if (ext_is(f->name, "obj"))
		scan_obj(f, &c);
	if (ext_is(f->name, "gltf") || ext_is(f->name, "glb") || (f->len >= 4 && !memcmp(f->data, "glTF", 4))) {
		if ((st = scan_gltf(io, f, &c)) != SG_OK)
			return st;
	}
	/* Elements of other kinds are reserved too: they count as vertices
	 * for the memory estimate and against the vertex limit. */
	return mio_check_counts(io, sat_add(c.vertices, c.other), c.faces, "the file declares");
}

/* ------------------------------------------------ Assimp's file callbacks */

struct mio_stream {
	const struct mio_file *f;
	size_t pos;
};

static size_t s_read(struct aiFile *af, char *buf, size_t size, size_t n)
{
	struct mio_stream *s = (struct mio_stream *)af->UserData;
	size_t left = s->f->len - s->pos, k;
	if (!size)
		return 0;
	k = left / size < n ? left / size : n;
	memcpy(buf, s->f->data + s->pos, k * size);
	s->pos += k * size;
	return k;
}

static size_t s_write(struct aiFile *af, const char *buf, size_t size, size_t n)
{
	(void)af, (void)buf, (void)size, (void)n;
	return 0;
}

static size_t s_tell(struct aiFile *af) { return ((struct mio_stream *)af->UserData)->pos; }
static size_t s_size(struct aiFile *af) { return ((struct mio_stream *)af->UserData)->f->len; }
static void s_flush(struct aiFile *af) { (void)af; }

static enum aiReturn s_seek(struct aiFile *af, size_t off, enum aiOrigin o)
{
	struct mio_stream *s = (struct mio_stream *)af->UserData;
	size_t base = o == aiOrigin_SET ? 0 : o == aiOrigin_CUR ? s->pos : s->f->len;
	if (o != aiOrigin_SET && o != aiOrigin_CUR && o != aiOrigin_END)
		return aiReturn_FAILURE;
	if (off > s->f->len - base) /* also catches Assimp's "negative" offsets */
		return aiReturn_FAILURE;
	s->pos = base + off;
	return aiReturn_SUCCESS;
}

static struct aiFile *s_open(struct aiFileIO *aio, const char *name, const char *mode)
{
	struct mio *io = (struct mio *)aio->UserData;
	struct mio_file *f;
	struct aiFile *af;
	struct mio_stream *s;
	sg_status st;
	struct stat sb;
	if (!name || !mode || strchr(mode, 'w') || strchr(mode, 'a') || strchr(mode, '+'))
		return NULL;
	if (stat(name, &sb) != 0)
		return NULL; /* Assimp probes for files that may be absent (an .mtl) */
	if ((st = mio_read(io, name, &f)) != SG_OK) {
		/* Kept for the caller: Assimp's own message would only say the
		 * file could not be opened. */
		if (io->st == SG_OK) {
			/* Without sgi_err's ": <strerror>" tail: it is added again. */
			size_t n = strlen(sg_errmsg()), t = strlen(sg_strerror(st)) + 2;
			io->st = st;
			snprintf(io->msg, sizeof io->msg, "%.*s", (int)(n > t ? n - t : n), sg_errmsg());
		}
		return NULL;
	}
	if (!(af = sgi_calloc(1, sizeof *af + sizeof *s)))
		return NULL;
	s = (struct mio_stream *)(af + 1);
	s->f = f;
	af->ReadProc = s_read;
	af->WriteProc = s_write;
	af->TellProc = s_tell;
	af->FileSizeProc = s_size;
	af->SeekProc = s_seek;
	af->FlushProc = s_flush;
	af->UserData = (aiUserData)s;
	return af;
}

static void s_close(struct aiFileIO *aio, struct aiFile *af)
{
	(void)aio;
	sgi_free(af);
}

void mio_aifileio(struct mio *io, struct aiFileIO *out)
{
	out->OpenProc = s_open;
	out->CloseProc = s_close;
	out->UserData = (aiUserData)io;
}
