/* render: OpenGL 3.3 core drawing of a sylva scene.
 *
 * What it does: opens a GL context (a GLFW window, or headless through EGL
 * surfaceless/device rendering or OSMesa, each into a framebuffer object),
 * loads every GL function through one table from the current context's own
 * GetProcAddress, and draws the terrain (chunked LOD mesh, sun light,
 * slope/altitude materials with procedural detail, fog, sky). Screenshots
 * come back as top-down RGBA images.
 * What it does not: decide what to draw (LOD choice and culling logic stay
 * in terrain/ and vegetation/), or touch files.
 * Depends on: core, terrain, vegetation, wind; GLFW, EGL, OSMesa and cglm privately.
 *
 * To draw into a game's own context, skip render_context_* and call
 * render_gl_load with the game's GetProcAddress, then render_world_*:
 * render_world_draw_view draws with the game's own view and projection
 * into whatever framebuffer and viewport it has bound, and puts back every
 * piece of GL state it changes (see there).
 *
 * Threads: a context, and every world made in it, belong to the thread
 * the context is current on; GL calls go through the function table of the
 * context (render_context_*) or of the world (render_world_*) being used,
 * so worlds in different contexts never share functions. Nothing here
 * keeps state across threads; render_window_available may be called from
 * any one thread before windows are made.
 */
#ifndef SYLVA_RENDER_H
#define SYLVA_RENDER_H

#include "core/core.h"
#include "terrain/terrain.h"
#include "vegetation/vegetation.h"
#include "wind/wind.h"

/* ---- contexts --------------------------------------------------------------- */

typedef enum render_backend {
    RENDER_BACKEND_AUTO = 0, /* headless: EGL when it works, else OSMesa */
    RENDER_BACKEND_EGL,
    RENDER_BACKEND_OSMESA,
    RENDER_BACKEND_WINDOW    /* GLFW */
} render_backend;

typedef struct render_context_desc {
    render_backend backend;
    int width;          /* 0: 1280 */
    int height;         /* 0: 720 */
    int samples;        /* multisampling; 0: 4 on a GPU, off on a software rasteriser; 1: off */
    const char *title;  /* window title */
    int hidden;         /* window: create it invisible (tests) */
} render_context_desc;

typedef struct render_context render_context;

sy_status render_context_create(const render_context_desc *desc, render_context **out,
                                sy_error *err);
void render_context_destroy(render_context *ctx);
render_backend render_context_backend(const render_context *ctx);
const char *render_backend_name(render_backend b);
/* Whether this build has the backend (SYLVA_WITH_EGL and the like); for
 * RENDER_BACKEND_AUTO, whether it has any headless one. */
int render_backend_built(render_backend b);
/* GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)". */
const char *render_context_renderer(const render_context *ctx);
/* Whether GL runs on a software rasteriser (llvmpipe and the like). */
int render_context_software(const render_context *ctx);
int render_context_samples(const render_context *ctx);
/* Drawable size in pixels (a window follows its framebuffer's size at
 * each render_context_begin_frame). */
void render_context_size(const render_context *ctx, int *width, int *height);
/* Makes the context's framebuffer the target of the next draw. */
void render_context_begin_frame(render_context *ctx);
/* Waits until the GPU has finished everything issued (for timings). */
void render_context_finish(render_context *ctx);
/* Reads the last frame as 8-bit RGBA, top row first. */
sy_status render_context_read(render_context *ctx, sy_image *out, sy_error *err);

/* Whether a window can be opened here (a display is present and usable). */
int render_window_available(void);

typedef struct render_input {
    int forward, back, left, right, up, down; /* W S A D, E/Space Q/C held */
    int fast;            /* Shift held */
    int quit;            /* Esc pressed or window closed */
    int toggle_wireframe;/* F2 pressed since the last poll */
    int toggle_help;     /* H or F1 pressed since the last poll */
    int toggle_hud;      /* F3 pressed since the last poll */
    int screenshot;      /* P or F12 pressed since the last poll */
    int edit_select;     /* ] presses less [ presses since the last poll */
    int edit_change;     /* = (or keypad +) presses less - (or keypad -) presses, held keys repeating */
    int save_scene;      /* F5 pressed since the last poll */
    int looking;         /* right mouse button held */
    double look_dx;      /* mouse motion in pixels since the last poll */
    double look_dy;
    double scroll;       /* wheel steps since the last poll */
} render_input;

void render_window_poll(render_context *ctx, render_input *out);
void render_window_swap(render_context *ctx);
void render_window_set_title(render_context *ctx, const char *title);

/* Fills this thread's GL function table from the GetProcAddress of the
 * context current on it, for worlds made afterwards on this thread (each
 * keeps a copy); contexts made by render_context_create carry their own
 * table and need none of this. Returns 0 when a GL 3.3 core function is
 * missing. */
typedef void (*render_gl_proc)(void);
int render_gl_load(render_gl_proc (*get_proc)(const char *name));

/* ---- drawing a world ---------------------------------------------------------- */

typedef struct render_camera {
    float eye[3];
    float yaw_deg;    /* compass bearing of the view: 0 north (-z), 90 east (+x) */
    float pitch_deg;  /* up positive */
    float fov_y_deg;  /* 0: 50 */
} render_camera;

/* How plants are drawn (bench compares them): */
enum {
    RENDER_PLANTS_SYLVA = 0,     /* culled, LOD0/LOD1/impostor, one instanced draw per run */
    RENDER_PLANTS_INSTANCED = 1, /* every plant at LOD0, one instanced draw per species and variant */
    RENDER_PLANTS_NAIVE = 2      /* every plant at LOD0, one draw call per plant */
};

/* The terrain's default LOD error in pixels. The ground's shading comes
 * from a texture baked from the full-resolution relief, so a coarser mesh
 * only moves silhouettes: at 1280x720 on the bench path, 3 px differs
 * from every chunk at full detail by under 0.1/255 on average, and takes
 * a third fewer triangles than 1.5 px. */
#define RENDER_PIXEL_ERROR_DEFAULT 3.0f

typedef struct render_frame_desc {
    int width, height;   /* viewport in pixels */
    int wireframe;
    int full_detail;     /* every terrain chunk at full resolution, every plant at LOD0 */
    float pixel_error;   /* terrain LOD error bound; 0: RENDER_PIXEL_ERROR_DEFAULT */
    size_t terrain_triangles_max; /* the error rises to keep the ground's mesh in view under this; 0: half a
                                     triangle per pixel, at least 250 thousand */
    float sun_azimuth_deg;   /* compass bearing of the sun; 0 with elevation 0: defaults */
    float sun_elevation_deg;
    /* Plants (after render_world_set_plants): */
    const veg_store *plants;   /* stored trees and shrubs, or NULL */
    veg_ground_cache *ground;  /* ground cover made around the eye, or NULL */
    const wind_field *wind;    /* sway, or NULL for still plants */
    float time_s;              /* drives leaf flutter */
    float lod_scale;           /* multiplies every plant LOD distance; 0: 1 */
    float max_distance;        /* plants beyond are not drawn; 0: no limit */
    float visibility_m;        /* where the haze closes: nothing farther is drawn; 0: 3000 m */
    int plant_mode;            /* RENDER_PLANTS_* */
    /* A new sun's light is baked across the coming frames (about 20 ms of
     * each), the frames keeping the sun the light was baked for until it
     * is done, instead of all in the frame that changed it: for an
     * interactive view, where a stall shows and a late sun does not. */
    int relight_over_frames;
} render_frame_desc;

typedef struct render_stats {
    size_t terrain_triangles;
    int terrain_chunks_drawn;
    int terrain_chunks_hidden; /* in the frustum, behind nearer ground: not drawn */
    float terrain_error_px;    /* the terrain's pixel error this frame, after the triangle budget */
    size_t plants[3];          /* drawn at LOD0, LOD1, as impostors */
    size_t ground_cover;       /* of those, ground cover made around the eye (not stored) */
    size_t plant_triangles;
    size_t plant_draws;        /* draw calls for plants */
    double select_ms;          /* CPU time choosing what to draw */
} render_stats;

typedef struct render_world render_world;

/* Needs a current context (made by render_context_create, or a host's with
 * render_gl_load called); the world keeps that context's GL functions and
 * must be used with it current. The heightfield and chunks are
 * referenced, not copied: keep them alive while the world lives. */
sy_status render_world_create(const terrain_heightfield *hf, const terrain_chunks *chunks,
                              render_world **out, sy_error *err);
void render_world_destroy(render_world *w);
/* Where the world keeps what it bakes between runs (impostor atlases, the
 * ground's sun and sky light and its baked surface), each entry keyed by everything it was made
 * from, the GL that drew it included (see sy_cache_read); NULL keeps
 * nothing. Set it before render_world_set_plants. */
sy_status render_world_set_cache(render_world *w, const char *dir, sy_error *err);
/* The species the world draws (their order is the store's species index):
 * uploads meshes and textures and bakes their impostors. */
sy_status render_world_set_plants(render_world *w, const veg_species *const *species, int count, sy_error *err);
/* The whole frame from a camera: sets the viewport to frame->width x
 * frame->height, clears, and draws terrain, plants and sky. */
void render_world_draw(render_world *w, const render_camera *cam, const render_frame_desc *frame,
                       render_stats *stats);

/* What render_world_draw_view draws. */
enum {
    RENDER_DRAW_CLEAR = 1 << 0,   /* clear colour and depth first */
    RENDER_DRAW_TERRAIN = 1 << 1, /* the ground, with the far forest as its canopy layer */
    RENDER_DRAW_PLANTS = 1 << 2,  /* the plants (frame->plants, ->ground); without the terrain
                                     there is no canopy layer and impostors go on to the haze */
    RENDER_DRAW_SKY = 1 << 3,     /* the sky, where the depth buffer is still clear */
    RENDER_DRAW_ALL = 15
};

/* Draws `what` with a host's own camera: `view` and `proj` are column-major
 * OpenGL matrices (as cglm or GLM make them; any perspective projection,
 * its far plane culls), into the bound draw framebuffer and the current
 * viewport, whose size frame->width x frame->height must give (levels of
 * detail follow pixels). Depth is tested against, and written into, what
 * the host drew before; the host may draw after, with the same matrices.
 * GL state: sylva sets what it needs (blend, stencil test off; colour and
 * depth writes, depth test GL_LESS, fill on) and puts back on return the
 * program, vertex array, GL_ARRAY_BUFFER, active texture and the 2D
 * textures of units 0..3, the draw, read and renderbuffer bindings, the
 * viewport, depth test/function/writes, cull face, blend, stencil and
 * scissor tests, colour writes, polygon mode, clear colour and depth, and
 * the pack and unpack alignment. render_world_set_plants does likewise. */
void render_world_draw_view(render_world *w, const float view[16], const float proj[16],
                            const render_frame_desc *frame, unsigned what, render_stats *stats);
/* The view and projection render_world_draw uses for a camera over `hf`,
 * for a width x height picture (its far plane at frame's visibility). */
void render_camera_matrices(const render_camera *cam, const terrain_heightfield *hf, int width, int height,
                            const render_frame_desc *frame, float view[16], float proj[16]);

/* ---- text and shapes over a frame ---------------------------------------------- */

/* For a HUD, help or labels: drawn over what is in the framebuffer, in
 * pixels from the top-left corner of a width x height viewport, without
 * depth, blended by alpha. Needs a current context, as a world does. */
typedef struct render_overlay render_overlay;

sy_status render_overlay_create(render_overlay **out, sy_error *err);
void render_overlay_destroy(render_overlay *o);
/* Lines of text (stb's easy font, 12 px a line at scale 1) with their top
 * left at (x, y); with panel_rgba, a box of that colour behind them. */
void render_overlay_text(render_overlay *o, int width, int height, float x, float y, float scale, const char *text,
                         const float rgba[4], const float panel_rgba[4]);
/* The size in pixels render_overlay_text gives a text. */
void render_overlay_text_size(const char *text, float scale, float *w, float *h);
/* Triangles, x and y in pixels per vertex. */
void render_overlay_triangles(render_overlay *o, int width, int height, const float *xy, int vertex_count,
                              const float rgba[4]);

/* ---- plants ------------------------------------------------------------------- */

/* A species on the GPU: its meshes and mipmapped textures. Needs a current
 * context; the species is referenced, not copied. */
typedef struct render_plant render_plant;

sy_status render_plant_create(const veg_species *sp, render_plant **out, sy_error *err);
void render_plant_destroy(render_plant *p);

typedef struct render_plant_stats {
    size_t lod0_triangles, lod1_triangles;
} render_plant_stats;

/* The species sheet: the plant lit by the sun on a neutral ground, seen
 * from four sides at LOD0 (top row) and at LOD1 (bottom row), with its
 * triangle counts written on it. Fills frame->width x frame->height. */
void render_plant_sheet(render_plant *p, const render_frame_desc *frame, render_plant_stats *stats);

#endif
