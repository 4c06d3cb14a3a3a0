#include "scene/scene.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "test.h"
#include "test_util.h"

static int t_default_scene(void)
{
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    terrain_desc td = scene_config_terrain(cfg);
    const terrain_desc *t = &td;
    CHECK(strcmp(t->source, "procedural") == 0);
    CHECK(t->size_x_m == 0 && t->size_z_m == 0); /* auto */
    CHECK(t->height_max_m == 350.0f && t->resolution == 1025 && t->seed == 1);
    CHECK(strcmp(scene_config_get(cfg, "terrain", "size_x_m"), "auto") == 0);
    CHECK(scene_config_get(cfg, "terrain", "nope") == NULL);
    /* The embedded text is the shipped file. */
    void *file;
    size_t n;
    REQUIRE(sy_file_read(SYLVA_SOURCE_DIR "/data/default.ini", &file, &n, &e) == SY_OK);
    CHECK(n == strlen(scene_default_ini) && memcmp(file, scene_default_ini, n) == 0);
    sy_free(file);
    scene_config_destroy(cfg);
    scene_config_destroy(NULL);
    return 0;
}

static int t_set_and_files(void)
{
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK(scene_config_set(cfg, "terrain.height_max_m=1500", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "terrain.size_x_m=20000", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "terrain.seed=18446744073709551615", "--set", &e) == SY_OK);
    terrain_desc td = scene_config_terrain(cfg);
    const terrain_desc *t = &td;
    CHECK(t->height_max_m == 1500.0f && t->size_x_m == 20000.0f && t->seed == UINT64_MAX);

    const char *ini = "; a scene\n[terrain]\nsource = maps/dem.png\nheight_max_m = 800 ; inline comment\n";
    const char *path = test_path("scene.ini");
    REQUIRE(test_write(path, ini, strlen(ini)));
    REQUIRE(scene_config_load_file(cfg, path, &e) == SY_OK);
    td = scene_config_terrain(cfg);
    char want[600];
    snprintf(want, sizeof want, "%s/maps/dem.png", test_dir());
    CHECK_MSG(strcmp(t->source, want) == 0, "source %s", t->source); /* relative to the scene file */
    CHECK(t->height_max_m == 800.0f);
    CHECK(t->size_x_m == 0.0f); /* a file replaces earlier overrides; omitted keys keep defaults */
    CHECK(t->resolution == 1025);
    CHECK(scene_config_set(cfg, "terrain.source=here.png", "--set", &e) == SY_OK);
    CHECK(strcmp(scene_config_terrain(cfg).source, "here.png") == 0); /* flags: relative to cwd */
    scene_config_destroy(cfg);
    return 0;
}

static void expect_file_error(const char *text, const char *want1, const char *want2)
{
    sy_error e = {0};
    scene_config *cfg;
    if (scene_config_create(&cfg, &e) != SY_OK) {
        CHECK(0);
        return;
    }
    const char *path = test_path("bad.ini");
    test_write(path, text, strlen(text));
    CHECK(scene_config_load_file(cfg, path, &e) == SY_ERR_INPUT);
    CHECK_MSG(strstr(e.msg, want1) && strstr(e.msg, want2), "'%s' lacks '%s' / '%s'", e.msg, want1, want2);
    CHECK(strchr(e.msg, '\n') == NULL);
    scene_config_destroy(cfg);
}

static int t_errors_name_file_and_line(void)
{
    expect_file_error("[terrain]\nseed = 3\nsize_x_m = -4\n", "bad.ini:3", "size_x_m");
    expect_file_error("[terrain]\nsize_z_m = nan\n", "bad.ini:2", "size_z_m");
    expect_file_error("[terrain]\n\nfoo = 1\n", "bad.ini:3", "unknown key 'foo'");
    expect_file_error("[weather]\nrain = 1\n", "bad.ini:2", "unknown section [weather]");
    expect_file_error("[wind]\nvolatility = 3\n", "bad.ini:2", "50..10000");
    expect_file_error("[wind]\npendulum = fast\n", "bad.ini:2", "smooth|seed");
    expect_file_error("[species.fir]\nlength = big\n", "bad.ini:2", "species.fir.length");
    expect_file_error("[terrain]\njust words\n", "bad.ini:2", "key = value");
    expect_file_error("[terrain]\nresolution = 1\n", "bad.ini:2", "2..16384");
    expect_file_error("[terrain]\nresolution = 12x\n", "bad.ini:2", "resolution");
    expect_file_error("[terrain]\nseed = -1\n", "bad.ini:2", "seed");
    expect_file_error("[terrain]\nheight_max_m = 1e9\n", "bad.ini:2", "height_max_m");
    expect_file_error("[terrain]\nsource =\n", "bad.ini:2", "source");
    char long_line[6000] = "[terrain]\nsource = ";
    memset(long_line + strlen(long_line), 'a', 5000);
    expect_file_error(long_line, "bad.ini:2", "longer than");

    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    const char *bad_sets[] = {"terrain.seed", "seed=3", ".seed=3", "terrain.=3", "terrain.nope=1",
                              "terrain.size_x_m=0", "terrain.size_x_m=inf"};
    for (size_t k = 0; k < sizeof bad_sets / sizeof bad_sets[0]; k++) {
        sy_error se = {0};
        CHECK_MSG(scene_config_set(cfg, bad_sets[k], "--set", &se) == SY_ERR_INPUT, "%s", bad_sets[k]);
        CHECK(strstr(se.msg, "--set") != NULL);
    }
    sy_error me = {0};
    CHECK(scene_config_load_file(cfg, test_path("missing.ini"), &me) == SY_ERR_INPUT);
    CHECK(strstr(me.msg, "missing.ini") != NULL);
    /* Cross-key checks name where the value came from. */
    CHECK(scene_config_set(cfg, "terrain.height_min_m=900", "--set", &e) == SY_OK);
    scene sc;
    sy_error be = {0};
    CHECK(scene_build(cfg, &sc, &be) == SY_ERR_INPUT);
    CHECK_MSG(strstr(be.msg, "height_max_m") && strstr(be.msg, "data/default.ini:"), "%s", be.msg);
    scene_config_destroy(cfg);
    return 0;
}

static int t_build(void)
{
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK(scene_config_set(cfg, "terrain.resolution=129", "--set", &e) == SY_OK);
    scene sc;
    REQUIRE(scene_build(cfg, &sc, &e) == SY_OK);
    CHECK(sc.terrain.width == 129 && sc.terrain.size_x == 2048.0f);
    CHECK(sc.chunks.chunks_x * sc.chunks.chunk_quads >= 128);
    CHECK(sc.wind && wind_field_cells_x(sc.wind) == 64); /* 2048 m in 32 m cells */
    scene_free(&sc);
    CHECK(scene_config_set(cfg, "terrain.source=absent.png", "--terrain", &e) == SY_OK);
    sy_error be = {0};
    CHECK(scene_build(cfg, &sc, &be) == SY_ERR_INPUT && strstr(be.msg, "absent.png"));
    scene_config_destroy(cfg);
    return 0;
}

static int t_wind_and_species(void)
{
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    wind_pendulum_params pendulums[SCENE_MAX_SPECIES];
    wind_field_desc wdesc = scene_config_wind(cfg, pendulums);
    const wind_field_desc *w = &wdesc;
    CHECK(w->gust.speed_min == 1.0f && w->gust.speed_max == 12.0f && w->gust.volatility == 600.0f);
    CHECK(w->gust.dir_min_deg == 315.0f && w->gust.dir_max_deg == 45.0f && w->cell_m == 32.0f);
    CHECK(w->front_speed_mps == 0.0f && w->pendulum == WIND_PENDULUM_SMOOTH);
    /* The default scene's species, largest first; each sways as its kind. */
    REQUIRE(scene_config_species_count(cfg) == 4 && w->species_count == 4);
    const char *names[4] = {"pine", "broadleaf", "shrub", "grass"};
    for (int k = 0; k < 4; k++) CHECK(strcmp(scene_config_species_name(cfg, k), names[k]) == 0);
    CHECK(w->species[0].length > w->species[2].length && w->species[2].length > w->species[3].length);
    CHECK(scene_config_set(cfg, "wind.pendulum=seed", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "wind.noise_amount=0", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "species.pine.length=120", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "species.oak.damping=0.9", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "species.oak.model=builtin:broadleaf", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "species.pine.damping=0.95", "--set", &e) == SY_OK);
    wdesc = scene_config_wind(cfg, pendulums);
    CHECK(w->pendulum == WIND_PENDULUM_SEED && w->noise_amount < 0.0f); /* 0 in a file: none */
    REQUIRE(scene_config_species_count(cfg) == 5 && w->species_count == 5);
    CHECK(strcmp(scene_config_species_name(cfg, 4), "oak") == 0);
    CHECK(scene_config_species_index(cfg, "oak") == 4 && scene_config_species_index(cfg, "elm") == -1);
    CHECK(w->species[0].length == 120.0f && w->species[0].damping == 0.95f);
    CHECK(w->species[4].length == 300.0f && w->species[4].damping == 0.9f); /* the kind's default fills the rest */
    veg_species_desc sd;
    veg_texture_binding tb[4];
    CHECK(scene_config_set(cfg, "species.oak.texture.Bark=bark.png", "--set", &e) == SY_OK);
    REQUIRE(scene_config_species_desc(cfg, 4, &sd, tb, 4, &e) == SY_OK);
    CHECK(strcmp(sd.model, "builtin:broadleaf") == 0 && sd.texture_count == 1);
    CHECK(strcmp(tb[0].material, "Bark") == 0 && strcmp(tb[0].path, "bark.png") == 0);
    uint64_t oak_seed = sd.seed;
    REQUIRE(scene_config_species_desc(cfg, 0, &sd, NULL, 0, &e) == SY_OK);
    CHECK(oak_seed != sd.seed); /* seeds from names: species of one model still differ */
    /* A scene file with species of its own drops the others. */
    const char *ini = "[species.birch]\nlength = 80\n[wind]\nspeed_max = 30\n";
    const char *path = test_path("birch.ini");
    REQUIRE(test_write(path, ini, strlen(ini)));
    REQUIRE(scene_config_load_file(cfg, path, &e) == SY_OK);
    CHECK(scene_config_species_count(cfg) == 1 && strcmp(scene_config_species_name(cfg, 0), "birch") == 0);
    CHECK(scene_config_wind(cfg, NULL).gust.speed_max == 30.0f);
    CHECK_MSG(strstr(scene_config_where(cfg, "wind", "speed_max"), "birch.ini:4") != NULL, "%s",
              scene_config_where(cfg, "wind", "speed_max"));
    /* Cross-key errors from the wind module name the line. */
    CHECK(scene_config_set(cfg, "terrain.resolution=65", "--set", &e) == SY_OK);
    const char *bad = "[wind]\nspeed_min = 20\nspeed_max = 10\n";
    REQUIRE(test_write(path, bad, strlen(bad)));
    REQUIRE(scene_config_load_file(cfg, path, &e) == SY_OK);
    CHECK(scene_config_set(cfg, "terrain.resolution=65", "--set", &e) == SY_OK);
    scene sc;
    sy_error be = {0};
    CHECK(scene_build(cfg, &sc, &be) == SY_ERR_INPUT);
    CHECK_MSG(strstr(be.msg, "birch.ini:2: wind.speed_min = 20 is above speed_max = 10") != NULL, "%s", be.msg);
    sy_error se = {0};
    CHECK(scene_config_set(cfg, "species..length=3", "--set", &se) == SY_ERR_INPUT);
    scene_config_destroy(cfg);
    return 0;
}

/* ---- obstacles from the scene file ------------------------------------------ */

/* A small flat-ish terrain under a dense shrub that is stored (not ground
 * cover), so every plant can be looked at. */
#define OBSTACLE_GROUND                                                                                          \
    "[terrain]\nsize_x_m = 256\nsize_z_m = 256\nresolution = 129\nheight_max_m = 20\n"                          \
    "[species.bush]\nmodel = builtin:shrub\nkind = shrub\ndensity_per_ha = 1500\nmin_spacing_m = 1.5\n"       \
    "slope_max_deg = 60\ncluster = 0\n"

/* Loads `text` as the file `name` in the scratch folder and builds it;
 * places its plants when `place`. */
static sy_status obstacle_scene(const char *text, const char *name, int place, scene *sc, sy_error *e)
{
    memset(sc, 0, sizeof *sc);
    const char *path = test_path(name);
    if (!test_write(path, text, strlen(text))) return sy_fail(e, SY_ERR_RUNTIME, "cannot write %s", path);
    scene_config *cfg;
    sy_status st = scene_config_create(&cfg, e);
    if (st) return st;
    st = scene_config_load_file(cfg, path, e);
    if (st == SY_OK) st = scene_build(cfg, sc, e);
    scene_config_destroy(cfg);
    if (st == SY_OK && place) {
        veg_place_stats ps;
        st = scene_place(sc, 0, &ps, e);
        if (st) scene_free(sc);
    }
    return st;
}

/* Stored plants by where their base lies in the frame of a square of
 * half-side `half` about (cx, cz), turned by yaw_deg as obstacles turn:
 * well inside it (half - 0.1), and in the ring from half + 1 to 2 half.
 * The heights of those inside go to *ylo, *yhi. */
static void count_around(const scene *sc, float cx, float cz, float yaw_deg, float half, size_t *inside, size_t *ring,
                         float *ylo, float *yhi)
{
    double c = cos(yaw_deg * 3.14159265358979 / 180.0), s = sin(yaw_deg * 3.14159265358979 / 180.0);
    *inside = *ring = 0;
    *ylo = INFINITY, *yhi = -INFINITY;
    for (size_t k = 0; sc->store && k < veg_store_count(sc->store); k++) {
        veg_instance v;
        veg_store_get(sc->store, k, &v);
        double dx = v.pos[0] - cx, dz = v.pos[2] - cz;
        double lx = c * dx - s * dz, lz = s * dx + c * dz; /* back into the square's frame */
        double m = fmax(fabs(lx), fabs(lz));
        if (m < half - 0.1) {
            (*inside)++;
            *ylo = fminf(*ylo, v.pos[1]), *yhi = fmaxf(*yhi, v.pos[1]);
        } else if (m > half + 1.0 && m < 2.0 * half) {
            (*ring)++;
        }
    }
}

static const char *const barn_text = OBSTACLE_GROUND "[obstacle.barn]\nmodel = builtin:box ; a 40 x 40 m barn\n"
                                                     "position = 128, auto, 128\nyaw_deg = 30\nscale = 40, 10, 40\n";

static int t_obstacle_blocks(void)
{
    sy_error e = {0};
    scene sc;
    /* Without the barn its ground is planted like the rest. */
    REQUIRE(obstacle_scene(OBSTACLE_GROUND, "open.ini", 1, &sc, &e) == SY_OK);
    size_t inside, ring, open_inside;
    float ylo, yhi;
    count_around(&sc, 128, 128, 30, 20, &open_inside, &ring, &ylo, &yhi);
    CHECK_MSG(open_inside > 150, "%zu plants where the barn would stand", open_inside);
    CHECK(sc.obstacle_count == 0 && sc.obstacles == NULL);
    uint64_t open_fingerprint = scene_fingerprint(&sc);
    scene_free(&sc);

    sy_status st = obstacle_scene(barn_text, "barn.ini", 0, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st) return 0;
    REQUIRE(sc.obstacle_count == 1 && sc.rt);
    const scene_obstacle *o = &sc.obstacles[0];
    CHECK(strcmp(o->name, "barn") == 0 && o->flags == TERRAIN_OBSTACLE_BLOCKS && o->triangles == 12);
    CHECK(o->geom != TERRAIN_GEOM_GROUND && o->geom != TERRAIN_GEOM_NONE);
    CHECK(terrain_rt_geometry_flags(sc.rt, o->geom) == TERRAIN_OBSTACLE_BLOCKS);
    /* Standing on the ground at its position, 10 m tall, turned 30 degrees. */
    float ground = terrain_height_tri(&sc.terrain, 128, 128), reach = 20.0f * (cosf(0.5235988f) + sinf(0.5235988f));
    CHECK_NEAR(o->bounds_min[1], ground, 1e-3);
    CHECK_NEAR(o->bounds_max[1], ground + 10.0f, 1e-3);
    CHECK_NEAR(o->bounds_min[0], 128.0f - reach, 1e-3);
    CHECK_NEAR(o->bounds_max[0], 128.0f + reach, 1e-3);
    CHECK_NEAR(o->bounds_min[2], 128.0f - reach, 1e-3);
    CHECK_NEAR(o->bounds_max[2], 128.0f + reach, 1e-3);
    uint32_t g = TERRAIN_GEOM_NONE;
    CHECK_NEAR(terrain_raycast_down1(sc.rt, 128, 128, &g), ground + 10.0f, 1e-3);
    CHECK(g == o->geom);
    /* Its corner (19.5, 19.5 in its own frame) is under its roof; the
     * corner of the square turned the other way is open ground. */
    for (int turn = 1; turn >= -1; turn -= 2) {
        double a = turn * 3.14159265358979 / 6.0, c = cos(a), s = sin(a);
        float x = 128.0f + (float)(19.5 * (c + s)), z = 128.0f + (float)(19.5 * (c - s));
        float y = terrain_raycast_down1(sc.rt, x, z, &g);
        if (turn > 0) {
            CHECK(g == o->geom);
            CHECK_NEAR(y, ground + 10.0f, 1e-3);
        } else {
            CHECK(g == TERRAIN_GEOM_GROUND);
            CHECK_NEAR(y, terrain_height_tri(&sc.terrain, x, z), 1e-3);
        }
    }

    veg_place_stats ps;
    REQUIRE(scene_place(&sc, 0, &ps, &e) == SY_OK);
    count_around(&sc, 128, 128, 30, 20, &inside, &ring, &ylo, &yhi);
    CHECK_MSG(inside == 0, "%zu plants inside the barn's walls", inside);
    /* The ring around it (0.46 ha) is planted as densely as anywhere. */
    CHECK_MSG((double)ring > 0.7 * 1500 * (80.0 * 80.0 - 42.0 * 42.0) / 1e4, "%zu plants around the barn", ring);
    /* A .svi is the barn's: it loads here, not into the scene without it. */
    CHECK(scene_fingerprint(&sc) != open_fingerprint);
    const char *svi = test_path("barn.svi");
    REQUIRE(veg_store_write_svi(sc.store, scene_fingerprint(&sc), svi, &e) == SY_OK);
    size_t placed = veg_store_count(sc.store);
    CHECK_MSG(scene_load_instances(&sc, svi, &e) == SY_OK && veg_store_count(sc.store) == placed, "%s", e.msg);
    scene_free(&sc);
    REQUIRE(obstacle_scene(OBSTACLE_GROUND, "open.ini", 0, &sc, &e) == SY_OK);
    CHECK(sc.rt == NULL); /* a scene without obstacles makes its rt when it places */
    sy_error le = {0};
    CHECK(scene_load_instances(&sc, svi, &le) == SY_ERR_INPUT);
    scene_free(&sc);
    return 0;
}

static int t_obstacle_carries(void)
{
    char text[1024];
    snprintf(text, sizeof text, "%smode = carries\n", barn_text);
    sy_error e = {0};
    scene sc;
    sy_status st = obstacle_scene(text, "roof.ini", 1, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st) return 0;
    REQUIRE(sc.obstacle_count == 1);
    CHECK(sc.obstacles[0].flags == TERRAIN_OBSTACLE_CARRIES);
    float top = terrain_height_tri(&sc.terrain, 128, 128) + 10.0f;
    CHECK_NEAR(sc.obstacles[0].bounds_max[1], top, 1e-3);
    size_t inside, ring;
    float ylo, yhi;
    count_around(&sc, 128, 128, 30, 20, &inside, &ring, &ylo, &yhi);
    /* The roof (0.16 ha) is planted, every plant on it at its height. */
    CHECK_MSG((double)inside > 0.7 * 1500 * 0.16, "%zu plants on the roof", inside);
    CHECK_NEAR(ylo, top, 0.02);
    CHECK_NEAR(yhi, top, 0.02);
    CHECK((double)ring > 0.7 * 1500 * (80.0 * 80.0 - 42.0 * 42.0) / 1e4);
    scene_free(&sc);
    /* A species that keeps off obstacles keeps off this one too. */
    snprintf(text, sizeof text, "%son_obstacles = no\n%smode = carries\n", OBSTACLE_GROUND,
             barn_text + strlen(OBSTACLE_GROUND));
    e = (sy_error){0};
    st = obstacle_scene(text, "roof.ini", 1, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st) return 0;
    count_around(&sc, 128, 128, 30, 20, &inside, &ring, &ylo, &yhi);
    CHECK_MSG(inside == 0 && ring > 300, "%zu on the roof, %zu around", inside, ring);
    scene_free(&sc);
    return 0;
}

/* A box 30 x 5 x 12 m whose origin is a corner: the origin is kept. */
static const char wall_obj[] = "# a wall\no wall\nv 0 0 0\nv 30 0 0\nv 30 0 12\nv 0 0 12\n"
                               "v 0 5 0\nv 30 5 0\nv 30 5 12\nv 0 5 12\n"
                               "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n";

static int t_obstacle_model(void)
{
    char dir[600], model[700];
    snprintf(dir, sizeof dir, "%s/models", test_dir());
    snprintf(model, sizeof model, "%s/wall.obj", dir);
    REQUIRE(mkdir(dir, 0700) == 0);
    REQUIRE(test_write(model, wall_obj, strlen(wall_obj)));
    sy_error e = {0};
    /* The mesh as the file has it, every face a triangle or two. */
    veg_triangles t;
    CHECK_MSG(veg_import_triangles(model, 0, 0, &t, &e) == SY_OK, "%s", e.msg);
    CHECK(t.index_count == 36 && t.vertex_count >= 8);
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = 0; k < t.vertex_count; k++)
        for (size_t a = 0; a < 3; a++) lo[a] = fminf(lo[a], t.xyz[3 * k + a]), hi[a] = fmaxf(hi[a], t.xyz[3 * k + a]);
    CHECK(lo[0] == 0 && lo[1] == 0 && lo[2] == 0 && hi[0] == 30 && hi[1] == 5 && hi[2] == 12);
    for (size_t k = 0; k < t.index_count; k++) CHECK(t.indices[k] < t.vertex_count);
    veg_triangles_free(&t);
    veg_triangles_free(&t);
    /* z up: the file's 12 m of z become the height. */
    CHECK(veg_import_triangles(model, 2, 0, &t, &e) == SY_OK);
    for (size_t k = 0; k < t.vertex_count; k++) CHECK(t.xyz[3 * k + 1] >= 0.0f && t.xyz[3 * k + 1] <= 12.0f);
    veg_triangles_free(&t);
    sy_error be = {0};
    CHECK(veg_import_triangles(model, 0, 11, &t, &be) == SY_ERR_INPUT);
    CHECK_MSG(strstr(be.msg, "wall.obj: 12 triangles; the mesh may have at most 11"), "%s", be.msg);
    CHECK(t.xyz == NULL && t.indices == NULL);

    /* Two walls of one file, relative to the scene file, one turned. */
    const char *text = OBSTACLE_GROUND "[obstacle.wall]\nmodel = models/wall.obj\nposition = 60, auto, 60\n"
                                       "[obstacle.wall-2]\nmodel = models/wall.obj\nposition = 150, 3.5, 150\n"
                                       "yaw_deg = 90\nscale = 1, 2, 1\nmode = carries\n";
    scene sc;
    sy_status st = obstacle_scene(text, "walls.ini", 1, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st == SY_OK) {
        REQUIRE(sc.obstacle_count == 2);
        const scene_obstacle *a = &sc.obstacles[0], *b = &sc.obstacles[1];
        CHECK(strcmp(a->name, "wall") == 0 && strcmp(b->name, "wall-2") == 0 && a->geom != b->geom);
        CHECK(a->triangles == 12 && a->flags == TERRAIN_OBSTACLE_BLOCKS && b->flags == TERRAIN_OBSTACLE_CARRIES);
        CHECK_NEAR(a->bounds_min[0], 60, 1e-4);
        CHECK_NEAR(a->bounds_max[0], 90, 1e-4);
        CHECK_NEAR(a->bounds_min[2], 60, 1e-4);
        CHECK_NEAR(a->bounds_max[2], 72, 1e-4);
        CHECK_NEAR(a->bounds_min[1], terrain_height_tri(&sc.terrain, 60, 60), 1e-3);
        /* Turned 90 degrees, x toward -z: x 150..162, z 120..150; 10 m tall from y 3.5. */
        CHECK_NEAR(b->bounds_min[0], 150, 1e-3);
        CHECK_NEAR(b->bounds_max[0], 162, 1e-3);
        CHECK_NEAR(b->bounds_min[2], 120, 1e-3);
        CHECK_NEAR(b->bounds_max[2], 150, 1e-3);
        CHECK_NEAR(b->bounds_min[1], 3.5, 1e-4);
        CHECK_NEAR(b->bounds_max[1], 13.5, 1e-4);
        size_t inside = 0, near = 0;
        for (size_t k = 0; k < veg_store_count(sc.store); k++) {
            veg_instance v;
            veg_store_get(sc.store, k, &v);
            inside += v.pos[0] > 60.1f && v.pos[0] < 89.9f && v.pos[2] > 60.1f && v.pos[2] < 71.9f;
            near += v.pos[0] > 40 && v.pos[0] < 110 && v.pos[2] > 40 && v.pos[2] < 92 &&
                    !(v.pos[0] > 59 && v.pos[0] < 91 && v.pos[2] > 59 && v.pos[2] < 73);
        }
        CHECK_MSG(inside == 0 && (double)near > 0.7 * 1500 * (70.0 * 52.0 - 32.0 * 14.0) / 1e4, "%zu inside, %zu near",
                  inside, near);
        scene_free(&sc);
    }
    remove(model);
    rmdir(dir);
    return 0;
}

/* An error found when the scene is built, in one line naming the place. */
static void expect_build_error(const char *text, const char *want1, const char *want2)
{
    sy_error e = {0};
    scene sc;
    sy_status st = obstacle_scene(text, "bad.ini", 0, &sc, &e);
    CHECK_MSG(st == SY_ERR_INPUT, "status %d: %s", (int)st, e.msg);
    if (st == SY_OK) scene_free(&sc);
    CHECK_MSG(strstr(e.msg, want1) && strstr(e.msg, want2), "'%s' lacks '%s' / '%s'", e.msg, want1, want2);
    CHECK(strchr(e.msg, '\n') == NULL);
}

static int t_obstacle_errors(void)
{
    /* Values, as they are read. */
    expect_file_error("[obstacle.a]\nposition = 1, 2\n", "bad.ini:2", "obstacle.a.position = '1, 2'");
    expect_file_error("[obstacle.a]\nposition = 1, 2, 3, 4\n", "bad.ini:2", "x, y, z in metres");
    expect_file_error("[obstacle.a]\nposition = 1, nan, 3\n", "bad.ini:2", "obstacle.a.position");
    expect_file_error("[obstacle.a]\nposition = auto, 0, 3\n", "bad.ini:2", "obstacle.a.position");
    expect_file_error("[obstacle.a]\nposition = 1,, 3\n", "bad.ini:2", "obstacle.a.position");
    expect_file_error("[obstacle.a]\nposition = 1e8, auto, 3\n", "bad.ini:2", "+-1e7");
    expect_file_error("[obstacle.a]\nposition = 1, 2e6, 3\n", "bad.ini:2", "+-1e6");
    expect_file_error("[obstacle.a]\nposition = 1 m, 2, 3\n", "bad.ini:2", "obstacle.a.position");
    expect_file_error("[obstacle.a]\n\nyaw_deg = 400\n", "bad.ini:3", "-360..360");
    expect_file_error("[obstacle.a]\nyaw_deg = inf\n", "bad.ini:2", "obstacle.a.yaw_deg");
    expect_file_error("[obstacle.a]\nscale = 0\n", "bad.ini:2", "0.001..1e+06, or three");
    expect_file_error("[obstacle.a]\nscale = 1, 2\n", "bad.ini:2", "obstacle.a.scale");
    expect_file_error("[obstacle.a]\nscale = 1, -2, 1\n", "bad.ini:2", "obstacle.a.scale");
    expect_file_error("[obstacle.a]\nmode = floats\n", "bad.ini:2", "blocks|carries");
    expect_file_error("[obstacle.a]\nup_axis = x\n", "bad.ini:2", "auto|y|z");
    expect_file_error("[obstacle.a]\ncolour = red\n", "bad.ini:2", "unknown key 'colour' in [obstacle.a]");
    expect_file_error("[obstacle.a]\nmodel = builtin:rock\n", "bad.ini:2", "builtin:box");
    expect_file_error("[obstacle.a]\nmodel =\n", "bad.ini:2", "obstacle.a.model is empty");
    expect_file_error("[obstacle]\nmodel = builtin:box\n", "bad.ini:2", "unknown section [obstacle]");
    expect_file_error("[obstacle.b@rn]\nmodel = builtin:box\n", "bad.ini:2", "obstacle name 'b@rn'");
    expect_file_error("[obstacle.a]\nmodel = builtin:box\n[obstacle.a]\n", "bad.ini:3", "again");
    expect_file_error("[obstacle.a]\nmode = blocks\nmode = carries\n", "bad.ini:3", "set twice");

    /* The scene as a whole, when it is built. */
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nposition = 5, auto, 5\n", "bad.ini:", "[obstacle.a] has no model");
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = builtin:box\n", "bad.ini:", "[obstacle.a] has no position");
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = builtin:box\nposition = 300, auto, 5\n", "bad.ini:15",
                       "obstacle.a.position = '300, auto, 5': x, z = 300, 5 is off the terrain (x 0..256, z 0..256)");
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = builtin:box\nposition = 5, auto, -0.5\n", "bad.ini:15",
                       "off the terrain");
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = absent.obj\nposition = 5, auto, 5\n", "bad.ini:14",
                       "obstacle.a.model: ");
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = absent.obj\nposition = 5, auto, 5\n", "absent.obj",
                       "cannot open the model");
    const char *not_a_model = test_path("words.obj");
    REQUIRE(test_write(not_a_model, "no model here\n", 14));
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = words.obj\nposition = 5, auto, 5\n", "bad.ini:14",
                       "words.obj");
    /* More obstacles than a scene holds: the first one too many is named. */
    size_t cap = 64 * (SCENE_MAX_OBSTACLES + 2);
    char *many = malloc(cap);
    REQUIRE(many);
    size_t n = (size_t)snprintf(many, cap, "%s", OBSTACLE_GROUND);
    for (int k = 0; k <= SCENE_MAX_OBSTACLES; k++)
        n += (size_t)snprintf(many + n, cap - n, "[obstacle.o%d]\nmodel = builtin:box\nposition = %d, auto, 9\n", k,
                              k % 256);
    char line[64];
    /* The ground takes 12 lines; each obstacle's first key is on its second. */
    snprintf(line, sizeof line, "bad.ini:%d: [obstacle.o%d]", 14 + 3 * SCENE_MAX_OBSTACLES, SCENE_MAX_OBSTACLES);
    expect_build_error(many, line, "is obstacle 1025; a scene holds at most 1024");
    /* ... and as many as it holds are built. */
    char *last = strstr(many, "[obstacle.o1024]");
    REQUIRE(last);
    *last = '\0';
    sy_error e = {0};
    scene sc;
    sy_status st = obstacle_scene(many, "many.ini", 0, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st == SY_OK) {
        CHECK(sc.obstacle_count == SCENE_MAX_OBSTACLES && sc.obstacles[SCENE_MAX_OBSTACLES - 1].geom == SCENE_MAX_OBSTACLES);
        scene_free(&sc);
    }
    free(many);
    /* A model of more triangles than an obstacle may have is refused
     * whole, before its mesh is built (3 vertices, 8 bytes a triangle). */
    const char *huge = test_path("huge.obj");
    FILE *f = fopen(huge, "wb");
    REQUIRE(f);
    fputs("v 0 0 0\nv 1 0 0\nv 0 0 1\n", f);
    for (int k = 0; k <= SCENE_MAX_OBSTACLE_TRIANGLES; k++) fputs("f 1 2 3\n", f);
    fclose(f);
    char want[96];
    snprintf(want, sizeof want, "huge.obj: %d triangles; the mesh may have at most %d", SCENE_MAX_OBSTACLE_TRIANGLES + 1,
             SCENE_MAX_OBSTACLE_TRIANGLES);
    expect_build_error(OBSTACLE_GROUND "[obstacle.a]\nmodel = huge.obj\nposition = 5, auto, 5\n",
                       "bad.ini:14: obstacle.a.model: ", want);
    remove(huge);

    /* From flags: obstacle.NAME.key, paths relative to the working folder. */
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK_MSG(scene_config_set(cfg, "obstacle.gate.model=builtin:box", "--set", &e) == SY_OK, "%s", e.msg);
    CHECK(scene_config_set(cfg, "obstacle.gate.position=10,auto,10", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "obstacle.gate.scale=4", "--set", &e) == SY_OK);
    CHECK(strcmp(scene_config_get(cfg, "obstacle.gate", "position"), "10,auto,10") == 0);
    CHECK(scene_config_set(cfg, "obstacle.gate.model=gate.obj", "--set", &e) == SY_OK);
    CHECK(strcmp(scene_config_get(cfg, "obstacle.gate", "model"), "gate.obj") == 0);
    const char *bad_sets[] = {"obstacle.gate.mode=open", "obstacle.position=1,2,3", "obstacle..mode=blocks",
                              "obstacle.gate.scale=1,1", "obstacle.gate.yaw_deg=nan"};
    for (size_t k = 0; k < sizeof bad_sets / sizeof bad_sets[0]; k++) {
        sy_error se = {0};
        CHECK_MSG(scene_config_set(cfg, bad_sets[k], "--set", &se) == SY_ERR_INPUT, "%s", bad_sets[k]);
        CHECK_MSG(strstr(se.msg, "--set") && !strchr(se.msg, '\n'), "%s", se.msg);
    }
    sy_error se = {0};
    CHECK(scene_config_set(cfg, "obstacle.position=1,2,3", "--set", &se) == SY_ERR_INPUT);
    CHECK_MSG(strstr(se.msg, "expected obstacle.NAME.key=value"), "%s", se.msg);
    scene_config_destroy(cfg);
    return 0;
}

/* The default scene places what it placed when these figures were taken:
 * the count and a hash of every stored plant (and the scene's fingerprint,
 * which .svi files carry), as measured on Debian 12 on x86-64. A change
 * that moves them on purpose (the erosion in tiles did) measures them
 * again; any other change must leave them. */
static int t_default_scene_unchanged(void)
{
    sy_error e = {0};
    scene sc;
    sy_status st = scene_open(NULL, NULL, 0, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st) return 0;
    CHECK(sc.obstacle_count == 0 && sc.obstacles == NULL);
    uint64_t h = 1469598103934665603ull;
    size_t n = veg_store_count(sc.store);
    for (size_t k = 0; k < n; k++) {
        veg_instance v;
        veg_store_get(sc.store, k, &v);
        const unsigned char *p = (const unsigned char *)&v;
        for (size_t b = 0; b < sizeof v; b++) h = (h ^ p[b]) * 1099511628211ull;
    }
    CHECK_MSG(n == 81042, "%zu plants", n);
    CHECK_MSG(h == 0x8efdb6b65d89628cull, "plants hash to %016llx", (unsigned long long)h);
    CHECK_MSG(scene_fingerprint(&sc) == 0x964ec73dca2e387aull, "fingerprint %016llx",
              (unsigned long long)scene_fingerprint(&sc));
    scene_free(&sc);
    return 0;
}

/* inih keeps a section name in a fixed buffer and cuts the rest; a cut name
 * is refused, so two long species never become one. */
static int t_long_names(void)
{
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    /* The fuzzer's file: two species whose names differ only in letter 61. */
    const char *merged = SYLVA_SOURCE_DIR "/tests/data/fuzz/ini-long-species-names-merged.ini";
    CHECK(scene_config_load_file(cfg, merged, &e) == SY_ERR_INPUT);
    CHECK_MSG(strstr(e.msg, "ini-long-species-names-merged.ini:3: section [species.") && strstr(e.msg, "at most "),
              "%s", e.msg);
    CHECK(strchr(e.msg, '\n') == NULL);
    /* The most that fits, as the message says, is taken whole; one more
     * character is refused. */
    const char *most = strstr(e.msg, "at most ");
    REQUIRE(most);
    int max = atoi(most + 8);
    REQUIRE(max > 9 && max < 200);
    char name[256], ini[1200];
    memset(name, 'n', sizeof name);
    name[max - 8] = '\0'; /* "species." + name */
    const char *path = test_path("long.ini");
    for (int extra = 0; extra < 2; extra++) {
        snprintf(ini, sizeof ini, "[terrain]\nresolution = 65\n[species.%s%s]\nmodel = builtin:shrub\n[species.%s%s]\n"
                 "model = builtin:grass\n", name, extra ? "X" : "", name, extra ? "Y" : "");
        REQUIRE(test_write(path, ini, strlen(ini)));
        sy_error le = {0};
        sy_status st = scene_config_load_file(cfg, path, &le);
        if (extra) {
            CHECK(st == SY_ERR_INPUT);
            CHECK_MSG(strstr(le.msg, "long.ini:3: section [species.") && strstr(le.msg, most), "%s", le.msg);
        } else {
            /* The same name twice, full length: the second header is refused. */
            CHECK(st == SY_ERR_INPUT);
            CHECK_MSG(strstr(le.msg, "long.ini:5: section [species.") && strstr(le.msg, "again (first at line 3)"),
                      "%s", le.msg);
        }
    }
    /* Names of the most length that differ in their last character stay two. */
    snprintf(ini, sizeof ini, "[species.%.*sX]\nmodel = builtin:shrub\n[species.%.*sY]\nmodel = builtin:grass\n",
             max - 9, name, max - 9, name);
    REQUIRE(test_write(path, ini, strlen(ini)));
    sy_error_clear(&e);
    REQUIRE(scene_config_load_file(cfg, path, &e) == SY_OK);
    REQUIRE(scene_config_species_count(cfg) == 2);
    CHECK(strlen(scene_config_species_name(cfg, 0)) == (size_t)max - 8);
    CHECK(scene_config_species_name(cfg, 0)[max - 9] == 'X' && scene_config_species_name(cfg, 1)[max - 9] == 'Y');
    veg_species_desc sd;
    REQUIRE(scene_config_species_desc(cfg, 0, &sd, NULL, 0, &e) == SY_OK);
    CHECK(strcmp(sd.model, "builtin:shrub") == 0);
    REQUIRE(scene_config_species_desc(cfg, 1, &sd, NULL, 0, &e) == SY_OK);
    CHECK(strcmp(sd.model, "builtin:grass") == 0);
    /* Keys are whole however long: an unknown one is named in full. */
    char key[200];
    memset(key, 'k', sizeof key);
    key[150] = '\0';
    snprintf(ini, sizeof ini, "[terrain]\n%s = 1\n", key);
    REQUIRE(test_write(path, ini, strlen(ini)));
    sy_error_clear(&e);
    CHECK(scene_config_load_file(cfg, path, &e) == SY_ERR_INPUT);
    CHECK_MSG(strstr(e.msg, "long.ini:2: unknown key '") && strstr(e.msg, key), "%s", e.msg);
    /* Lines up to the stated limit are read, not only inih's 200 bytes. */
    char source[400];
    memset(source, 's', 300);
    memcpy(source + 300, ".png", 5);
    snprintf(ini, sizeof ini, "[terrain]\nsource = %s\n", source);
    REQUIRE(test_write(path, ini, strlen(ini)));
    CHECK_MSG(scene_config_load_file(cfg, path, &e) == SY_OK, "%s", e.msg);
    const char *got = scene_config_get(cfg, "terrain", "source");
    CHECK(got && strlen(got) > 300 && strcmp(got + strlen(got) - strlen(source), source) == 0);
    /* A byte order mark before the first header is no part of its name. */
    snprintf(ini, sizeof ini, "\xEF\xBB\xBF[terrain]\nresolution = 65\n");
    REQUIRE(test_write(path, ini, strlen(ini)));
    CHECK_MSG(scene_config_load_file(cfg, path, &e) == SY_OK, "%s", e.msg);
    CHECK(scene_config_terrain(cfg).resolution == 65);
    snprintf(ini, sizeof ini, "\xEF\xBB\xBFseed = 5\n");
    REQUIRE(test_write(path, ini, strlen(ini)));
    sy_error_clear(&e);
    CHECK(scene_config_load_file(cfg, path, &e) == SY_ERR_INPUT);
    CHECK_MSG(strstr(e.msg, "long.ini:1: unknown section []"), "%s", e.msg);
    scene_config_destroy(cfg);
    return 0;
}

/* A user's file that happens to be called data/default.ini (an edited copy
 * of the default scene) is the user's: its species are the scene's. */
static int t_user_default_ini(void)
{
    char dir[600], path[700], cwd[1024];
    snprintf(dir, sizeof dir, "%s/data", test_dir());
    snprintf(path, sizeof path, "%s/default.ini", dir);
    REQUIRE(mkdir(dir, 0700) == 0);
    /* The default text with sparser pines, its shrub renamed bush, and
     * without its grass. */
    const char *density = strstr(scene_default_ini, "density_per_ha = 170");
    const char *shrub = strstr(scene_default_ini, "[species.shrub]");
    const char *grass = strstr(scene_default_ini, "[species.grass]");
    REQUIRE(density && shrub && grass && density < shrub && shrub < grass);
    FILE *f = fopen(path, "wb");
    REQUIRE(f);
    fwrite(scene_default_ini, 1, (size_t)(density - scene_default_ini), f);
    fputs("density_per_ha = 20", f);
    const char *after = density + strlen("density_per_ha = 170");
    fwrite(after, 1, (size_t)(shrub - after), f);
    fputs("[species.bush]", f);
    after = shrub + strlen("[species.shrub]");
    fwrite(after, 1, (size_t)(grass - after), f);
    fclose(f);

    REQUIRE(getcwd(cwd, sizeof cwd));
    REQUIRE(chdir(test_dir()) == 0);
    sy_error e = {0};
    scene_config *cfg = NULL;
    sy_status st = scene_config_create(&cfg, &e);
    for (int as = 0; as < 2 && st == SY_OK; as++) {
        /* By the same relative name as the built-in one, and by a longer path. */
        st = scene_config_load_file(cfg, as ? path : "data/default.ini", &e);
        CHECK_MSG(st == SY_OK, "%s", e.msg);
        if (st) break;
        CHECK_MSG(scene_config_species_count(cfg) == 3, "%d species", scene_config_species_count(cfg));
        CHECK(scene_config_species_index(cfg, "bush") == 2 && scene_config_species_index(cfg, "shrub") == -1);
        CHECK(scene_config_species_index(cfg, "grass") == -1);
        const char *d = scene_config_get(cfg, "species.pine", "density_per_ha");
        CHECK(d && strcmp(d, "20") == 0);
        CHECK(strstr(scene_config_where(cfg, "species.pine", "model"), "data/default.ini:"));
        CHECK(scene_config_set(cfg, "terrain.resolution=65", "--set", &e) == SY_OK);
        scene sc;
        sy_error be = {0};
        CHECK_MSG(scene_build(cfg, &sc, &be) == SY_OK, "%s", be.msg);
        if (be.status == SY_OK) {
            CHECK(sc.species_count == 3 && sc.rules[0].density_per_ha == 20.0f);
            scene_free(&sc);
        }
    }
    /* Without a file the built-in scene is all there is: its four species. */
    scene_config_destroy(cfg);
    cfg = NULL;
    if (scene_config_create(&cfg, &e) == SY_OK) CHECK(scene_config_species_count(cfg) == 4);
    scene_config_destroy(cfg);
    CHECK(chdir(cwd) == 0);
    remove(path);
    rmdir(dir);
    return 0;
}

/* ---- a game's locale ------------------------------------------------------
 * A game may call setlocale(LC_ALL, "") in a locale whose decimal separator
 * is a comma; sylva's files still say "0.5". A fresh system has no such
 * locale installed, so one is built with localedef into a scratch folder
 * and found through LOCPATH. */

extern char **environ;

static char locale_dir[256];

static void rm_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        struct dirent *e;
        char p[1024];
        while (d && (e = readdir(d)))
            if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
                snprintf(p, sizeof p, "%s/%s", path, e->d_name);
                rm_tree(p);
            }
        if (d) closedir(d);
    }
    remove(path);
}

static void locale_dir_cleanup(void) { rm_tree(locale_dir); }

/* Switches the process to the locale `input`.`charmap` (de_DE and UTF-8),
 * an installed one or else one localedef builds; 0 with the reason in why
 * when there is none to be had. */
static int locale_switch(const char *input, const char *charmap, char *why, size_t why_size)
{
    char name[64];
    snprintf(name, sizeof name, "%s.%s", input, charmap);
    if (setlocale(LC_ALL, name)) return 1;
    if (!locale_dir[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(locale_dir, sizeof locale_dir, "%s/sylva-locale-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
        if (!mkdtemp(locale_dir)) {
            snprintf(why, why_size, "mkdtemp %s: %s", locale_dir, strerror(errno));
            locale_dir[0] = '\0';
            return 0;
        }
        atexit(locale_dir_cleanup);
    }
    char out[400], log[400];
    snprintf(out, sizeof out, "%s/%s", locale_dir, name);
    snprintf(log, sizeof log, "%s/%s.log", locale_dir, name);
    char *argv[] = {"localedef", "-c", "-i", (char *)input, "-f", (char *)charmap, out, NULL};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid;
    int rc = posix_spawnp(&pid, "localedef", &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        snprintf(why, why_size, "%s is not installed and localedef cannot be run: %s", name, strerror(rc));
        return 0;
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    /* localedef exits 1 after mere warnings, so the proof is the locale. */
    const char *old = getenv("LOCPATH");
    char saved[512] = "";
    if (old) snprintf(saved, sizeof saved, "%s", old);
    setenv("LOCPATH", locale_dir, 1);
    int ok = setlocale(LC_ALL, name) != NULL;
    if (old) setenv("LOCPATH", saved, 1);
    else unsetenv("LOCPATH");
    if (ok) return 1;
    char said[200] = "";
    FILE *f = fopen(log, "r");
    if (f) {
        if (!fgets(said, sizeof said, f)) said[0] = '\0';
        fclose(f);
    }
    said[strcspn(said, "\n")] = '\0';
    snprintf(why, why_size, "%s is not installed and localedef -i %s -f %s made none (exit status %d%s%s)", name, input,
             charmap, WIFEXITED(status) ? WEXITSTATUS(status) : -1, said[0] ? ": " : "", said);
    return 0;
}

static int comma_checks(void)
{
    /* The process really writes and reads numbers with a comma now. */
    char probe[32];
    snprintf(probe, sizeof probe, "%.1f", 0.5);
    REQUIRE(strcmp(localeconv()->decimal_point, ",") == 0 && strcmp(probe, "0,5") == 0);
    REQUIRE(strtod("0,5", NULL) == 0.5);

    /* (a) A setting from a flag and from a scene file line. */
    sy_error e = {0};
    scene_config *cfg;
    sy_status st = scene_config_create(&cfg, &e); /* the built-in scene has fractions too */
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st) return 0;
    const int cols = 41, rows = 21;
    char *asc = malloc(16384);
    REQUIRE(asc);
    size_t n = (size_t)snprintf(asc, 16384, "ncols %d\nnrows %d\nxllcorner 0.0\nyllcorner 0.0\ncellsize 0.5\n"
                                            "NODATA_value -9999.5\n", cols, rows);
    for (int j = 0; j < rows; j++)
        for (int i = 0; i < cols; i++)
            n += (size_t)snprintf(asc + n, 16384 - n, "%d.25%c", 100 + i + j, i + 1 < cols ? ' ' : '\n');
    int wrote = test_write(test_path("comma.asc"), asc, n);
    free(asc);
    REQUIRE(wrote);
    const char *ini = "[scene]\nlod_scale = 1.5\nterrain_error_px = 6\n[terrain]\nsource = comma.asc\n[wind]\nspeed_max = 7.25\n"
                      "noise_amount = 0.25\n[species.fir]\nmodel = builtin:pine\nlength = 2.5\nscale_min = 0.75\n"
                      "scale_max = 1.25\naltitude_min_m = 100.5\n";
    const char *path = test_path("comma.ini");
    REQUIRE(test_write(path, ini, strlen(ini)));
    CHECK_MSG(scene_config_load_file(cfg, path, &e) == SY_OK, "%s", e.msg);
    sy_error_clear(&e);
    CHECK_MSG(scene_config_set(cfg, "wind.speed_min=0.5", "--set", &e) == SY_OK, "%s", e.msg);
    wind_pendulum_params pendulums[SCENE_MAX_SPECIES];
    wind_field_desc wdesc = scene_config_wind(cfg, pendulums);
    const wind_field_desc *w = &wdesc;
    CHECK(w->gust.speed_min == 0.5f && w->gust.speed_max == 7.25f && w->noise_amount == 0.25f);
    CHECK(w->species_count == 1 && w->species[0].length == 2.5f);
    /* The decimal point is a point in every locale, and messages say so. */
    sy_error ce = {0};
    CHECK(scene_config_set(cfg, "wind.speed_min=0,5", "--set", &ce) == SY_ERR_INPUT);
    CHECK_MSG(strcmp(ce.msg, "--set: wind.speed_min = '0,5': must be a number 0..100") == 0, "%s", ce.msg);
    sy_error_clear(&ce);
    CHECK(scene_config_set(cfg, "scene.lod_scale=0.01", "--set", &ce) == SY_ERR_INPUT);
    CHECK_MSG(strcmp(ce.msg, "--set: scene.lod_scale = '0.01': must be a number 0.05..20") == 0, "%s", ce.msg);
    sy_error_clear(&ce);
    CHECK(scene_config_set(cfg, "scene.terrain_error_px=0.1", "--set", &ce) == SY_ERR_INPUT);
    CHECK_MSG(strcmp(ce.msg, "--set: scene.terrain_error_px = '0.1': must be a number 0.5..50") == 0, "%s", ce.msg);

    /* (b) The .asc header's cellsize 0.5 and its fractional heights. */
    scene sc;
    sy_error_clear(&e);
    st = scene_build(cfg, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st == SY_OK) {
        CHECK(sc.terrain.width == cols && sc.terrain.height == rows);
        CHECK_NEAR(sc.terrain.size_x, 20.0, 1e-5);
        CHECK_NEAR(sc.terrain.size_z, 10.0, 1e-5);
        CHECK_NEAR(terrain_sample(&sc.terrain, 0, 0), 100.25, 1e-4);
        CHECK_NEAR(terrain_sample(&sc.terrain, 40, 20), 160.25, 1e-4);
        CHECK_NEAR(terrain_height(&sc.terrain, 10.0f, 5.0f), 130.25, 1e-3); /* 0.5 m a sample */
        CHECK(sc.lod_scale == 1.5f && sc.terrain_error_px == 6.0f && sc.species_count == 1);
        CHECK(sc.rules[0].altitude_min_m == 100.5f && sc.rules[0].scale_min == 0.75f);

        /* (c) A CSV of instances written and read back keeps its fractions. */
        veg_store_species table = {"fir", 0.75f, 1.25f};
        veg_store *s, *back = NULL;
        REQUIRE(veg_store_create(20, 10, 8, &table, 1, &s, &e) == SY_OK);
        veg_instance in[2] = {{.pos = {3.25f, 101.5f, 7.75f}, .yaw_deg = 33.5f, .scale = 0.875f},
                              {.pos = {17.125f, 140.25f, 2.5f}, .yaw_deg = 270.25f, .scale = 1.125f}};
        CHECK(veg_store_add(s, in, 2, &e) == SY_OK && veg_store_finish(s, &e) == SY_OK);
        const char *csv = test_path("comma.csv");
        CHECK_MSG(veg_store_write_csv(s, csv, &e) == SY_OK, "%s", e.msg);
        void *text;
        size_t size;
        if (sy_file_read(csv, &text, &size, &e) == SY_OK) {
            CHECK_MSG(strstr(text, "\nfir,3.2500,") != NULL, "%s", (char *)text);
            sy_free(text);
        }
        /* A file from elsewhere, with points, reads as it says. */
        const char *ext_csv = test_path("points.csv");
        const char *rows_text = "species,x,y,z,yaw_deg,scale\nfir,3.25,101.5,7.75,33.5,0.875\n";
        REQUIRE(test_write(ext_csv, rows_text, strlen(rows_text)));
        CHECK_MSG(veg_store_read_csv(ext_csv, 20, 10, 8, &table, 1, &back, &e) == SY_OK, "%s", e.msg);
        if (back) {
            veg_instance v;
            veg_store_get(back, 0, &v);
            CHECK(veg_store_count(back) == 1);
            CHECK_NEAR(v.pos[0], 3.25, 1e-3);
            CHECK_NEAR(v.pos[1], 101.5, 1e-3);
            CHECK_NEAR(v.pos[2], 7.75, 1e-3);
            CHECK_NEAR(v.yaw_deg, 33.5, 0.1);
            CHECK_NEAR(v.scale, 0.875, 0.005);
            veg_store_destroy(back);
            back = NULL;
        }
        CHECK_MSG(scene_load_instances(&sc, csv, &e) == SY_OK, "%s", e.msg);
        CHECK_MSG(veg_store_read_csv(csv, 20, 10, 8, &table, 1, &back, &e) == SY_OK, "%s", e.msg);
        CHECK(sc.store && veg_store_count(sc.store) == 2);
        for (size_t k = 0; back && k < veg_store_count(back) && k < 2; k++) {
            veg_instance v, a;
            veg_store_get(back, k, &v);
            veg_store_get(s, k, &a);
            CHECK_NEAR(v.pos[0], a.pos[0], 1e-3);
            CHECK_NEAR(v.pos[1], a.pos[1], 1e-3);
            CHECK_NEAR(v.pos[2], a.pos[2], 1e-3);
            CHECK_NEAR(v.yaw_deg, a.yaw_deg, 0.1);
            CHECK_NEAR(v.scale, a.scale, 0.005);
            CHECK(a.pos[0] != floorf(a.pos[0]) && v.pos[0] != floorf(v.pos[0]));
        }
        veg_store_destroy(back);
        veg_store_destroy(s);
        scene_free(&sc);
    }
    scene_config_destroy(cfg);
    /* sylva switched only for its own calls: the process is as it was. */
    snprintf(probe, sizeof probe, "%.1f", 0.5);
    CHECK(strcmp(localeconv()->decimal_point, ",") == 0 && strcmp(probe, "0,5") == 0);
    return 0;
}

static int t_comma_locale(void)
{
    char saved[256], why[512];
    snprintf(saved, sizeof saved, "%s", setlocale(LC_ALL, NULL));
    if (!locale_switch("de_DE", "UTF-8", why, sizeof why)) {
        printf("skip t_comma_locale: no locale with a decimal comma: %s\n", why);
        return 77;
    }
    comma_checks();
    CHECK(setlocale(LC_ALL, saved) != NULL);
    return 0;
}

/* Turkish lower-cases 'I' to a dotless i, and an 8-bit locale takes 'ç'
 * for a letter: names and extensions stay ASCII words in any locale. */
static int t_turkish_locale(void)
{
    char saved[256], why[512];
    snprintf(saved, sizeof saved, "%s", setlocale(LC_ALL, NULL));
    if (!locale_switch("tr_TR", "ISO-8859-9", why, sizeof why)) {
        printf("skip t_turkish_locale: %s\n", why);
        return 77;
    }
    char ext[8];
    if (tolower('I') == 'i' || !isalnum(0xE7)) {
        CHECK_MSG(0, "tr_TR.ISO-8859-9 has tolower('I') = %#x, isalnum(0xE7) = %d", (unsigned)tolower('I'),
                  isalnum(0xE7));
    } else {
        CHECK(strcmp(sy_path_ext("forest/PINES.SVI", ext, sizeof ext), "svi") == 0);
        sy_error e = {0};
        scene_config *cfg;
        sy_status st = scene_config_create(&cfg, &e);
        CHECK_MSG(st == SY_OK, "%s", e.msg);
        if (st == SY_OK) {
            sy_error ne = {0};
            CHECK(scene_config_set(cfg, "species.\xE7\x61m.model=builtin:pine", "--set", &ne) == SY_ERR_INPUT);
            CHECK_MSG(strstr(ne.msg, "species name '\xE7\x61m': use 1..64 letters, digits, '_' or '-'"), "%s", ne.msg);
            CHECK_MSG(scene_config_set(cfg, "species.CAM.flutter=0.5", "--set", &e) == SY_OK, "%s", e.msg);
            scene_config_destroy(cfg);
        }
    }
    CHECK(setlocale(LC_ALL, saved) != NULL);
    return 0;
}

static int feq(float a, float b, float tol) { return fabsf(a - b) <= tol; }

/* A 4x4 grey PGM of heights -10..90 m, for rules that follow the range. */
#define ALT_TERRAIN "[terrain]\nsource = alt.pgm\nsize_x_m = 30\nsize_z_m = 30\nheight_min_m = -10\nheight_max_m = 90\n"

static void write_alt_pgm(void)
{
    unsigned char pgm[32] = "P5\n4 4\n255\n";
    size_t head = strlen((const char *)pgm);
    for (int k = 0; k < 16; k++) pgm[head + (size_t)k] = (unsigned char)(k * 17);
    CHECK(test_write(test_path("alt.pgm"), pgm, head + 16));
}

/* Altitude rules as a share of the loaded terrain's height range, mixed
 * with metres, one side open or both given. */
static int t_altitude_shares(void)
{
    write_alt_pgm();
    const char *text = ALT_TERRAIN
        "[species.a]\nmodel = builtin:pine\naltitude_min_m = 25%\naltitude_max_m = 80%\n"
        "[species.b]\nmodel = builtin:shrub\naltitude_min_m = 0\naltitude_max_m = 50 %\n"
        "[species.c]\nmodel = builtin:broadleaf\naltitude_max_m = 100%\n"
        "[species.d]\nmodel = builtin:pine\naltitude_min_m = 12.5%\n"
        "[species.e]\nmodel = builtin:pine\naltitude_min_m = 0%\naltitude_max_m = 20.5\n";
    sy_error e = {0};
    scene sc;
    sy_status st = obstacle_scene(text, "alt.ini", 0, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st) return 0;
    CHECK_MSG(sc.terrain.h_min == -10.0f && sc.terrain.h_max == 90.0f, "heights %g..%g", (double)sc.terrain.h_min,
              (double)sc.terrain.h_max);
    REQUIRE(sc.species_count == 5);
    const veg_rules *r = sc.rules;
    CHECK_MSG(feq(r[0].altitude_min_m, 15.0f, 1e-4f) && feq(r[0].altitude_max_m, 70.0f, 1e-4f), "a: %g..%g",
              (double)r[0].altitude_min_m, (double)r[0].altitude_max_m);
    CHECK_MSG(r[1].altitude_min_m == 0.0f && feq(r[1].altitude_max_m, 40.0f, 1e-4f), "b: %g..%g",
              (double)r[1].altitude_min_m, (double)r[1].altitude_max_m);
    CHECK_MSG(r[2].altitude_min_m <= -1e8f && r[2].altitude_max_m == 90.0f, "c: %g..%g", (double)r[2].altitude_min_m,
              (double)r[2].altitude_max_m);
    CHECK_MSG(feq(r[3].altitude_min_m, 2.5f, 1e-4f) && r[3].altitude_max_m >= 1e8f, "d: %g..%g",
              (double)r[3].altitude_min_m, (double)r[3].altitude_max_m);
    CHECK_MSG(r[4].altitude_min_m == -10.0f && r[4].altitude_max_m == 20.5f, "e: %g..%g", (double)r[4].altitude_min_m,
              (double)r[4].altitude_max_m);
    scene_free(&sc);

    /* The same file over a taller terrain: the shares follow it. */
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK(scene_config_load_file(cfg, test_path("alt.ini"), &e) == SY_OK);
    CHECK(scene_config_set(cfg, "terrain.height_max_m=390", "--set", &e) == SY_OK);
    CHECK(scene_config_set(cfg, "species.b.altitude_max_m=10%", "--set", &e) == SY_OK);
    st = scene_build(cfg, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st == SY_OK) {
        CHECK_MSG(feq(sc.rules[0].altitude_min_m, 90.0f, 1e-3f) && feq(sc.rules[0].altitude_max_m, 310.0f, 1e-3f),
                  "a: %g..%g", (double)sc.rules[0].altitude_min_m, (double)sc.rules[0].altitude_max_m);
        CHECK(feq(sc.rules[1].altitude_max_m, 30.0f, 1e-3f));
        scene_free(&sc);
    }
    scene_config_destroy(cfg);
    return 0;
}

static int t_altitude_share_errors(void)
{
    const char *bad[] = {"101%", "-1%", "nan%", "%", "80%%", "ten%", "1e9", "nan", "80 % m", "inf%"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char text[128];
        snprintf(text, sizeof text, "[species.fir]\nmodel = builtin:pine\naltitude_max_m = %s\n", bad[k]);
        expect_file_error(text, "bad.ini:3", "species.fir.altitude_max_m");
        expect_file_error(text, "bad.ini:3", "0%..100%");
    }
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK(scene_config_set(cfg, "species.pine.altitude_min_m=120%", "--set", &e) == SY_ERR_INPUT);
    CHECK_MSG(strstr(e.msg, "--set") && strstr(e.msg, "altitude_min_m"), "%s", e.msg);
    scene_config_destroy(cfg);

    /* Min above max once resolved: both named, with where they were set. */
    write_alt_pgm();
    expect_build_error(ALT_TERRAIN "[species.a]\nmodel = builtin:pine\naltitude_min_m = 60\naltitude_max_m = 50%\n",
                       "bad.ini:9: species.a.altitude_min_m = 60 (60 m) must be below species.a.altitude_max_m = 50% (40 m, at ",
                       "bad.ini:10) on this terrain's heights -10..90 m");
    expect_build_error(ALT_TERRAIN "[species.a]\nmodel = builtin:pine\naltitude_min_m = 70%\naltitude_max_m = 30%\n",
                       "bad.ini:9", "altitude_max_m = 30%");
    expect_build_error(ALT_TERRAIN "[species.a]\nmodel = builtin:pine\naltitude_min_m = 0%\naltitude_max_m = -10\n",
                       "bad.ini:9", "must be below");
    return 0;
}

/* The default scene's shares are its old metres on the built-in terrain. */
static int t_default_altitude_shares(void)
{
    sy_error e = {0};
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK(strchr(scene_config_get(cfg, "species.pine", "altitude_min_m"), '%') != NULL);
    scene sc;
    sy_status st = scene_build(cfg, &sc, &e);
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    if (st == SY_OK) {
        CHECK(sc.terrain.h_min == 0.0f && sc.terrain.h_max == 350.0f);
        const float want[4][2] = {{110, 255}, {-1e9f, 180}, {-1e9f, 275}, {-1e9f, 285}};
        REQUIRE(sc.species_count == 4);
        for (int k = 0; k < 4; k++)
            CHECK_MSG(sc.rules[k].altitude_min_m == want[k][0] && sc.rules[k].altitude_max_m == want[k][1], "%s: %.9g..%.9g",
                      sc.species[k]->name, (double)sc.rules[k].altitude_min_m, (double)sc.rules[k].altitude_max_m);
        scene_free(&sc);
    }
    scene_config_destroy(cfg);
    return 0;
}

/* A config written out loads back to the same settings: each key once with
 * the value in force, a model path from a file elsewhere made absolute, and
 * writing it again gives the same bytes. Values a scene file cannot hold
 * are refused and leave no file. */
static int t_write_loads_back(void)
{
    char dir[600], ini[700], out1[700], out2[700];
    snprintf(dir, sizeof dir, "%s/written", test_dir());
    REQUIRE(mkdir(dir, 0700) == 0);
    snprintf(ini, sizeof ini, "%s/mine.ini", dir);
    const char *text = "[wind]\nspeed_max = 20\n[species.oak]\nmodel = trees/oak.obj\nlength = 250\n"
                       "[species.grass]\nmodel = builtin:grass\n";
    REQUIRE(test_write(ini, text, strlen(text)));
    sy_error e = {0};
    scene_config *a = NULL, *b = NULL;
    REQUIRE(scene_config_create(&a, &e) == SY_OK && scene_config_load_file(a, ini, &e) == SY_OK);
    REQUIRE(scene_config_set(a, "wind.speed_max=25", "--set", &e) == SY_OK);
    REQUIRE(scene_config_set(a, "species.oak.damping=0.9", "--set", &e) == SY_OK);
    snprintf(out1, sizeof out1, "%s/one.ini", test_dir());
    snprintf(out2, sizeof out2, "%s/two.ini", test_dir());
    REQUIRE(scene_config_write(a, out1, "written by a test", &e) == SY_OK);
    REQUIRE(scene_config_create(&b, &e) == SY_OK);
    sy_status loaded = scene_config_load_file(b, out1, &e);
    CHECK_MSG(loaded == SY_OK, "%s", e.msg);
    REQUIRE(loaded == SY_OK);
    CHECK(strcmp(scene_config_get(b, "wind", "speed_max"), "25") == 0);
    CHECK(strcmp(scene_config_get(b, "species.oak", "damping"), "0.9") == 0);
    CHECK(strcmp(scene_config_get(b, "species.oak", "length"), "250") == 0);
    CHECK(strcmp(scene_config_get(b, "wind", "speed_min"), scene_config_get(a, "wind", "speed_min")) == 0);
    CHECK(scene_config_species_count(b) == 2 && strcmp(scene_config_species_name(b, 0), "oak") == 0);
    const char *model = scene_config_get(b, "species.oak", "model");
    CHECK_MSG(model[0] == '/' && strstr(model, "/written/trees/oak.obj"), "%s", model);
    CHECK(strcmp(scene_config_get(b, "species.grass", "model"), "builtin:grass") == 0);
    REQUIRE(scene_config_write(b, out2, "written by a test", &e) == SY_OK);
    void *x, *y;
    size_t nx, ny;
    REQUIRE(sy_file_read(out1, &x, &nx, &e) == SY_OK && sy_file_read(out2, &y, &ny, &e) == SY_OK);
    CHECK(nx == ny && memcmp(x, y, nx) == 0);
    CHECK(strstr(x, "; written by a test\n[scene]") == x || strstr(x, "; written by a test\n["));
    sy_free(x), sy_free(y);
    REQUIRE(scene_config_set(a, "species.oak.texture.Bark=a;b.png", "--set", &e) == SY_OK);
    snprintf(out1, sizeof out1, "%s/bad.ini", test_dir());
    CHECK(scene_config_write(a, out1, NULL, &e) == SY_ERR_INPUT && strstr(e.msg, "texture.Bark"));
    CHECK(access(out1, F_OK) != 0);
    scene_config_destroy(a), scene_config_destroy(b);
    return 0;
}

/* Stored plants kept in the cache: the second placement is the first
 * byte for byte and says it came from the cache; another rule is placed
 * anew; a damaged entry is placed again and rewritten as it was. */
static sy_status cached_place(const char *dir, const char *set, scene *sc, veg_place_stats *ps, void **svi, size_t *size,
                              sy_error *e)
{
    scene_config *cfg;
    sy_status st = scene_config_create(&cfg, e);
    if (st) return st;
    st = scene_config_set(cfg, "terrain.resolution=129", "--set", e);
    if (st == SY_OK) st = scene_config_set(cfg, "terrain.size_x_m=512", "--set", e);
    if (st == SY_OK) st = scene_config_set(cfg, "terrain.size_z_m=512", "--set", e);
    if (st == SY_OK && set) st = scene_config_set(cfg, set, "--set", e);
    if (st == SY_OK) st = scene_config_set_cache_dir(cfg, dir, e);
    if (st == SY_OK) st = scene_build(cfg, sc, e);
    scene_config_destroy(cfg);
    if (st == SY_OK) st = scene_place(sc, 0, ps, e);
    if (st == SY_OK) st = veg_store_encode_svi(sc->store, scene_fingerprint(sc), svi, size, e);
    return st;
}

static int t_placement_cached(void)
{
    char dir[600], path[900] = "";
    snprintf(dir, sizeof dir, "%s/place-cache", test_dir());
    sy_error e = {0};
    scene a, b, c;
    veg_place_stats pa, pb, pc;
    void *sa, *sb, *sc_;
    size_t na, nb, nc;
    REQUIRE(cached_place(dir, NULL, &a, &pa, &sa, &na, &e) == SY_OK);
    REQUIRE(cached_place(dir, NULL, &b, &pb, &sb, &nb, &e) == SY_OK);
    CHECK(!pa.cached && pb.cached && pa.placed > 100 && pb.placed == pa.placed);
    CHECK(na == nb && memcmp(sa, sb, na) == 0);
    for (int k = 0; k < a.species_count; k++) CHECK(pa.placed_per_species[k] == pb.placed_per_species[k]);
    CHECK(b.ground != NULL);
    sy_free(sb), scene_free(&b);
    REQUIRE(cached_place(dir, "species.pine.density_per_ha=40", &c, &pc, &sc_, &nc, &e) == SY_OK);
    CHECK(!pc.cached && pc.placed != pa.placed);
    sy_free(sc_), scene_free(&c);
    DIR *d = opendir(dir);
    REQUIRE(d);
    struct dirent *de;
    int entries = 0;
    while ((de = readdir(d)))
        if (strncmp(de->d_name, "plants-", 7) == 0) entries++;
    closedir(d);
    CHECK(entries == 2);
    /* Damage the first scene's entry: placed again, and kept as it was. */
    scene_free(&a);
    REQUIRE(cached_place(dir, NULL, &a, &pa, &sb, &nb, &e) == SY_OK && pa.cached);
    sy_free(sb), scene_free(&a);
    d = opendir(dir);
    REQUIRE(d);
    void *entry = NULL;
    size_t size = 0;
    while ((de = readdir(d)) && !entry)
        if (strncmp(de->d_name, "plants-", 7) == 0) {
            snprintf(path, sizeof path, "%s/%s", dir, de->d_name);
            REQUIRE(sy_file_read(path, &entry, &size, &e) == SY_OK);
            if (size != SY_CACHE_HEADER + na + 8) sy_free(entry), entry = NULL; /* the other scene's */
        }
    closedir(d);
    REQUIRE(entry);
    ((unsigned char *)entry)[size / 2] ^= 0x21;
    REQUIRE(test_write(path, entry, size));
    ((unsigned char *)entry)[size / 2] ^= 0x21;
    REQUIRE(cached_place(dir, NULL, &a, &pa, &sb, &nb, &e) == SY_OK);
    CHECK(!pa.cached && nb == na && memcmp(sb, sa, na) == 0);
    void *again;
    size_t n;
    REQUIRE(sy_file_read(path, &again, &n, &e) == SY_OK);
    CHECK(n == size && memcmp(again, entry, size) == 0);
    sy_free(again), sy_free(entry), sy_free(sb), sy_free(sa);
    scene_free(&a);
    return 0;
}

TEST_MAIN(TEST(t_wind_and_species), TEST(t_write_loads_back), TEST(t_default_scene), TEST(t_set_and_files), TEST(t_errors_name_file_and_line), TEST(t_build),
          TEST(t_long_names), TEST(t_user_default_ini), TEST(t_comma_locale), TEST(t_turkish_locale), TEST(t_obstacle_blocks),
          TEST(t_obstacle_carries), TEST(t_obstacle_model), TEST(t_obstacle_errors), TEST(t_default_scene_unchanged),
          TEST(t_altitude_shares), TEST(t_altitude_share_errors), TEST(t_default_altitude_shares),
          TEST(t_placement_cached))
