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

/** How a model is loaded (sg_model_options_default gives the defaults). */
typedef struct sg_model_options {
	int lod_levels;    /**< 1..SG_MODEL_MAX_LODS (default 1) */
	float lod_ratio;   /**< each coarser level keeps about this share of triangles (default 0.25) */
	float lod_pixels[SG_MODEL_MAX_LODS - 1]; /**< projected size switching to the next level
	                                            (default 240, 80, 24) */
	float size;        /**< > 0: scaled so its largest extent is `size`, centred at the
	                      origin (default 1); 0: as in the file */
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
 * vertices or bad indices, or holds no triangle mesh), SG_ENOMEM, and the
 * errors of the writer calls that build it (SG_EFULL, SG_ESTATE, ...).
 */
sg_status sg_model_load(sg_scene *s, const char *path, const sg_model_options *opts, sg_node *out,
                        sg_model_info *info);

#ifdef __cplusplus
}
#endif
#endif
