/*
 * model_import.c — Assimp in a child process (see sg/model.h).
 *
 * Why a process: Assimp 5.2.5 as Debian builds it aborts on its own
 * assertions (ai_assert in TriangulateProcess on a malformed PLY, found by
 * tests/fuzz/fuzz_model.c in seconds), leaks what an importer was filling
 * when it throws (the truncated ASCII STL of assimp/assimp#5946, a PLY
 * with a broken property line), and loops for ever on some truncated
 * binary PLY files.  None of that can be fixed from outside the library,
 * and none of it may take the caller's process down; a forked child can
 * only end.  The child sees the files already read and checked by
 * model_io.c (nothing new is opened by path except what Assimp asks for
 * through the same checked callbacks), runs the import, writes the meshes
 * it found to a pipe and ends with _exit (no atexit, no leak check of
 * Assimp's leftovers: the process is gone).  The parent reads with a
 * deadline, bounds what it accepts by the limits, and checks it again.
 *
 * The child calls only malloc, Assimp and write after fork.  glibc's
 * malloc is made fork-safe by its atfork handlers; GCC 12's ASan allocator
 * has none, so the fork goes through the library's fork gate (fork_gate.c),
 * which keeps the scene's reclaimer out of the allocator at that moment.
 * No lock of the library is taken in the child.
 *
 * Wire format (native byte order: the same machine): a header {status,
 * message, mesh count}, then per mesh {nv, ni, colour[4]} followed by
 * positions (nv*3 floats), normals (nv*3 floats) and indices (ni).
 */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "model_io.h"

/* Present only in a sanitizer build: there the parent may have set a death
 * callback (libFuzzer writes its crash file from one) that must not run in
 * the child. */
extern void __sanitizer_set_death_callback(void (*cb)(void)) __attribute__((weak));

struct wire_head {
	int32_t status; /* SG_OK or SG_EIO */
	char msg[200];
	uint32_t meshes;
};

struct wire_mesh {
	uint32_t nv, ni;
	float colour[4];
};

static int put(int fd, const void *p, size_t n)
{
	const char *c = p;
	while (n) {
		ssize_t w = write(fd, c, n);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			return -1;
		c += w;
		n -= (size_t)w;
	}
	return 0;
}

/* The child may add at most limits.memory to the address space it
 * inherited (the sanitizers' shadow included: it is already mapped). */
static void child_limit(const struct mio *io)
{
	unsigned long pages = 0;
	struct rlimit r;
	FILE *f = fopen("/proc/self/statm", "r");
	if (f) {
		if (fscanf(f, "%lu", &pages) != 1)
			pages = 0;
		fclose(f);
	}
	if (!pages)
		return;
	r.rlim_cur = r.rlim_max = (rlim_t)pages * (rlim_t)sysconf(_SC_PAGESIZE) + (rlim_t)io->lim.memory;
	setrlimit(RLIMIT_AS, &r);
}

static void child(struct mio *io, const char *path, unsigned flags, int fd)
{
	struct wire_head h;
	struct aiFileIO aio;
	const struct aiScene *sc;
	unsigned i, f;
	static const int fatal[] = {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP};
	memset(&h, 0, sizeof h);
	/* Inherited handlers (a sanitizer's, a fuzzer's, the application's)
	 * belong to the parent: here a fatal signal only ends the child. */
	for (i = 0; i < sizeof fatal / sizeof fatal[0]; i++)
		signal(fatal[i], SIG_DFL);
	if (__sanitizer_set_death_callback)
		__sanitizer_set_death_callback(NULL);
	child_limit(io);
	mio_aifileio(io, &aio);
	sc = aiImportFileEx(path, flags, &aio);
	if (!sc) {
		h.status = io->st != SG_OK ? io->st : SG_EIO;
		if (io->st != SG_OK)
			snprintf(h.msg, sizeof h.msg, "%s", io->msg);
		else
			snprintf(h.msg, sizeof h.msg, "sg_model_load: %s: %s", path, aiGetErrorString());
		put(fd, &h, sizeof h);
		_exit(0);
	}
	for (i = 0; i < sc->mNumMeshes; i++) {
		const struct aiMesh *am = sc->mMeshes[i];
		if ((am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) && am->mNumVertices && am->mNormals)
			h.meshes++;
	}
	if (put(fd, &h, sizeof h))
		_exit(1);
	for (i = 0; i < sc->mNumMeshes; i++) {
		const struct aiMesh *am = sc->mMeshes[i];
		struct aiColor4D c = {0.8f, 0.8f, 0.8f, 1};
		struct wire_mesh wm;
		unsigned v;
		if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || !am->mNumVertices || !am->mNormals)
			continue;
		uint64_t ni = 0;
		wm.nv = am->mNumVertices;
		for (f = 0; f < am->mNumFaces; f++)
			ni += am->mFaces[f].mNumIndices == 3 ? 3 : 0; /* points and lines of a mixed mesh: dropped */
		if (ni > UINT32_MAX)
			_exit(1);
		wm.ni = (uint32_t)ni;
		if (am->mMaterialIndex < sc->mNumMaterials)
			aiGetMaterialColor(sc->mMaterials[am->mMaterialIndex], AI_MATKEY_COLOR_DIFFUSE, &c);
		wm.colour[0] = c.r;
		wm.colour[1] = c.g;
		wm.colour[2] = c.b;
		wm.colour[3] = 1;
		if (put(fd, &wm, sizeof wm))
			_exit(1);
		/* ai_real is float in Debian's build: aiVector3D is three floats. */
		for (v = 0; v < wm.nv; v++)
			if (put(fd, &am->mVertices[v], 3 * sizeof(float)))
				_exit(1);
		for (v = 0; v < wm.nv; v++)
			if (put(fd, &am->mNormals[v], 3 * sizeof(float)))
				_exit(1);
		for (f = 0; f < am->mNumFaces; f++)
			if (am->mFaces[f].mNumIndices == 3 && put(fd, am->mFaces[f].mIndices, 3 * sizeof(uint32_t)))
				_exit(1);
	}
	_exit(0);
}

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Reads n bytes before the deadline: 0, or -1 (ended early), -2 (late). */
static int get(int fd, void *p, size_t n, double deadline)
{
	char *c = p;
	while (n) {
		struct pollfd pf = {fd, POLLIN, 0};
		double left = deadline - now();
		ssize_t r;
		int pr;
		if (left <= 0)
			return -2;
		pr = poll(&pf, 1, (int)(left * 1000) + 1);
		if (pr < 0 && errno == EINTR)
			continue;
		if (pr == 0)
			return -2;
		if (pr < 0)
			return -1;
		r = read(fd, c, n);
		if (r < 0 && (errno == EINTR || errno == EAGAIN))
			continue;
		if (r <= 0)
			return -1;
		c += r;
		n -= (size_t)r;
	}
	return 0;
}

/* *cut: 1 when the child ended before a full answer, 2 when it was late
 * (no message set then: the caller words it). */
static sg_status read_meshes(struct mio *io, int fd, double deadline, struct mesh **out, unsigned *count, int *cut)
{
	struct wire_head h;
	struct mesh *m = NULL;
	uint64_t tv = 0, ti = 0;
	unsigned i;
	int r;
	sg_status st;
	if ((r = get(fd, &h, sizeof h, deadline))) {
		*cut = r == -2 ? 2 : 1;
		return SG_EIO;
	}
	h.msg[sizeof h.msg - 1] = 0;
	if (h.status != SG_OK)
		return sgi_err(h.status == SG_ENOMEM ? SG_ENOMEM : SG_EIO, "%s", h.msg);
	if (!h.meshes)
		return sgi_err(SG_EIO, "sg_model_load: the file holds no triangle mesh with normals");
	if (h.meshes > io->lim.faces)
		return sgi_err(SG_EIO, "sg_model_load: %u meshes, over limit faces %llu", h.meshes,
		              (unsigned long long)io->lim.faces);
	if (!(m = sgi_calloc(h.meshes, sizeof *m)))
		return sgi_err(SG_ENOMEM, "sg_model_load");
	for (i = 0; i < h.meshes; i++) {
		struct wire_mesh wm;
		if ((r = get(fd, &wm, sizeof wm, deadline)))
			goto short_read;
		tv += wm.nv;
		ti += wm.ni;
		/* What Assimp built, against the limits, before taking it. */
		if ((st = mio_check_counts(io, tv, ti / 3, "the model has")) != SG_OK) {
			meshes_free(m, h.meshes);
			return st;
		}
		m[i].nv = wm.nv;
		m[i].ni[0] = wm.ni;
		memcpy(m[i].colour, wm.colour, sizeof wm.colour);
		m[i].pos = sgi_malloc((size_t)wm.nv * 3 * sizeof(float));
		m[i].nrm = sgi_malloc((size_t)wm.nv * 3 * sizeof(float));
		m[i].idx[0] = sgi_malloc((size_t)wm.ni * sizeof(uint32_t) + 1);
		if (!m[i].pos || !m[i].nrm || !m[i].idx[0]) {
			meshes_free(m, h.meshes);
			return sgi_err(SG_ENOMEM, "sg_model_load");
		}
		if ((r = get(fd, m[i].pos, (size_t)wm.nv * 3 * sizeof(float), deadline)) ||
		    (r = get(fd, m[i].nrm, (size_t)wm.nv * 3 * sizeof(float), deadline)) ||
		    (r = get(fd, m[i].idx[0], (size_t)wm.ni * sizeof(uint32_t), deadline)))
			goto short_read;
	}
	*out = m;
	*count = h.meshes;
	return SG_OK;
short_read:
	meshes_free(m, h.meshes);
	*cut = r == -2 ? 2 : 1;
	return SG_EIO;
}

sg_status mio_import(struct mio *io, const char *path, unsigned flags, struct mesh **out, unsigned *n)
{
	int fds[2], ws = 0, cut = 0;
	pid_t pid;
	sg_status st;
	double deadline = now() + io->lim.seconds;
	if (pipe2(fds, O_CLOEXEC) != 0)
		return sgi_err(SG_EIO, "sg_model_load: pipe: %s", strerror(errno));
	if ((pid = sgi_fork()) < 0) {
		int e = errno;
		close(fds[0]);
		close(fds[1]);
		return sgi_err(e == ENOMEM || e == EAGAIN ? SG_ENOMEM : SG_EIO, "sg_model_load: fork: %s", strerror(e));
	}
	if (pid == 0) {
		close(fds[0]);
		child(io, path, flags, fds[1]);
	}
	close(fds[1]);
	st = read_meshes(io, fds[0], deadline, out, n, &cut);
	close(fds[0]);
	if (st != SG_OK)
		kill(pid, SIGKILL); /* late, or sent something we refused */
	while (waitpid(pid, &ws, 0) < 0 && errno == EINTR)
		;
	if (cut == 2)
		return sgi_err(SG_EIO, "sg_model_load: %s: Assimp took more than %u s, over limit seconds", path,
		              io->lim.seconds);
	if (cut == 1) {
		/* The child ended without a full answer: Assimp aborted, crashed
		 * or ran out of the address space it was given. */
		if (WIFSIGNALED(ws))
			return sgi_err(SG_EIO, "sg_model_load: %s: Assimp ended on signal %d (%s) parsing it", path,
			              WTERMSIG(ws), WTERMSIG(ws) == SIGABRT ? "an assertion or out of memory" : "a crash");
		return sgi_err(SG_EIO, "sg_model_load: %s: Assimp ended without an answer (exit %d)", path,
		              WIFEXITED(ws) ? WEXITSTATUS(ws) : -1);
	}
	if (st == SG_OK && (!WIFEXITED(ws) || WEXITSTATUS(ws) != 0)) {
		meshes_free(*out, *n);
		return sgi_err(SG_EIO, "sg_model_load: %s: Assimp's process failed after its answer", path);
	}
	return st;
}

/* Meshes are made here (the child's output); model.c frees them with this
 * too. */
void meshes_free(struct mesh *m, unsigned n)
{
	unsigned i, k;
	for (i = 0; m && i < n; i++) {
		sgi_free(m[i].pos);
		sgi_free(m[i].nrm);
		for (k = 0; k < SG_MODEL_MAX_LODS; k++)
			sgi_free(m[i].idx[k]);
	}
	sgi_free(m);
}
