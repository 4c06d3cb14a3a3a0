/* Image tests of the forest, headless at small sizes: the picture drawn
 * with levels of detail against every plant at LOD0, plants against bare
 * ground, and a slow dolly through the level bands looking for pops. */
#include "render/render.h"
#include "scene/scene.h"

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"

#define W 256
#define H 144

typedef struct {
    scene sc;
    render_context *ctx;
    render_world *world;
} forest;

static forest F;
static int ready;

static void close_forest(void)
{
    render_world_destroy(F.world);
    render_context_destroy(F.ctx);
    scene_free(&F.sc);
}

/* The default scene's species and rules on a quarter of its area. */
static forest *get_forest(void)
{
    if (ready) return ready > 0 ? &F : NULL;
    ready = -1;
    sy_error e = {0};
    scene_config *cfg;
    veg_place_stats ps;
    if (scene_config_create(&cfg, &e) || scene_config_set(cfg, "terrain.size_x_m=1024", "--set", &e) ||
        scene_config_set(cfg, "terrain.size_z_m=1024", "--set", &e) ||
        scene_config_set(cfg, "terrain.resolution=513", "--set", &e) || scene_build(cfg, &F.sc, &e) ||
        scene_place(&F.sc, 0, &ps, &e)) {
        fprintf(stderr, "scene: %s\n", e.msg);
        return NULL;
    }
    scene_config_destroy(cfg);
    render_context_desc cd = {.width = W, .height = H, .samples = 4}; /* as stills are drawn */
    if (render_context_create(&cd, &F.ctx, &e) ||
        render_world_create(&F.sc.terrain, &F.sc.chunks, &F.world, &e) ||
        render_world_set_plants(F.world, (const veg_species *const *)F.sc.species, F.sc.species_count, &e)) {
        fprintf(stderr, "forest: %s\n", e.msg);
        return NULL;
    }
    atexit(close_forest);
    ready = 1;
    return &F;
}

/* One still frame; the wind is left out so only the levels differ. The
 * levels switch where a 1280x720 frame switches them (lod_scale 720/H,
 * and the terrain's pixel error times H/720), so this small picture
 * stands for the one users see: at 144 rows every switch would otherwise
 * come five times closer. */
static float lod_factor = 1.0f; /* on top of that */
static float error_factor = 1.0f; /* on the terrain's pixel error */
static int draw(forest *f, const render_camera *cam, int full, int plants, sy_image *out, render_stats *st)
{
    render_frame_desc fd = {.width = W, .height = H, .full_detail = full, .sun_azimuth_deg = 205, .sun_elevation_deg = 34,
                            .lod_scale = lod_factor * 720.0f / H,
                            .pixel_error = error_factor * RENDER_PIXEL_ERROR_DEFAULT * H / 720.0f};
    if (plants) fd.plants = f->sc.store, fd.ground = f->sc.ground;
    render_context_begin_frame(f->ctx);
    render_world_draw(f->world, cam, &fd, st);
    sy_error e = {0};
    return render_context_read(f->ctx, out, &e) == SY_OK;
}

static double mad(const sy_image *a, const sy_image *b)
{
    double s = 0;
    const unsigned char *p = a->pixels, *q = b->pixels;
    for (size_t k = 0; k < (size_t)W * H; k++)
        for (int c = 0; c < 3; c++) s += abs(p[4 * k + (size_t)c] - q[4 * k + (size_t)c]);
    return s / (3.0 * W * H);
}

/* Share of pixels that differ by more than 24/255 in some channel. */
static double changed(const sy_image *a, const sy_image *b)
{
    size_t n = 0;
    const unsigned char *p = a->pixels, *q = b->pixels;
    for (size_t k = 0; k < (size_t)W * H; k++) {
        int d = 0;
        for (int c = 0; c < 3; c++) d = abs(p[4 * k + (size_t)c] - q[4 * k + (size_t)c]) > d ? abs(p[4 * k + (size_t)c] - q[4 * k + (size_t)c]) : d;
        n += d > 24;
    }
    return (double)n / ((double)W * H);
}

/* The plant with the most neighbours within 25 m: the middle of a wood. */
static void densest(const veg_store *s, float out[3])
{
    size_t n = veg_store_count(s), best = 0;
    for (size_t k = 0; k < n; k += 37) {
        veg_instance a;
        veg_store_get(s, k, &a);
        size_t near = 0;
        for (size_t j = 0; j < n; j += 3) {
            veg_instance b;
            veg_store_get(s, j, &b);
            float dx = a.pos[0] - b.pos[0], dz = a.pos[2] - b.pos[2];
            near += dx * dx + dz * dz < 625.0f;
        }
        if (near > best) best = near, memcpy(out, a.pos, sizeof a.pos);
    }
}

static void views(forest *f, render_camera cam[3])
{
    const terrain_heightfield *hf = &f->sc.terrain;
    float wood[3] = {512, 0, 512};
    densest(f->sc.store, wood);
    /* Inside the wood: eye height beside a trunk, looking level. */
    float x = wood[0] + 3.0f, z = wood[2] + 2.0f;
    cam[0] = (render_camera){{x, terrain_height(hf, x, z) + 1.7f, z}, 60.0f, 2.0f, 0};
    /* Over the valley: 80 m above the lowest middle ground, looking across. */
    float lx = 512, lz = 512, low = INFINITY;
    for (float zz = 256; zz <= 768; zz += 16)
        for (float xx = 256; xx <= 768; xx += 16)
            if (terrain_height(hf, xx, zz) < low) low = terrain_height(hf, xx, zz), lx = xx, lz = zz;
    cam[1] = (render_camera){{lx, low + 80.0f, lz}, 135.0f, -12.0f, 0};
    /* On a ridge: the terrain's own suggested view. */
    terrain_view v;
    terrain_suggest_view(hf, &v);
    cam[2] = (render_camera){{v.eye[0], v.eye[1], v.eye[2]}, v.yaw_deg, v.pitch_deg, 0};
}

/* The look is kept: levels against every plant at LOD0 (ground cover to
 * the same distance in both) differ by under 4/255 on average; plants
 * against bare ground change much of the picture. */
static int t_lod_keeps_the_look(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    render_camera cam[3];
    views(f, cam);
    const char *names[3] = {"wood", "valley", "ridge"};
    for (int k = 0; k < 3; k++) {
        sy_image lod = {0}, full = {0}, bare = {0};
        render_stats sl, sf, sb;
        REQUIRE(draw(f, &cam[k], 0, 1, &lod, &sl) && draw(f, &cam[k], 1, 1, &full, &sf) &&
                draw(f, &cam[k], 0, 0, &bare, &sb));
        double d = mad(&lod, &full), c = changed(&lod, &bare);
        printf("%s: LOD against full %.2f/255 (%zu+%zu+%zu plants against %zu at LOD0), plants change %.0f%% of the picture\n",
               names[k], d, sl.plants[0], sl.plants[1], sl.plants[2], sf.plants[0], 100.0 * c);
        CHECK_MSG(d < 4.0, "%s: LOD differs from full detail by %.2f/255", names[k], d);
        CHECK_MSG(sf.plants[1] == 0 && sf.plants[2] == 0 && sf.plants[0] > sl.plants[0], "%s: the reference is not all LOD0",
                  names[k]);
        CHECK_MSG(c > (k == 0 ? 0.4 : 0.05), "%s: plants change only %.0f%% of the picture", names[k], 100.0 * c);
        /* SYLVA_TEST_PNG=DIR keeps the pictures to look at. */
        const char *keep = getenv("SYLVA_TEST_PNG");
        char name[512];
        sy_error e = {0};
        snprintf(name, sizeof name, "%s/forest_%s.png", keep ? keep : test_dir(), names[k]);
        CHECK(sy_image_write_png(name, &lod, &e) == SY_OK);
        snprintf(name, sizeof name, "%s/forest_%s_full.png", keep ? keep : test_dir(), names[k]);
        CHECK(sy_image_write_png(name, &full, &e) == SY_OK);
        sy_image_free(&lod), sy_image_free(&full), sy_image_free(&bare);
    }
    return 0;
}

/* No pops: the level bands dollied slowly through the wood with the eye
 * and the wind still (lod_scale stepped by 2.5% a frame, so every switch
 * distance moves 2.5% a step and each fade lasts about six steps), so the
 * levels are all that changes between frames. In each 8x8 block, a step
 * that changes it far more than the steps before and after it is a pop;
 * the worst is reported. (A moving eye changes every block at every step
 * by parallax alone, which would hide exactly what is looked for.) The
 * same for the ground alone, its pixel error stepped 2.5% a frame, so
 * its chunks change LOD while they morph. */
#define STEPS 40
#define BS 8
#define BX (W / BS)
#define BY (H / BS)
static int band_dolly(forest *f, const render_camera *c, float *factor, int plants, const char *what)
{
    static double step[STEPS][BY][BX];
    sy_image prev = {0}, cur = {0};
    render_stats st;
    size_t first = 0, last = 0;
    for (int s = 0; s <= STEPS; s++) {
        *factor = 0.6f * powf(1.025f, (float)s);
        REQUIRE(draw(f, c, 0, plants, &cur, &st));
        if (s == 0) first = plants ? st.plants[0] + st.plants[1] : st.terrain_triangles;
        last = plants ? st.plants[0] + st.plants[1] : st.terrain_triangles;
        if (s > 0)
            for (int by = 0; by < BY; by++)
                for (int bx = 0; bx < BX; bx++) {
                    double sum = 0;
                    for (int y = by * BS; y < by * BS + BS; y++)
                        for (int x = bx * BS; x < bx * BS + BS; x++)
                            for (int ch = 0; ch < 3; ch++) {
                                size_t i = 4 * ((size_t)y * W + (size_t)x) + (size_t)ch;
                                sum += abs(((unsigned char *)cur.pixels)[i] - ((unsigned char *)prev.pixels)[i]);
                            }
                    step[s - 1][by][bx] = sum / (BS * BS * 3.0);
                }
        sy_image_free(&prev);
        prev = cur;
        memset(&cur, 0, sizeof cur);
    }
    sy_image_free(&prev);
    *factor = 1.0f;
    double worst = 0, worst_d = 0;
    int ws = 0, wx = 0, wy = 0;
    for (int s = 2; s < STEPS - 2; s++)
        for (int by = 0; by < BY; by++)
            for (int bx = 0; bx < BX; bx++) {
                double around = 0;
                for (int t = s - 2; t <= s + 2; t++)
                    if (t != s) around = fmax(around, step[t][by][bx]);
                double r = step[s][by][bx] / fmax(around, 1.0);
                if (r > worst) worst = r, worst_d = step[s][by][bx], ws = s, wx = bx, wy = by;
            }
    printf("%s: %d steps, %zu then %zu %s; worst local jump %.1fx the steps around it (%.1f/255, step %d, block %d,%d)\n",
           what, STEPS, first, last, plants ? "meshes drawn" : "ground triangles", worst, worst_d, ws, wx, wy);
    CHECK_MSG(worst < 4.0, "%s: a pop: block %d,%d changes %.1fx more at step %d than around it", what, wx, wy, worst, ws);
    return 0;
}

static int t_no_pops(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    render_camera cam[3];
    views(f, cam);
    /* Above the treetops over the wood, looking ahead and down. */
    render_camera c = cam[0];
    c.eye[1] += 30.0f, c.pitch_deg = -10.0f;
    band_dolly(f, &c, &lod_factor, 1, "band dolly");
    static const char *names[3] = {"ground inside the wood", "ground over the valley", "ground on the ridge"};
    for (int v = 0; v < 3; v++) band_dolly(f, &cam[v], &error_factor, 0, names[v]);
    return 0;
}

/* Trees felled at run time vanish from every level, the far field's
 * canopy layer included, even when as many are planted elsewhere (the
 * count unchanged): the world that drew the forest before draws exactly
 * what a world made after the change draws. */
static int t_felled_trees_vanish(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    sy_error e = {0};
    /* A copy of the forest's store to fell in, through a .svi file. */
    const veg_store *orig = f->sc.store;
    veg_store_species table[SCENE_MAX_SPECIES];
    int ns = veg_store_species_count(orig);
    for (int k = 0; k < ns; k++) table[k] = *veg_store_species_info(orig, k);
    const char *path = test_path("forest.svi");
    veg_store *s;
    REQUIRE(veg_store_write_svi(orig, 1, path, &e) == SY_OK && veg_store_read_svi(path, 1, table, ns, &s, &e) == SY_OK);
    /* The ridge view with the levels ten times nearer, so the canopy
     * layer covers much of the picture. */
    render_camera cam[3];
    views(f, cam);
    render_frame_desc fd = {.width = W, .height = H, .sun_azimuth_deg = 205, .sun_elevation_deg = 34,
                            .lod_scale = 0.1f * 720.0f / H, .plants = s, .ground = f->sc.ground};
    sy_image before = {0}, after = {0}, fresh = {0};
    render_stats st;
    render_context_begin_frame(f->ctx);
    render_world_draw(f->world, &cam[2], &fd, &st);
    REQUIRE(render_context_read(f->ctx, &before, &e) == SY_OK);
    /* Fell every plant in the half of the land the view looks over (the
     * view looks south-east), and plant as many in the other half. */
    size_t n = veg_store_count(s), *gone = malloc(n * sizeof *gone), ngone = 0;
    veg_instance *planted = malloc(n * sizeof *planted);
    REQUIRE(gone && planted);
    size_t nplanted = 0;
    for (size_t k = 0; k < n; k++) {
        veg_instance v;
        veg_store_get(s, k, &v);
        if (v.pos[0] + v.pos[2] > 1024.0f) gone[ngone++] = k;
        else planted[nplanted++] = v;
    }
    REQUIRE(ngone > 100 && nplanted > 0);
    /* The new ones a metre west of standing ones, as many as were felled. */
    for (size_t k = 0; k < ngone; k++) {
        planted[k] = planted[k % nplanted];
        planted[k].pos[0] = fmaxf(planted[k].pos[0] - 1.0f, 0.0f);
    }
    REQUIRE(veg_store_remove(s, gone, ngone, &e) == SY_OK);
    REQUIRE(veg_store_add(s, planted, ngone, &e) == SY_OK && veg_store_finish(s, &e) == SY_OK);
    CHECK(veg_store_count(s) == n);
    free(gone);
    free(planted);
    render_context_begin_frame(f->ctx);
    render_world_draw(f->world, &cam[2], &fd, &st);
    REQUIRE(render_context_read(f->ctx, &after, &e) == SY_OK);
    render_world *w2 = NULL;
    REQUIRE(render_world_create(&f->sc.terrain, &f->sc.chunks, &w2, &e) == SY_OK &&
            render_world_set_plants(w2, (const veg_species *const *)f->sc.species, f->sc.species_count, &e) == SY_OK);
    render_context_begin_frame(f->ctx);
    render_world_draw(w2, &cam[2], &fd, &st);
    REQUIRE(render_context_read(f->ctx, &fresh, &e) == SY_OK);
    double change = mad(&before, &after), stale = mad(&after, &fresh);
    printf("felled %zu plants: the picture changed by %.2f/255; against a fresh world %.3f/255\n", ngone, change, stale);
    CHECK_MSG(change > 1.5, "felling changed the picture by only %.2f/255", change);
    CHECK_MSG(stale == 0.0, "the world that drew the forest before draws %.3f/255 off a fresh one", stale);
    render_world_destroy(w2);
    sy_image_free(&before);
    sy_image_free(&after);
    sy_image_free(&fresh);
    veg_store_destroy(s);
    return 0;
}

/* The baselines draw every stored plant at LOD0, those behind the ridges
 * too: the ground that hides plants from sylva's selection does not thin
 * them. The view from inside the wood has ground hidden behind ground. */
static int t_baselines_draw_every_plant(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    render_camera cam[3];
    views(f, cam);
    size_t stored = veg_store_count(f->sc.store);
    static const int modes[] = {RENDER_PLANTS_INSTANCED, RENDER_PLANTS_NAIVE};
    for (int m = 0; m < 2; m++) {
        render_frame_desc fd = {.width = W, .height = H, .plants = f->sc.store, .ground = f->sc.ground,
                                .plant_mode = modes[m]};
        render_stats st;
        render_context_begin_frame(f->ctx);
        render_world_draw(f->world, &cam[0], &fd, &st);
        CHECK_MSG(st.plants[0] - st.ground_cover == stored && st.plants[1] == 0 && st.plants[2] == 0,
                  "mode %d: %zu LOD0 (%zu ground cover) of %zu stored", modes[m], st.plants[0], st.ground_cover, stored);
        CHECK(st.terrain_chunks_hidden > 0);
    }
    return 0;
}

/* The flattest spot of the middle of the land, for a stand to stand on. */
static void flat_spot(const terrain_heightfield *hf, float *gx, float *gz)
{
    float best = INFINITY;
    *gx = *gz = 512;
    for (float z = 300; z <= 724; z += 8)
        for (float x = 300; x <= 724; x += 8) {
            float sl = 0;
            for (float d = -30; d <= 30; d += 10) sl += terrain_slope_deg(hf, x + d, z) + terrain_slope_deg(hf, x, z + d);
            if (sl < best) best = sl, *gx = x, *gz = z;
        }
}

/* Pixels a metre covers a metre from the eye in these pictures (50 degrees). */
#define PX_PER_M (0.5f * H / tanf(25.0f * 3.14159265f / 180.0f))

/* A store of the forest's species holding only these plants. */
static veg_store *new_stand(const forest *f, const veg_instance *in, size_t n)
{
    sy_error e = {0};
    const veg_store *orig = f->sc.store;
    veg_store_species table[SCENE_MAX_SPECIES];
    int ns = veg_store_species_count(orig);
    for (int k = 0; k < ns; k++) table[k] = *veg_store_species_info(orig, k);
    veg_store *st = NULL;
    if (veg_store_create(f->sc.terrain.size_x, f->sc.terrain.size_z, veg_store_cell_size(orig), table, ns, &st, &e) ||
        veg_store_add(st, in, n, &e) || veg_store_finish(st, &e)) {
        fprintf(stderr, "stand: %s\n", e.msg);
        veg_store_destroy(st);
        return NULL;
    }
    return st;
}

/* Impostors match their mesh: a stand of each tree species (three trees,
 * three variants, bearings between the baked views) seen from eye height
 * where a tree is about 100 px tall (as tall as the picture allows; the
 * impostor takes over at 165 px), drawn once with every plant at LOD0
 * and once with every plant as an impostor. Over the pixels either shows
 * plants in, the two agree in mean colour (the same lighting model: sun,
 * sky, shadow, tint and fog) within 6/255 in every channel, and the
 * impostors cover as many pixels as the meshes within 15%. Measured: the
 * pine 4.3/255 and 0.96x; the broadleaf 4.9/255 and 1.09x (the blend of
 * two views 45 degrees apart fills the gaps of one crown with the other's
 * leaves). Before the normal came from the view that covers the pixel, a
 * gap one view filled took the other view's empty texel as its normal,
 * pointing down and away: the broadleaf was 8.4/255 darker (11.1/255 and
 * 1.16x before the elevation rows switched in their middle third). Pixel
 * by pixel the two differ by much more (a leaf is not where its
 * impostor's texel is); that is printed, not bounded. */
static int t_impostor_matches_mesh(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    sy_error e = {0};
    const terrain_heightfield *hf = &f->sc.terrain;
    float gx, gz;
    flat_spot(hf, &gx, &gz);
    int checked = 0;
    for (int s = 0; s < f->sc.species_count; s++) {
        const veg_species *sp = f->sc.species[s];
        if (sp->kind != VEG_TREE) continue;
        /* Three trees side by side across the view, 25 m north of the eye. */
        float h = sp->height, dist = h * PX_PER_M / 100.0f, gap = 2.2f * sp->crown_radius;
        veg_instance in[3];
        for (int k = 0; k < 3; k++) {
            float x = gx + (float)(k - 1) * gap, z = gz - dist;
            in[k] = (veg_instance){{x, terrain_height(hf, x, z), z}, 40.0f + 110.0f * (float)k, 1.0f, {0, 0}, s, k,
                                   0.25f * (float)k, 0.3f * (float)k};
        }
        veg_store *st = new_stand(f, in, 3);
        REQUIRE(st);
        render_camera cam = {{gx, terrain_height(hf, gx, gz) + 0.45f * h, gz}, 0.0f, 0.0f, 0};
        sy_image img[3] = {{0}};
        render_stats rs[3];
        for (int v = 0; v < 3; v++) {
            /* 0: every plant at LOD0; 1: levels at half the size, so a
             * 100 px tree takes the impostor; 2: bare ground. */
            render_frame_desc fd = {.width = W, .height = H, .full_detail = v == 0, .sun_azimuth_deg = 205,
                                    .sun_elevation_deg = 34, .lod_scale = 0.5f,
                                    .pixel_error = RENDER_PIXEL_ERROR_DEFAULT * H / 720.0f};
            if (v < 2) fd.plants = st;
            render_context_begin_frame(f->ctx);
            render_world_draw(f->world, &cam, &fd, &rs[v]);
            REQUIRE(render_context_read(f->ctx, &img[v], &e) == SY_OK);
        }
        CHECK_MSG(rs[0].plants[0] == 3 && rs[1].plants[2] == 3, "%s: %zu LOD0 and %zu impostors drawn", sp->name,
                  rs[0].plants[0], rs[1].plants[2]);
        const unsigned char *a = img[0].pixels, *b = img[1].pixels, *g = img[2].pixels;
        double sum[2][3] = {{0}}, diff = 0;
        size_t na = 0, nb = 0, nu = 0;
        for (size_t k = 0; k < (size_t)W * H; k++) {
            int ia = 0, ib = 0;
            for (int c = 0; c < 3; c++) {
                ia |= abs(a[4 * k + (size_t)c] - g[4 * k + (size_t)c]) > 12;
                ib |= abs(b[4 * k + (size_t)c] - g[4 * k + (size_t)c]) > 12;
            }
            na += (size_t)ia, nb += (size_t)ib;
            if (!ia && !ib) continue;
            nu++;
            for (int c = 0; c < 3; c++) {
                sum[0][c] += a[4 * k + (size_t)c], sum[1][c] += b[4 * k + (size_t)c];
                diff += abs(a[4 * k + (size_t)c] - b[4 * k + (size_t)c]);
            }
        }
        REQUIRE(nu > 0);
        double bias = 0, px = (double)nu;
        for (int c = 0; c < 3; c++) bias = fmax(bias, fabs(sum[1][c] - sum[0][c]) / px);
        double cover = (double)nb / (double)(na ? na : 1);
        printf("%s impostor against LOD0 at %.0f m: mean colour %.1f,%.1f,%.1f against %.1f,%.1f,%.1f (worst channel "
               "%.2f/255 apart), cover %.2fx, %.1f/255 apart pixel by pixel over %zu px\n",
               sp->name, (double)dist, sum[1][0] / px, sum[1][1] / px, sum[1][2] / px, sum[0][0] / px, sum[0][1] / px,
               sum[0][2] / px, bias, cover, diff / (3.0 * px), nu);
        const char *keep = getenv("SYLVA_TEST_PNG");
        if (keep) {
            char name[512];
            snprintf(name, sizeof name, "%s/stand_%s_lod0.png", keep, sp->name);
            sy_image_write_png(name, &img[0], &e);
            snprintf(name, sizeof name, "%s/stand_%s_impostor.png", keep, sp->name);
            sy_image_write_png(name, &img[1], &e);
        }
        CHECK_MSG(bias < 6.0, "%s: the impostor's mean colour is %.2f/255 off its mesh's", sp->name, bias);
        CHECK_MSG(cover > 0.85 && cover < 1.15, "%s: the impostor covers %.2fx its mesh's pixels", sp->name, cover);
        for (int v = 0; v < 3; v++) sy_image_free(&img[v]);
        veg_store_destroy(st);
        checked++;
    }
    CHECK(checked >= 2);
    return 0;
}

/* The dithered crossfade lies between its two levels: a stand of
 * broadleaf trees on an arc around the eye, at the distance where LOD1
 * has dissolved halfway into the impostor, drawn beside the same stand
 * all at LOD1 and all as impostors (lod_scale moves the switch past them,
 * either way). Where either level shows a plant, the crossfade frame
 * shows one of the two levels' pixels (within 8/255) at 90% of the
 * pixels or more, the plants cover as much as the levels do on their own
 * (within 15%), and each level gives its share of the pixels the two
 * disagree on: the impostor between 30% and 70% at a fade of one half. */
static int t_crossfade_between_levels(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    sy_error e = {0};
    const terrain_heightfield *hf = &f->sc.terrain;
    int sp_i = -1;
    for (int k = 0; k < f->sc.species_count; k++)
        if (strcmp(f->sc.species[k]->name, "broadleaf") == 0) sp_i = k;
    REQUIRE(sp_i >= 0);
    const veg_species *sp = f->sc.species[sp_i];
    float gx, gz;
    flat_spot(hf, &gx, &gz);
    float h = sp->height, px_per_m = PX_PER_M;
    render_camera cam = {{gx, terrain_height(hf, gx, gz) + 0.45f * h, gz}, 0.0f, 0.0f, 0};
    veg_instance in[3];
    float radius = h * px_per_m / 100.0f, dist[3];
    for (int k = 0; k < 3; k++) {
        float a = (float)(k - 1) * 0.5f, x = gx + radius * sinf(a), z = gz - radius * cosf(a), y = terrain_height(hf, x, z);
        in[k] = (veg_instance){{x, y, z}, 40.0f + 110.0f * (float)k, 1.0f, {0, 0}, sp_i, k, 0.25f * (float)k, 0.3f * (float)k};
        float dy = y + 0.5f * h - cam.eye[1];
        dist[k] = sqrtf(radius * radius + dy * dy);
    }
    veg_store *st = new_stand(f, in, 3);
    REQUIRE(st);
    /* LOD1 ends at h * px_per_m * lod_scale / lod1_px and fades over the
     * last 15% before: halfway through at 0.925 of it. */
    veg_lod_policy pol = {0};
    veg_lod_policy_defaults(&pol);
    float mean_d = (dist[0] + dist[1] + dist[2]) / 3.0f;
    float half = mean_d * pol.lod1_px / (0.925f * h * px_per_m);
    const float scales[4] = {half * 1.3f, half * 0.8f, half, half};
    sy_image img[4] = {{0}};
    render_stats rs[4];
    for (int v = 0; v < 4; v++) {
        render_frame_desc fd = {.width = W, .height = H, .sun_azimuth_deg = 205, .sun_elevation_deg = 34,
                                .lod_scale = scales[v], .pixel_error = RENDER_PIXEL_ERROR_DEFAULT * H / 720.0f};
        if (v < 3) fd.plants = st; /* 0: LOD1, 1: impostors, 2: the crossfade, 3: bare */
        render_context_begin_frame(f->ctx);
        render_world_draw(f->world, &cam, &fd, &rs[v]);
        REQUIRE(render_context_read(f->ctx, &img[v], &e) == SY_OK);
    }
    for (int k = 0; k < 3; k++) {
        float fade;
        veg_view view = {.px_per_m = px_per_m, .lod_scale = half};
        int lod = veg_lod_level(&pol, &view, h, dist[k], &fade);
        CHECK_MSG(lod == VEG_LOD1 && fade > 0.3f && fade < 0.7f, "tree %d: level %d, fade %.2f", k, lod, (double)fade);
    }
    CHECK_MSG(rs[0].plants[1] == 3 && rs[0].plants[2] == 0 && rs[1].plants[2] == 3 && rs[1].plants[1] == 0 &&
                  rs[2].plants[1] == 3 && rs[2].plants[2] == 3,
              "levels drawn: %zu+%zu, %zu+%zu, %zu+%zu", rs[0].plants[1], rs[0].plants[2], rs[1].plants[1],
              rs[1].plants[2], rs[2].plants[1], rs[2].plants[2]);
    const unsigned char *a = img[0].pixels, *b = img[1].pixels, *x = img[2].pixels, *g = img[3].pixels;
    size_t na = 0, nb = 0, nx = 0, nu = 0, between = 0, disagree = 0, from_b = 0;
    for (size_t k = 0; k < (size_t)W * H; k++) {
        int ia = 0, ib = 0, ix = 0, da = 0, db = 0;
        for (int c = 0; c < 3; c++) {
            size_t i = 4 * k + (size_t)c;
            ia |= abs(a[i] - g[i]) > 12, ib |= abs(b[i] - g[i]) > 12, ix |= abs(x[i] - g[i]) > 12;
            da = abs(x[i] - a[i]) > da ? abs(x[i] - a[i]) : da;
            db = abs(x[i] - b[i]) > db ? abs(x[i] - b[i]) : db;
        }
        na += (size_t)ia, nb += (size_t)ib, nx += (size_t)ix;
        if (!ia && !ib) continue;
        nu++;
        between += da <= 8 || db <= 8;
        int ab = 0;
        for (int c = 0; c < 3; c++) ab = abs(a[4 * k + (size_t)c] - b[4 * k + (size_t)c]) > ab ? abs(a[4 * k + (size_t)c] - b[4 * k + (size_t)c]) : ab;
        if (ab > 24 && (da <= 8) != (db <= 8)) disagree++, from_b += db <= 8;
    }
    REQUIRE(nu > 0 && disagree > 0);
    double share_between = (double)between / (double)nu, cover = 2.0 * (double)nx / (double)(na + nb);
    double share_b = (double)from_b / (double)disagree;
    printf("crossfade: %.0f%% of %zu plant pixels show one of the two levels, cover %.2fx the levels', the impostor "
           "gives %.0f%% of the %zu pixels they disagree on\n",
           100.0 * share_between, nu, cover, 100.0 * share_b, disagree);
    CHECK_MSG(share_between >= 0.9, "only %.0f%% of the crossfade's pixels come from either level", 100.0 * share_between);
    CHECK_MSG(cover > 0.85 && cover < 1.15, "the crossfade covers %.2fx what its levels cover", cover);
    CHECK_MSG(share_b > 0.3 && share_b < 0.7, "the impostor gives %.0f%% halfway through the fade", 100.0 * share_b);
    const char *keep = getenv("SYLVA_TEST_PNG");
    if (keep) {
        static const char *names[3] = {"lod1", "impostor", "crossfade"};
        for (int v = 0; v < 3; v++) {
            char name[512];
            snprintf(name, sizeof name, "%s/fade_%s.png", keep, names[v]);
            sy_image_write_png(name, &img[v], &e);
        }
    }
    for (int v = 0; v < 4; v++) sy_image_free(&img[v]);
    veg_store_destroy(st);
    return 0;
}

/* Plant pixels' mean column in rows [y0, y1), and the rows plants reach
 * (top, bottom), against the bare picture. */
static double plant_column(const sy_image *img, const sy_image *bare, int y0, int y1, int *top, int *bottom)
{
    const unsigned char *p = img->pixels, *g = bare->pixels;
    double sx = 0, n = 0;
    *top = H, *bottom = -1;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t k = (size_t)y * W + (size_t)x;
            int d = 0;
            for (int c = 0; c < 3; c++) d |= abs(p[4 * k + (size_t)c] - g[4 * k + (size_t)c]) > 12;
            if (!d) continue;
            if (y < *top) *top = y;
            if (y > *bottom) *bottom = y;
            if (y >= y0 && y < y1) sx += x, n++;
        }
    return n > 0 ? sx / n : -1.0;
}

/* Sway is the same at every level: one tree of each tree species, about
 * 110 px tall, in a steady 20 m/s wind blowing east, across the view,
 * drawn at LOD0, at LOD1 and as its impostor, each still and in the wind.
 * Its top (the upper half of the rows it covers, in each frame) moves
 * downwind, to the right, by the same number of pixels at every level,
 * within 2 px of LOD0's. The mesh bends each vertex about the base and
 * the impostor shears its card, so a narrower band at the very top (which
 * the bent crown tilts out of) would tell them apart where the plant as a
 * whole moves alike. */
static int t_sway_same_at_every_level(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    sy_error e = {0};
    const terrain_heightfield *hf = &f->sc.terrain;
    wind_gust_desc gale = {.speed_min = 20, .speed_max = 20, .inc_min = 0.05f, .inc_max = 0.1f, .volatility = 50,
                           .dir_min_deg = 90, .dir_max_deg = 90, .seed = 3};
    REQUIRE(wind_field_set_gust(f->sc.wind, &gale, &e) == SY_OK);
    wind_field_run(f->sc.wind, 60 * 60);
    float px_per_m = PX_PER_M, gx, gz;
    flat_spot(hf, &gx, &gz);
    int checked = 0;
    for (int s = 0; s < f->sc.species_count; s++) {
        const veg_species *sp = f->sc.species[s];
        if (sp->kind != VEG_TREE) continue;
        float h = sp->height, dist = h * px_per_m / 110.0f;
        veg_instance in = {{gx, terrain_height(hf, gx, gz - dist), gz - dist}, 30.0f, 1.0f, {0, 0}, s, 0, 0.5f, 0.0f};
        veg_store *st = new_stand(f, &in, 1);
        REQUIRE(st);
        render_camera cam = {{gx, terrain_height(hf, gx, gz) + 0.5f * h, gz}, 0.0f, 0.0f, 0};
        /* A tree 110 px tall: lod_scale 3 makes it LOD0; 1.9 LOD1 (it
         * counts as 209 px, past LOD0's 250 px band and short of the fade
         * into the impostor at 165 px); 0.5 an impostor. */
        static const float scales[3] = {3.0f, 1.9f, 0.5f};
        sy_image bare = {0};
        {
            render_frame_desc fd = {.width = W, .height = H, .sun_azimuth_deg = 205, .sun_elevation_deg = 34};
            render_context_begin_frame(f->ctx);
            render_world_draw(f->world, &cam, &fd, NULL);
            REQUIRE(render_context_read(f->ctx, &bare, &e) == SY_OK);
        }
        double moved[3];
        for (int l = 0; l < 3; l++) {
            sy_image still = {0}, windy = {0};
            render_stats rs[2];
            for (int w = 0; w < 2; w++) {
                render_frame_desc fd = {.width = W, .height = H, .sun_azimuth_deg = 205, .sun_elevation_deg = 34,
                                        .lod_scale = scales[l], .plants = st, .wind = w ? f->sc.wind : NULL};
                render_context_begin_frame(f->ctx);
                render_world_draw(f->world, &cam, &fd, &rs[w]);
                REQUIRE(render_context_read(f->ctx, w ? &windy : &still, &e) == SY_OK);
            }
            CHECK_MSG(rs[0].plants[l] == 1 && rs[1].plants[l] == 1, "%s: level %d not drawn alone", sp->name, l);
            /* The upper half of the plant's rows, in each frame as drawn. */
            int top[2], bottom[2];
            plant_column(&still, &bare, 0, 0, &top[0], &bottom[0]);
            plant_column(&windy, &bare, 0, 0, &top[1], &bottom[1]);
            REQUIRE(bottom[0] > top[0] && bottom[1] > top[1]);
            int t, b;
            double c0 = plant_column(&still, &bare, top[0], top[0] + (bottom[0] - top[0] + 1) / 2, &t, &b);
            double c1 = plant_column(&windy, &bare, top[1], top[1] + (bottom[1] - top[1] + 1) / 2, &t, &b);
            moved[l] = c1 - c0;
            sy_image_free(&still);
            sy_image_free(&windy);
        }
        printf("%s in a 20 m/s wind across the view: its top moves %.1f px at LOD0, %.1f at LOD1, %.1f as an impostor\n",
               sp->name, moved[0], moved[1], moved[2]);
        CHECK_MSG(moved[0] > 1.0, "%s: the top moves %.1f px downwind at LOD0", sp->name, moved[0]);
        CHECK_MSG(fabs(moved[1] - moved[0]) <= 2.0 && fabs(moved[2] - moved[0]) <= 2.0,
                  "%s: the top moves %.1f, %.1f and %.1f px at the three levels", sp->name, moved[0], moved[1], moved[2]);
        sy_image_free(&bare);
        veg_store_destroy(st);
        checked++;
    }
    CHECK(checked >= 2);
    return 0;
}

/* The entry of the cache in `dir` whose name starts with `kind`: the
 * number of them, the last one's path in out. */
static int cache_entries(const char *dir, const char *kind, char *out, size_t size)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (strncmp(e->d_name, kind, strlen(kind)) == 0 && e->d_name[strlen(kind)] == '-')
            n++, snprintf(out, size, "%s/%s", dir, e->d_name);
    if (d) closedir(d);
    return n;
}

/* A world of the forest's plants that keeps its bakes in `dir`, drawn
 * from cam (wind still, sun as draw()). */
static int draw_cached(forest *f, const char *dir, const render_camera *cam, sy_image *out)
{
    sy_error e = {0};
    render_world *w, *keep = f->world;
    if (render_world_create(&f->sc.terrain, &f->sc.chunks, &w, &e) || render_world_set_cache(w, dir, &e) ||
        render_world_set_plants(w, (const veg_species *const *)f->sc.species, f->sc.species_count, &e)) {
        fprintf(stderr, "cached world: %s\n", e.msg);
        return 0;
    }
    render_stats st;
    f->world = w;
    int ok = draw(f, cam, 0, 1, out, &st);
    f->world = keep;
    render_world_destroy(w);
    return ok;
}

/* Impostor atlases, the ground's light and its baked surface kept between runs: the picture
 * made from the cache is the baked one byte for byte; an entry is read
 * (one holding other, sound values changes the picture); a damaged or
 * cut-short entry is baked again and rewritten as it was. */
static int t_bakes_cached(void)
{
    forest *f = get_forest();
    REQUIRE(f);
    char dir[600], path[900];
    snprintf(dir, sizeof dir, "%s/bake-cache", test_dir());
    render_camera cam[3];
    views(f, cam);
    sy_image ref = {0}, img = {0};
    render_stats st;
    REQUIRE(draw(f, &cam[2], 0, 1, &ref, &st) && st.plants[2] > 0);
    size_t bytes = (size_t)W * H * 4;
    REQUIRE(draw_cached(f, dir, &cam[2], &img));
    CHECK(memcmp(img.pixels, ref.pixels, bytes) == 0);
    sy_image_free(&img);
    CHECK(cache_entries(dir, "impostor", path, sizeof path) == f->sc.species_count);
    const char *kinds[4] = {"impostor", "sun", "sky", "surface"};
    for (int k = 0; k < 4; k++) {
        REQUIRE(cache_entries(dir, kinds[k], path, sizeof path) >= 1);
        void *data;
        size_t size;
        sy_error e = {0};
        REQUIRE(sy_file_read(path, &data, &size, &e) == SY_OK && size > SY_CACHE_HEADER + 8);
        unsigned char *b = data;
        /* Read, not baked: a sound entry of other values shows. */
        if (k == 1) {
            unsigned char *dark = sy_malloc(size);
            REQUIRE(dark);
            memcpy(dark, b, SY_CACHE_HEADER);
            memset(dark + SY_CACHE_HEADER, 0, size - SY_CACHE_HEADER - 8); /* no sun anywhere */
            uint64_t sum = sy_hash_bytes(SY_FNV_START, dark, size - 8);
            memcpy(dark + size - 8, &sum, 8);
            REQUIRE(test_write(path, dark, size));
            sy_free(dark);
            REQUIRE(draw_cached(f, dir, &cam[2], &img));
            CHECK_MSG(mad(&img, &ref) > 2.0, "the ground without sun differs by %.2f/255", mad(&img, &ref));
            sy_image_free(&img);
        }
        /* One byte changed, then the file cut short: baked again, the
         * same picture, and the entry written again (the baked one). */
        for (int pass = 0; pass < 2; pass++) {
            unsigned char keep = b[size / 2];
            b[size / 2] ^= 0x5a;
            REQUIRE(test_write(path, b, pass ? size / 3 : size));
            b[size / 2] = keep;
            REQUIRE(draw_cached(f, dir, &cam[2], &img));
            CHECK_MSG(memcmp(img.pixels, ref.pixels, bytes) == 0, "%s entry damaged (pass %d): another picture", kinds[k],
                      pass);
            sy_image_free(&img);
            void *again;
            size_t n;
            REQUIRE(sy_file_read(path, &again, &n, &e) == SY_OK);
            CHECK(n == size && memcmp(again, b, size) == 0);
            sy_free(again);
        }
        sy_free(data);
    }
    sy_image_free(&ref);
    return 0;
}

TEST_MAIN(TEST(t_lod_keeps_the_look), TEST(t_sway_same_at_every_level), TEST(t_impostor_matches_mesh), TEST(t_crossfade_between_levels), TEST(t_no_pops), TEST(t_felled_trees_vanish), TEST(t_baselines_draw_every_plant), TEST(t_bakes_cached))
