/**
 * @file
 * sg/model.h — loading model files (OBJ, PLY, STL, glTF and the other
 * formats Assimp reads) into the scene, with optional levels of detail
 * simplified by meshoptimizer.
 *
 * The loader builds a detached subgraph — a loader thread's job in the
 * paper's merge pattern (4.4): load, then sg_node_merge it where it
 * belongs.  Everything is created in one transaction: a file that cannot
 * be read, is malformed, or holds no triangles answers SG_EIO (with
 * Assimp's reason in sg_errmsg()) and creates nothing.
 *
 * Shape of what is built:
 *
 *     returned node        transform that centres and scales the model (opts.size)
 *       └ LOD node         (only with lod_levels > 1) thresholds opts.lod_pixels
 *           └ level k      one per level, finest first
 *               └ mesh     one node per mesh: material diffuse colour, and an
 *                          indexed-triangle primitive with positions, normals
 *
 * Input from outside never takes the process down.  Assimp parses the file
 * in a child process (fork): an Assimp assertion, crash, endless loop or
 * leak on a malformed file ends that process, not the caller's, and the
 * call answers SG_EIO; the child's address space may grow by at most
 * opts.limits.memory and it is killed after opts.limits.seconds.  (The
 * child is a fork of the calling process.  glibc's malloc is safe across
 * fork; an allocator without fork handlers, such as GCC 12's ASan, is not,
 * when another thread is inside it at that moment.  The scene's own
 * reclaimer is kept out of it for the fork; threads the library does not
 * own are not, and a load beside them under such an allocator can end in
 * SG_EIO at the deadline, never in a hang.)  The
 * meshes come back through a pipe and are checked again (counts, finite
 * values, indices in range) before anything is created.  Only regular files are
 * read: a FIFO, device, socket or directory answers SG_EIO at once (the
 * file is opened non-blocking and checked before a byte is read), and so
 * does every file the model refers to (a glTF's .bin, an OBJ's .mtl).
 * Each load is bounded by opts.limits: what the file declares (PLY element
 * counts, STL facet counts, OBJ lines, glTF accessor counts) is checked
 * against the limits and against what the file's size can really hold
 * before Assimp allocates anything, and again on what Assimp built before
 * the library copies it; a load over a limit answers SG_EIO (a file that
 * is too big, or declares more than it holds) or SG_ENOMEM (the estimated
 * memory), with sg_errmsg() naming the limit and both numbers.  The
 * pre-import checks read OBJ, PLY, STL, glTF and glb; other formats Assimp
 * reads are bounded by the file size and the post-import checks only.
 *
 * Called inside the caller's own transaction, the model becomes part of
 * that transaction; a failure then leaves what was made so far in it, and
 * the caller aborts to drop it (transactions have no savepoints).
 *
 * Threads and waiting.  Any thread, several at once.  The file is read and
 * simplified before the writer serialization is taken, so other writers
 * (and on mutex, frames) wait only while the nodes are created: loading is
 * a writer call (sg/txn.h) for that part, and inside a reader section it
 * answers SG_ESTATE.
 */
#ifndef SG_MODEL_H
#define SG_MODEL_H

#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most levels of detail a model is loaded with. */
#define SG_MODEL_MAX_LODS 4

/**
 * Bounds on one sg_model_load.  0 in a field means the workstation default
 * (SG_MODEL_DEFAULT_*), so a zeroed struct is as safe as a defaulted one.
 */
typedef struct sg_model_limits {
	uint64_t file_bytes; /**< largest file read, the model and each file it refers to */
	uint64_t vertices;   /**< vertices declared or built, all meshes together */
	uint64_t faces;      /**< faces (triangles, polygons) declared or built */
	uint64_t memory;     /**< estimated bytes one load allocates: file copies,
	                          Assimp's scene and the library's copies; also the
	                          address space Assimp's process may add */
	uint32_t seconds;    /**< wall time Assimp may take to parse the file */
} sg_model_limits;

#define SG_MODEL_DEFAULT_FILE_BYTES (1ull << 30)   /**< 1 GiB */
#define SG_MODEL_DEFAULT_VERTICES (64ull << 20)    /**< 67 M */
#define SG_MODEL_DEFAULT_FACES (64ull << 20)       /**< 67 M */
#define SG_MODEL_DEFAULT_MEMORY (8ull << 30)       /**< 8 GiB */
#define SG_MODEL_DEFAULT_SECONDS 120u              /**< 2 minutes */

/** How a model is loaded (sg_model_options_default gives the defaults). */
typedef struct sg_model_options {
	int lod_levels;    /**< 1..SG_MODEL_MAX_LODS (default 1) */
	float lod_ratio;   /**< each coarser level keeps about this share of triangles (default 0.25) */
	float lod_pixels[SG_MODEL_MAX_LODS - 1]; /**< projected size switching to the next level
	                                            (default 240, 80, 24) */
	float size;        /**< > 0: scaled so its largest extent is `size`, centred at the
	                      origin (default 1); 0: as in the file */
	sg_model_limits limits; /**< per-call bounds (default: all 0, the workstation defaults) */
} sg_model_options;

/** What was loaded (sg_model_load's `info`). */
typedef struct sg_model_info {
	uint32_t meshes;                             /**< meshes (of the full-detail level) */
	uint32_t vertices;                           /**< vertices of the full-detail level */
	uint32_t triangles;                          /**< triangles of the full-detail level */
	uint32_t lod_triangles[SG_MODEL_MAX_LODS];   /**< triangles per level */
	float min[3];                                /**< bounds in the file's units: smallest corner */
	float max[3];                                /**< bounds in the file's units: largest corner */
} sg_model_info;

/** Fills `opts` with the defaults documented above. */
void sg_model_options_default(sg_model_options *opts);

/**
 * Loads the model file at `path` as a detached subgraph (above) and
 * returns its root in `*out`, and what was loaded in `*info`.  opts and
 * info may be NULL (opts: the defaults).
 *
 * Errors: SG_EINVAL (s, path or out NULL; lod_levels outside
 * 1..SG_MODEL_MAX_LODS, lod_ratio outside (0,1), size negative or not
 * finite), SG_EIO (the file cannot be read, is malformed, has non-finite
 * vertices or bad indices, holds no triangle mesh, is not a regular file,
 * is over a limit of opts.limits, or Assimp fails on it in its process),
 * SG_ENOMEM (also: over limits.memory), and the
 * errors of the writer calls that build it (SG_EFULL, SG_ESTATE, ...).
 */
sg_status sg_model_load(sg_scene *s, const char *path, const sg_model_options *opts, sg_node *out,
                        sg_model_info *info);

#ifdef __cplusplus
}
#endif
#endif
