/*
 * sg/params.h — scene parameters and render properties carried by nodes.
 *
 * Scene parameters (cameras, lights, background, fog, clip planes) take
 * effect for the node's subtree, as OpenRM's did: a camera on a node defines
 * the view for everything below it; lights, fog and clip planes apply below
 * the node and are undone after it.  Render properties (material, line
 * width, point size, shading) are inherited down the tree field by field:
 * a field that a node does not set is taken from its nearest ancestor that
 * does.  Each setter copies its argument; NULL clears.
 */
#ifndef SG_PARAMS_H
#define SG_PARAMS_H

#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sg_projection { SG_PERSPECTIVE = 0, SG_ORTHOGRAPHIC } sg_projection;

typedef struct sg_camera3d {
	float eye[3], at[3], up[3];
	sg_projection projection;
	float fovy_deg;    /* perspective: vertical field of view */
	float ortho_height;/* orthographic: height of the view volume */
	float aspect;      /* width / height; 0 = the pipe's (whole display's) */
	float znear, zfar;
	float eye_sep;     /* stereo: distance between the eyes */
	float focal;       /* stereo: distance of the zero-parallax plane */
} sg_camera3d;

/* A 2D camera maps [xmin,xmax]x[ymin,ymax] onto the viewport (2D pass). */
typedef struct sg_camera2d { float xmin, xmax, ymin, ymax; } sg_camera2d;

typedef enum sg_light_type { SG_LIGHT_DIRECTIONAL = 0, SG_LIGHT_POINT, SG_LIGHT_SPOT } sg_light_type;
#define SG_MAX_LIGHTS 8
typedef struct sg_light {
	sg_light_type type;
	float position[3];  /* point, spot */
	float direction[3]; /* directional: towards the light; spot: axis */
	float ambient[4], diffuse[4], specular[4];
	float spot_cutoff_deg, spot_exponent;
	float attenuation[3]; /* constant, linear, quadratic */
} sg_light;

typedef enum sg_fog_mode { SG_FOG_LINEAR = 0, SG_FOG_EXP, SG_FOG_EXP2 } sg_fog_mode;
typedef struct sg_fog { sg_fog_mode mode; float start, end, density; float color[4]; } sg_fog;

#define SG_MAX_CLIP_PLANES 6

sg_status sg_node_set_camera3d(sg_scene *s, sg_node n, const sg_camera3d *cam);
sg_status sg_node_get_camera3d(sg_scene *s, sg_node n, sg_camera3d *out); /* SG_ENOENT if none */
sg_status sg_node_set_camera2d(sg_scene *s, sg_node n, const sg_camera2d *cam);
sg_status sg_node_set_light(sg_scene *s, sg_node n, int index, const sg_light *light);
sg_status sg_node_set_background(sg_scene *s, sg_node n, const float rgba[4]);
sg_status sg_node_set_fog(sg_scene *s, sg_node n, const sg_fog *fog);
/* Plane a*x + b*y + c*z + d >= 0 is kept, in the node's frame. */
sg_status sg_node_set_clip_plane(sg_scene *s, sg_node n, int index, const float plane[4]);

/* Render properties.  `set` says which fields this node sets. */
enum {
	SG_PROP_AMBIENT   = 1u << 0,
	SG_PROP_DIFFUSE   = 1u << 1,
	SG_PROP_SPECULAR  = 1u << 2,
	SG_PROP_EMISSION  = 1u << 3,
	SG_PROP_SHININESS = 1u << 4,
	SG_PROP_OPACITY   = 1u << 5,
	SG_PROP_LINE_WIDTH= 1u << 6,
	SG_PROP_POINT_SIZE= 1u << 7,
	SG_PROP_SHADING   = 1u << 8,
	SG_PROP_LIGHTING  = 1u << 9,
	SG_PROP_ALL       = (1u << 10) - 1,
};
typedef enum sg_shading { SG_SHADE_SMOOTH = 0, SG_SHADE_FLAT } sg_shading;
typedef struct sg_props {
	uint32_t set;
	float ambient[4], diffuse[4], specular[4], emission[4];
	float shininess;  /* 0..128 */
	float opacity;    /* 0..1; below 1 the node belongs to the transparent pass */
	float line_width, point_size;
	sg_shading shading;
	int lighting;     /* 0: unlit, colours as given */
} sg_props;

sg_status sg_node_set_props(sg_scene *s, sg_node n, const sg_props *props);
sg_status sg_node_get_props(sg_scene *s, sg_node n, sg_props *out);

/*
 * Callbacks (their use is the renderer's: sg/pipe.h).  View-stage
 * callbacks run in the view stage's thread with no GL context and must not
 * call writer functions on the scene; a pre-callback returning
 * SG_CB_PRUNE skips the node's subtree.  Render-stage callbacks run in the
 * render stage with the pipe's GL context current, at the node's place in
 * the draw list.  The switch callback, if set, chooses a switch node's child
 * each frame (return -1 for none) instead of the stored index.
 */
typedef enum sg_cb_result { SG_CB_CONTINUE = 0, SG_CB_PRUNE = 1 } sg_cb_result;
typedef struct sg_view_info {
	const float *modelview;  /* accumulated, column-major */
	const float *projection;
	int channel;             /* 0 mono/left, 1 right */
	uint64_t frame;
} sg_view_info;
typedef sg_cb_result (*sg_view_cb_t)(sg_node n, const sg_view_info *info, void *user);
typedef void (*sg_render_cb_t)(sg_node n, void *user);
typedef int (*sg_switch_cb_t)(sg_node n, const sg_view_info *info, void *user);

sg_status sg_node_set_view_callbacks(sg_scene *s, sg_node n, sg_view_cb_t pre, sg_view_cb_t post, void *user);
sg_status sg_node_set_render_callbacks(sg_scene *s, sg_node n, sg_render_cb_t pre, sg_render_cb_t post, void *user);
sg_status sg_node_set_switch_callback(sg_scene *s, sg_node n, sg_switch_cb_t cb, void *user);

#ifdef __cplusplus
}
#endif
#endif
