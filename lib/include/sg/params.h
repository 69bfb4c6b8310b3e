/**
 * @file
 * sg/params.h — scene parameters and render properties carried by nodes.
 *
 * Scene parameters (cameras, lights, background, fog, clip planes) take
 * effect for the node's subtree, as OpenRM's did: a camera on a node defines
 * the view for everything below it; lights, fog and clip planes apply below
 * the node and are undone after it.  Render properties (material, line
 * width, point size, shading) are inherited down the tree field by field:
 * a field that a node does not set is taken from its nearest ancestor that
 * does.  Each setter copies its argument; NULL clears.
 *
 * Every setter here is a writer call and every getter a getter, as
 * sg/txn.h defines them (threads, waits, common errors); a setter answers
 * SG_EINVAL for an argument that is malformed (out of range, not finite,
 * a degenerate camera) and changes nothing.
 */
#ifndef SG_PARAMS_H
#define SG_PARAMS_H

#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A 3D camera's projection. */
typedef enum sg_projection {
	SG_PERSPECTIVE = 0, /**< perspective, fovy_deg */
	SG_ORTHOGRAPHIC     /**< orthographic, ortho_height */
} sg_projection;

/** A 3D camera (sg_node_set_camera3d), in the node's frame. */
typedef struct sg_camera3d {
	float eye[3];      /**< the eye's position */
	float at[3];       /**< the point looked at (not the eye) */
	float up[3];       /**< the up direction */
	sg_projection projection; /**< perspective or orthographic */
	float fovy_deg;    /**< perspective: vertical field of view (0..180) */
	float ortho_height;/**< orthographic: height of the view volume */
	float aspect;      /**< width / height; 0 = the pipe's (whole display's) */
	float znear;       /**< near plane distance, > 0 */
	float zfar;        /**< far plane distance, > znear */
	float eye_sep;     /**< stereo: distance between the eyes */
	float focal;       /**< stereo: distance of the zero-parallax plane */
} sg_camera3d;

/** A 2D camera maps [xmin,xmax]x[ymin,ymax] onto the viewport (2D pass). */
typedef struct sg_camera2d {
	float xmin; /**< left edge */
	float xmax; /**< right edge, > xmin */
	float ymin; /**< bottom edge */
	float ymax; /**< top edge, > ymin */
} sg_camera2d;

/** A light's kind, as OpenGL's fixed-function lights. */
typedef enum sg_light_type {
	SG_LIGHT_DIRECTIONAL = 0, /**< at infinity, along direction */
	SG_LIGHT_POINT,           /**< at position, all around */
	SG_LIGHT_SPOT             /**< at position, a cone about direction */
} sg_light_type;
/** Lights per node (sg_node_set_light index 0..SG_MAX_LIGHTS-1). */
#define SG_MAX_LIGHTS 8
/** A light (sg_node_set_light), in the node's frame. */
typedef struct sg_light {
	sg_light_type type;    /**< directional, point or spot */
	float position[3];     /**< point, spot */
	float direction[3];    /**< directional: towards the light; spot: axis */
	float ambient[4];      /**< ambient RGBA */
	float diffuse[4];      /**< diffuse RGBA */
	float specular[4];     /**< specular RGBA */
	float spot_cutoff_deg; /**< spot: half-angle of the cone */
	float spot_exponent;   /**< spot: falloff towards the cone's edge */
	float attenuation[3];  /**< constant, linear, quadratic */
} sg_light;

/** How fog grows with distance, as OpenGL's GL_FOG_MODE. */
typedef enum sg_fog_mode {
	SG_FOG_LINEAR = 0, /**< from start to end */
	SG_FOG_EXP,        /**< exp(-density * z) */
	SG_FOG_EXP2        /**< exp(-(density * z)^2) */
} sg_fog_mode;
/** Fog below a node (sg_node_set_fog). */
typedef struct sg_fog {
	sg_fog_mode mode; /**< how it grows */
	float start;      /**< linear: where it starts */
	float end;        /**< linear: where it is full */
	float density;    /**< exponential modes, >= 0 */
	float color[4];   /**< RGBA */
} sg_fog;

/** Clip planes per node (sg_node_set_clip_plane index). */
#define SG_MAX_CLIP_PLANES 6

/** Sets (cam != NULL) or clears the node's 3D camera: the view for its
 * subtree.  Writer call.  Errors: SG_EINVAL (eye == at, znear <= 0,
 * zfar <= znear, a field out of range or not finite). */
sg_status sg_node_set_camera3d(sg_scene *s, sg_node n, const sg_camera3d *cam);
/** The node's 3D camera.  Getter.  Errors: SG_EINVAL (out NULL), SG_ENOENT
 * (the node has none). */
sg_status sg_node_get_camera3d(sg_scene *s, sg_node n, sg_camera3d *out); /* SG_ENOENT if none */
/** Sets or clears (NULL) the node's 2D camera, for the 2D pass below it.
 * Writer call.  Errors: SG_EINVAL (an empty or non-finite rectangle). */
sg_status sg_node_set_camera2d(sg_scene *s, sg_node n, const sg_camera2d *cam);
/** Sets or clears (NULL) light `index` of the node.  Writer call.
 * Errors: SG_EINVAL (index outside 0..SG_MAX_LIGHTS-1, a bad type or a
 * non-finite field). */
sg_status sg_node_set_light(sg_scene *s, sg_node n, int index, const sg_light *light);
/** Sets or clears (NULL) the background colour (RGBA) drawn behind the
 * node's subtree.  Writer call.  Errors: SG_EINVAL (not finite). */
sg_status sg_node_set_background(sg_scene *s, sg_node n, const float rgba[4]);
/** Sets or clears (NULL) fog for the node's subtree.  Writer call.
 * Errors: SG_EINVAL (bad mode, negative density, not finite). */
sg_status sg_node_set_fog(sg_scene *s, sg_node n, const sg_fog *fog);
/** Sets or clears (NULL) clip plane `index`: the half-space a*x + b*y +
 * c*z + d >= 0 is kept, in the node's frame.  Writer call.
 * Errors: SG_EINVAL (index outside 0..SG_MAX_CLIP_PLANES-1, not finite). */
sg_status sg_node_set_clip_plane(sg_scene *s, sg_node n, int index, const float plane[4]);

/** Render properties.  `set` says which fields this node sets. */
enum {
	SG_PROP_AMBIENT   = 1u << 0, /**< sg_props.ambient */
	SG_PROP_DIFFUSE   = 1u << 1, /**< sg_props.diffuse */
	SG_PROP_SPECULAR  = 1u << 2, /**< sg_props.specular */
	SG_PROP_EMISSION  = 1u << 3, /**< sg_props.emission */
	SG_PROP_SHININESS = 1u << 4, /**< sg_props.shininess */
	SG_PROP_OPACITY   = 1u << 5, /**< sg_props.opacity */
	SG_PROP_LINE_WIDTH= 1u << 6, /**< sg_props.line_width */
	SG_PROP_POINT_SIZE= 1u << 7, /**< sg_props.point_size */
	SG_PROP_SHADING   = 1u << 8, /**< sg_props.shading */
	SG_PROP_LIGHTING  = 1u << 9, /**< sg_props.lighting */
	SG_PROP_ALL       = (1u << 10) - 1, /**< every field */
};
/** Shading model (SG_PROP_SHADING). */
typedef enum sg_shading {
	SG_SHADE_SMOOTH = 0, /**< colours interpolated across a triangle */
	SG_SHADE_FLAT        /**< one colour per triangle */
} sg_shading;
/** A node's render properties (sg_node_set_props); fields not in `set`
 * are inherited from the nearest ancestor that sets them. */
typedef struct sg_props {
	uint32_t set;       /**< SG_PROP_* bits: the fields this node sets */
	float ambient[4];   /**< material ambient RGBA */
	float diffuse[4];   /**< material diffuse RGBA */
	float specular[4];  /**< material specular RGBA */
	float emission[4];  /**< material emission RGBA */
	float shininess;    /**< 0..128 */
	float opacity;      /**< 0..1; below 1 the node belongs to the transparent pass */
	float line_width;   /**< pixels, > 0 */
	float point_size;   /**< pixels, > 0 */
	sg_shading shading; /**< smooth or flat */
	int lighting;       /**< 0: unlit, colours as given */
} sg_props;

/** Sets the node's render properties (a copy; NULL: the node sets none).
 * Writer call.  Errors: SG_EINVAL (an unknown bit in set, a set field out
 * of range, a colour not finite). */
sg_status sg_node_set_props(sg_scene *s, sg_node n, const sg_props *props);
/** The properties the node itself sets (not the inherited ones); a field
 * not in `set` reads as 0.  Getter.  Errors: SG_EINVAL (out NULL). */
sg_status sg_node_get_props(sg_scene *s, sg_node n, sg_props *out);

/*
 * Callbacks (their use is the renderer's: sg/pipe.h).  View-stage
 * callbacks run in the view stage's thread with no GL context and must not
 * call writer functions on the scene; a pre-callback returning
 * SG_CB_PRUNE skips the node's subtree.  Render-stage callbacks run in the
 * render stage with the pipe's GL context current, at the node's place in
 * the draw list.  They may change any GL state: what the renderer sets per
 * draw (material and the rest of sg_props, colour material, texturing and
 * its environment, normalizing, the modelview and the matrix mode) it sets
 * again after each callback.  What it sets per scope (lights, fog, clip
 * planes, the projection, blending in the transparent pass) and what it
 * never sets (e.g. glPolygonMode) the callback leaves as it found them, or
 * changes on purpose for what follows.  The switch callback, if set,
 * chooses a switch node's child each frame (return -1 for none) instead of
 * the stored index.
 */
/** What a view-stage pre-callback tells the traversal. */
typedef enum sg_cb_result {
	SG_CB_CONTINUE = 0, /**< visit the node's subtree */
	SG_CB_PRUNE = 1     /**< skip it */
} sg_cb_result;
/** What a view-stage or switch callback is told about the traversal. */
typedef struct sg_view_info {
	const float *modelview;  /**< accumulated, column-major, 16 floats */
	const float *projection; /**< the camera's, 16 floats; NULL: no camera above */
	int channel;             /**< 0 mono/left, 1 right */
	uint64_t frame;          /**< the pipe's frame number */
} sg_view_info;
/** A view-stage callback: view stage's thread, no GL context, no writer
 * calls; the pre-callback's result may prune the subtree. */
typedef sg_cb_result (*sg_view_cb_t)(sg_node n, const sg_view_info *info, void *user);
/** A render-stage callback: the pipe's GL context is current. */
typedef void (*sg_render_cb_t)(sg_node n, void *user);
/** A switch callback: the child to draw this frame, -1 for none. */
typedef int (*sg_switch_cb_t)(sg_node n, const sg_view_info *info, void *user);

/** Sets the node's view-stage callbacks (pre before its subtree, post
 * after; NULL: none) and their `user` pointer.  Writer call. */
sg_status sg_node_set_view_callbacks(sg_scene *s, sg_node n, sg_view_cb_t pre, sg_view_cb_t post, void *user);
/** Sets the node's render-stage callbacks (NULL: none) and their `user`
 * pointer.  Writer call. */
sg_status sg_node_set_render_callbacks(sg_scene *s, sg_node n, sg_render_cb_t pre, sg_render_cb_t post, void *user);
/** Sets (NULL: clears) the switch callback that chooses a switch node's
 * child each frame.  Writer call. */
sg_status sg_node_set_switch_callback(sg_scene *s, sg_node n, sg_switch_cb_t cb, void *user);

#ifdef __cplusplus
}
#endif
#endif
