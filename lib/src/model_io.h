/*
 * model_io.h — bounded file access for one sg_model_load (model_io.c).
 *
 * Assimp never opens a file itself: every file it asks for (the model,
 * a glTF's .bin, an OBJ's .mtl) is read whole through mio_read, which
 * refuses what is not a regular file before opening it and what is over
 * limits.file_bytes before reading it, and is then served from memory
 * through the aiFileIO callbacks.  mio_prescan checks what the model file
 * declares against the limits before Assimp allocates anything.
 */
#ifndef SGI_MODEL_IO_H
#define SGI_MODEL_IO_H

#include <assimp/cfileio.h>

#include "internal.h"
#include "sg/model.h"

/* Estimated bytes per vertex and per face of one load, all copies
 * together: Assimp's mesh and its post-processing (join, smooth normals,
 * pre-transform), the library's copies and the primitives' arrays. */
#define SGI_MIO_VERTEX_BYTES 128u
#define SGI_MIO_FACE_BYTES 64u

struct mesh { /* one triangle mesh, as Assimp gave it, then with its levels */
	float *pos, *nrm; /* nv * 3 */
	uint32_t nv;
	uint32_t *idx[SG_MODEL_MAX_LODS];
	uint32_t ni[SG_MODEL_MAX_LODS];
	float colour[4];
};

void meshes_free(struct mesh *m, unsigned n); /* model_import.c */

struct mio_file { /* one file read whole */
	char *name;
	unsigned char *data;
	size_t len;
	struct mio_file *next;
};

struct mio {
	sg_model_limits lim;    /* resolved: no zeros */
	struct mio_file *files; /* every file read, the model first */
	uint64_t bytes;         /* their sizes together */
	sg_status st;           /* first refusal inside Assimp's callbacks */
	char msg[200];          /* and its message */
};

void mio_init(struct mio *io, const sg_model_limits *lim);
void mio_free(struct mio *io);
/* Reads path whole (once; later calls find it); SG_EIO for a file that is
 * not regular or is over the limit. */
sg_status mio_read(struct mio *io, const char *path, struct mio_file **out);
/* Checks the model file's declared counts against the limits. */
sg_status mio_prescan(struct mio *io, const struct mio_file *f);
/* Checks counts Assimp built (after the import, before copying). */
sg_status mio_check_counts(const struct mio *io, uint64_t vertices, uint64_t faces, const char *what);
/* Callbacks that serve Assimp from io. */
void mio_aifileio(struct mio *io, struct aiFileIO *out);
/* Runs Assimp on path in a child process (model_import.c); out: the
 * triangle meshes with normals (level 0 only), not yet checked. */
sg_status mio_import(struct mio *io, const char *path, unsigned flags, struct mesh **out, unsigned *n);

#endif
