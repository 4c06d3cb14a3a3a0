#include "terrain/terrain.h"

#include <math.h>
#include <string.h>

#include <embree3/rtcore.h>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

struct terrain_rt {
    RTCDevice device;
    RTCScene scene;
    const terrain_heightfield *hf;
    float top;    /* ray origin height: above everything in the scene */
    float depth;  /* ray length */
    sy_error *err; /* where the device's error callback reports during setup */
    float *obstacle_boxes; /* x0, z0, x1, z1, flags per obstacle mesh */
    size_t obstacles;
};

static void _rt_error(void *user, enum RTCError code, const char *str)
{
    terrain_rt *rt = user;
    if (rt->err) sy_fail(rt->err, SY_ERR_RUNTIME, "Embree error %d: %s", (int)code, str ? str : "");
    else sy_log(SY_LOG_ERROR, "Embree error %d: %s", (int)code, str ? str : "");
}

/* Embree asks every thread that traces rays to flush denormals to zero. */
/* Embree wants flush-to-zero and denormals-are-zero while it traces; the
 * caller's own mode comes back afterwards. */
static unsigned _rt_modes_enter(void)
{
#if defined(__SSE__)
    unsigned old = _mm_getcsr();
    _mm_setcsr(old | 0x8040u);
    return old;
#else
    return 0;
#endif
}

static void _rt_modes_leave(unsigned old)
{
#if defined(__SSE__)
    _mm_setcsr(old);
#else
    (void)old;
#endif
}

static int _rt_fill_vertices(const terrain_heightfield *hf, float *v)
{
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    for (int j = 0; j < hf->height; j++)
        for (int i = 0; i < hf->width; i++) {
            size_t k = (size_t)j * (size_t)hf->width + (size_t)i;
            v[3 * k + 0] = (float)i * dx;
            v[3 * k + 1] = hf->h[k];
            v[3 * k + 2] = (float)j * dz;
        }
    return 1;
}

sy_status terrain_rt_create(const terrain_heightfield *hf, terrain_rt_geometry geometry,
                            terrain_rt **out, sy_error *err)
{
    /* Embree's errors during setup land here, never in the caller's err,
     * which may be NULL or hold an earlier failure. */
    sy_error setup = {0};
    *out = NULL;
    terrain_rt *rt = sy_calloc(1, sizeof *rt);
    if (!rt) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for the raycast scene");
    rt->hf = hf;
    rt->err = &setup;
    rt->device = rtcNewDevice(NULL);
    if (!rt->device) {
        sy_free(rt);
        return sy_fail(err, SY_ERR_RUNTIME, "Embree: cannot create a device (error %d)",
                       (int)rtcGetDeviceError(NULL));
    }
    rtcSetDeviceErrorFunction(rt->device, _rt_error, rt);
    rt->scene = rtcNewScene(rt->device);
    /* Robust mode keeps rays that land exactly on shared edges from slipping
     * between triangles; placement rays do hit grid lines. */
    rtcSetSceneFlags(rt->scene, RTC_SCENE_FLAG_ROBUST);

    size_t nv = (size_t)hf->width * (size_t)hf->height;
    RTCGeometry g;
    float *verts;
    if (geometry == TERRAIN_RT_GRID) {
        g = rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_GRID);
        /* One spare vertex: Embree reads the last one with a 16-byte load. */
        verts = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                        3 * sizeof(float), nv + 1);
        struct RTCGrid *grid = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID,
                                                       sizeof(struct RTCGrid), 1);
        if (grid) {
            grid->startVertexID = 0;
            grid->stride = (unsigned)hf->width;
            grid->width = (unsigned short)hf->width;
            grid->height = (unsigned short)hf->height;
        }
    } else {
        g = rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        verts = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                        3 * sizeof(float), nv + 1);
        size_t quads = (size_t)(hf->width - 1) * (size_t)(hf->height - 1);
        unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                3 * sizeof(unsigned), 2 * quads);
        if (idx) {
            unsigned w = (unsigned)hf->width;
            for (unsigned j = 0; j + 1 < (unsigned)hf->height; j++)
                for (unsigned i = 0; i + 1 < w; i++) {
                    unsigned v0 = j * w + i, v1 = v0 + 1, v3 = v0 + w, v2 = v3 + 1;
                    unsigned *t = idx + 6 * ((size_t)j * (w - 1) + i);
                    t[0] = v0, t[1] = v1, t[2] = v3; /* the same split as Embree's grids */
                    t[3] = v2, t[4] = v3, t[5] = v1;
                }
        }
    }
    if (!verts || setup.status) {
        rtcReleaseGeometry(g);
        terrain_rt_destroy(rt);
        return sy_fail(err, SY_ERR_RUNTIME, "Embree: out of memory for a %dx%d terrain%s%s", hf->width, hf->height,
                       setup.status ? ": " : "", setup.msg);
    }
    _rt_fill_vertices(hf, verts);
    verts[3 * nv] = verts[3 * nv + 1] = verts[3 * nv + 2] = 0.0f;
    rtcCommitGeometry(g);
    unsigned id = rtcAttachGeometry(rt->scene, g);
    rtcReleaseGeometry(g);
    (void)id; /* the first geometry is TERRAIN_GEOM_GROUND */
    terrain_rt_commit(rt);
    if (setup.status) {
        terrain_rt_destroy(rt);
        return sy_fail(err, setup.status, "%s", setup.msg);
    }
    rt->err = NULL;
    *out = rt;
    return SY_OK;
}

sy_status terrain_rt_add_mesh(terrain_rt *rt, const float *xyz, size_t vertex_count,
                              const uint32_t *indices, size_t index_count, int flags, uint32_t *out_id,
                              sy_error *err)
{
    if (flags != TERRAIN_OBSTACLE_BLOCKS && flags != TERRAIN_OBSTACLE_CARRIES)
        return sy_fail(err, SY_ERR_INPUT, "obstacle mesh: unknown flags %d", flags);
    if (vertex_count == 0 || index_count == 0 || index_count % 3)
        return sy_fail(err, SY_ERR_INPUT, "obstacle mesh: %zu vertices, %zu indices: not a triangle mesh",
                       vertex_count, index_count);
    for (size_t k = 0; k < index_count; k++)
        if (indices[k] >= vertex_count)
            return sy_fail(err, SY_ERR_INPUT, "obstacle mesh: index %u out of range", indices[k]);
    for (size_t k = 0; k < 3 * vertex_count; k++)
        if (!isfinite(xyz[k]))
            return sy_fail(err, SY_ERR_INPUT, "obstacle mesh: vertex %zu is not finite", k / 3);
    RTCGeometry g = rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), vertex_count + 1);
    unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                            3 * sizeof(unsigned), index_count / 3);
    if (!v || !idx) {
        rtcReleaseGeometry(g);
        return sy_fail(err, SY_ERR_RUNTIME, "Embree: out of memory for an obstacle mesh");
    }
    float *boxes = sy_realloc(rt->obstacle_boxes, (rt->obstacles + 1) * 5 * sizeof(float));
    if (!boxes) {
        rtcReleaseGeometry(g);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for an obstacle mesh");
    }
    rt->obstacle_boxes = boxes;
    float *box = boxes + 5 * rt->obstacles++;
    box[4] = (float)flags;
    box[0] = box[1] = INFINITY;
    box[2] = box[3] = -INFINITY;
    for (size_t k = 0; k < vertex_count; k++) {
        box[0] = fminf(box[0], xyz[3 * k]), box[2] = fmaxf(box[2], xyz[3 * k]);
        box[1] = fminf(box[1], xyz[3 * k + 2]), box[3] = fmaxf(box[3], xyz[3 * k + 2]);
    }
    memcpy(v, xyz, vertex_count * 3 * sizeof(float));
    v[3 * vertex_count] = v[3 * vertex_count + 1] = v[3 * vertex_count + 2] = 0.0f;
    for (size_t k = 0; k < index_count; k++) idx[k] = indices[k];
    rtcCommitGeometry(g);
    *out_id = rtcAttachGeometry(rt->scene, g);
    rtcReleaseGeometry(g);
    return SY_OK;
}

void terrain_rt_commit(terrain_rt *rt)
{
    rtcCommitScene(rt->scene);
    struct RTCBounds b;
    rtcGetSceneBounds(rt->scene, &b);
    rt->top = b.upper_y + 1.0f + 1e-4f * fabsf(b.upper_y);
    rt->depth = (rt->top - b.lower_y) + 2.0f;
}

int terrain_rt_obstacles_overlap(const terrain_rt *rt, float x0, float z0, float x1, float z1)
{
    for (size_t k = 0; k < rt->obstacles; k++) {
        const float *b = rt->obstacle_boxes + 5 * k;
        if (b[0] <= x1 && b[2] >= x0 && b[1] <= z1 && b[3] >= z0) return 1;
    }
    return 0;
}

int terrain_rt_geometry_flags(const terrain_rt *rt, uint32_t geom)
{
    /* Obstacles are attached after the ground, in order: id k+1 is box k. */
    if (geom == TERRAIN_GEOM_GROUND || geom == TERRAIN_GEOM_NONE || geom > rt->obstacles) return TERRAIN_OBSTACLE_CARRIES;
    return (int)rt->obstacle_boxes[5 * (geom - 1) + 4];
}

void terrain_rt_destroy(terrain_rt *rt)
{
    if (!rt) return;
    sy_free(rt->obstacle_boxes);
    if (rt->scene) rtcReleaseScene(rt->scene);
    if (rt->device) rtcReleaseDevice(rt->device);
    sy_free(rt);
}

static void _rt_store(const terrain_rt *rt, size_t k, float t, float ngx, float ngy, float ngz,
                      unsigned geom, float *out_y, float *out_n, uint32_t *out_geom)
{
    if (geom == RTC_INVALID_GEOMETRY_ID) {
        out_y[k] = NAN;
        if (out_n) out_n[3 * k] = 0.0f, out_n[3 * k + 1] = 1.0f, out_n[3 * k + 2] = 0.0f;
        if (out_geom) out_geom[k] = TERRAIN_GEOM_NONE;
        return;
    }
    out_y[k] = rt->top - t;
    if (out_n) {
        float len = sqrtf(ngx * ngx + ngy * ngy + ngz * ngz);
        float s = (ngy < 0.0f ? -1.0f : 1.0f) / (len > 0.0f ? len : 1.0f);
        out_n[3 * k] = ngx * s, out_n[3 * k + 1] = ngy * s, out_n[3 * k + 2] = ngz * s;
    }
    if (out_geom) out_geom[k] = geom;
}

typedef struct {
    const terrain_rt *rt;
    const float *xz;
    float *out_y, *out_n;
    uint32_t *out_geom;
} _rt_batch;

/* One rtcIntersect1 per point: measured against 16-wide packets on the
 * grid geometry (bench_raycast), single rays of neighbouring points were
 * as fast or faster, so the batch gains from threads alone. */
static void _rt_batch_run(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _rt_batch *b = user;
    const terrain_rt *rt = b->rt;
    unsigned modes = _rt_modes_enter();
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    for (size_t k = begin; k < end; k++) {
        memset(&rh, 0, sizeof rh);
        rh.ray.org_x = b->xz[2 * k];
        rh.ray.org_y = rt->top;
        rh.ray.org_z = b->xz[2 * k + 1];
        rh.ray.dir_y = -1.0f;
        rh.ray.tfar = rt->depth;
        rh.ray.mask = 0xffffffffu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(rt->scene, &ctx, &rh);
        _rt_store(rt, k, rh.ray.tfar, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z, rh.hit.geomID, b->out_y, b->out_n,
                  b->out_geom);
    }
    _rt_modes_leave(modes);
}

void terrain_raycast_down(const terrain_rt *rt, size_t n, const float *xz, float *out_y,
                          float *out_n, uint32_t *out_geom, int threads)
{
    _rt_batch b = {rt, xz, out_y, out_n, out_geom};
    sy_parallel_for(n, 4096, threads, _rt_batch_run, &b);
}

float terrain_raycast_down1(const terrain_rt *rt, float x, float z, uint32_t *out_geom)
{
    float xz[2] = {x, z}, y;
    uint32_t geom;
    _rt_batch b = {rt, xz, &y, NULL, &geom};
    _rt_batch_run(0, 1, 0, &b);
    if (out_geom) *out_geom = geom;
    return y;
}

int terrain_raycast(const terrain_rt *rt, const float origin[3], const float dir[3], float max_dist,
                    terrain_hit *out)
{
    memset(out, 0, sizeof *out);
    out->geom = TERRAIN_GEOM_NONE;
    float len = sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(len > 0.0f) || !isfinite(len) || !(max_dist > 0.0f) || !isfinite(origin[0] + origin[1] + origin[2]))
        return 0;
    unsigned modes = _rt_modes_enter();
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    memset(&rh, 0, sizeof rh);
    rh.ray.org_x = origin[0];
    rh.ray.org_y = origin[1];
    rh.ray.org_z = origin[2];
    rh.ray.dir_x = dir[0] / len;
    rh.ray.dir_y = dir[1] / len;
    rh.ray.dir_z = dir[2] / len;
    rh.ray.tfar = max_dist;
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rt->scene, &ctx, &rh);
    _rt_modes_leave(modes);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 0;
    float n[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    float nl = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    /* Facing the ray, whichever way the primitive was wound. */
    float facing = n[0] * rh.ray.dir_x + n[1] * rh.ray.dir_y + n[2] * rh.ray.dir_z > 0.0f ? -1.0f : 1.0f;
    out->dist = rh.ray.tfar;
    for (int k = 0; k < 3; k++) {
        out->point[k] = origin[k] + rh.ray.tfar * dir[k] / len;
        out->normal[k] = nl > 0.0f ? facing * n[k] / nl : (k == 1 ? 1.0f : 0.0f);
    }
    out->geom = rh.hit.geomID;
    return 1;
}
