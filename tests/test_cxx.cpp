// The installed headers from C++: <sylva/sylva.h> as a C++ program includes
// it (built with -std=c++11 -pedantic -Werror), a little of every module
// used through libsylva.so, and the library's version against the headers'.
#include <sylva/sylva.h>

#include <cstdio>
#include <cstring>

#include "test.h"

static int t_version()
{
    CHECK_MSG(std::strcmp(sylva_version(), SYLVA_VERSION_STRING) == 0, "library %s, headers %s", sylva_version(),
              SYLVA_VERSION_STRING);
    char parts[64];
    std::snprintf(parts, sizeof parts, "%d.%d.%d", SYLVA_VERSION_MAJOR, SYLVA_VERSION_MINOR, SYLVA_VERSION_PATCH);
    CHECK_MSG(std::strcmp(parts, SYLVA_VERSION_STRING) == 0, "%s against %s", parts, SYLVA_VERSION_STRING);
    return 0;
}

static int t_core()
{
    sy_error e = {};
    CHECK(sy_fail(&e, SY_ERR_INPUT, "value %d out of range", 7) == SY_ERR_INPUT);
    CHECK(e.status == SY_ERR_INPUT && std::strcmp(e.msg, "value 7 out of range") == 0);

    sy_rng a, b;
    sy_rng_init(&a, 42, 3);
    sy_rng_init(&b, 42, 3);
    for (int k = 0; k < 8; k++) CHECK(sy_rng_u32(&a) == sy_rng_u32(&b));
    float f = sy_rng_float(&a);
    CHECK(f >= 0.0f && f < 1.0f);

    // An image through the stb compiled into the library: encoded, decoded.
    sy_image img = {};
    sy_error ie = {};
    REQUIRE(sy_image_alloc(&img, 5, 3, 4, 8, &ie) == SY_OK);
    unsigned char *px = static_cast<unsigned char *>(img.pixels);
    for (int k = 0; k < 5 * 3 * 4; k++) px[k] = static_cast<unsigned char>(k * 13);
    void *png = NULL;
    size_t png_size = 0;
    CHECK(sy_image_encode_png(&img, &png, &png_size, &ie) == SY_OK);
    sy_image back = {};
    CHECK(png && sy_image_load_memory(png, png_size, "x.png", 0, &back, &ie) == SY_OK);
    CHECK_MSG(back.width == 5 && back.height == 3 && back.channels == 4 && back.bits == 8, "%dx%d, %d channels, %d bits",
              back.width, back.height, back.channels, back.bits);
    CHECK(back.pixels && std::memcmp(back.pixels, img.pixels, 5 * 3 * 4) == 0);
    sy_free(png);
    sy_image_free(&back);
    sy_image_free(&img);
    return 0;
}

static int t_terrain()
{
    // A 3x3 grid over 10 x 10 m, rising 1 m a column eastward.
    const float h[9] = {0, 1, 2, 0, 1, 2, 0, 1, 2};
    terrain_heightfield hf = {};
    sy_error e = {};
    REQUIRE(terrain_from_heights(3, 3, 10.0f, 10.0f, h, &hf, &e) == SY_OK);
    CHECK(hf.width == 3 && hf.height == 3);
    CHECK_NEAR(hf.h_min, 0.0f, 0.0f);
    CHECK_NEAR(hf.h_max, 2.0f, 0.0f);
    CHECK_NEAR(terrain_height(&hf, 5.0f, 5.0f), 1.0f, 1e-5);
    CHECK_NEAR(terrain_height(&hf, 7.5f, 2.0f), 1.5f, 1e-5);
    float n[3];
    terrain_normal(&hf, 5.0f, 5.0f, n);
    CHECK_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0f, 1e-4);
    CHECK(n[0] < 0.0f && n[1] > 0.0f); // faces west, downhill
    terrain_desc d = terrain_desc_defaults(NULL);
    CHECK(d.source && std::strcmp(d.source, "procedural") == 0);
    terrain_free(&hf);
    return 0;
}

static int t_wind()
{
    wind_gust_desc desc = {};
    desc.seed = 7;
    wind_gust g;
    sy_error e = {};
    REQUIRE(wind_gust_init(&g, &desc, &e) == SY_OK);
    for (int k = 0; k < 600; k++) {
        wind_gust_step(&g);
        CHECK(g.speed >= g.desc.speed_min - 1e-4f && g.speed <= g.desc.speed_max + 1e-4f);
    }
    CHECK(g.tick == 600);
    float v[2];
    wind_bearing_vector(90.0f, v); // toward the east: +x
    CHECK_NEAR(v[0], 1.0f, 1e-5);
    CHECK_NEAR(v[1], 0.0f, 1e-5);
    CHECK(std::strcmp(wind_phase_name(WIND_CALM), "") != 0);
    wind_pendulum_params p = wind_pendulum_params_defaults(NULL);
    CHECK(p.length > 0.0f && p.damping > 0.0f && p.damping <= 1.0f);
    return 0;
}

static int t_vegetation()
{
    const char *const *names = veg_builtin_names();
    int n = 0, pine = 0;
    for (; names[n]; n++) pine += std::strcmp(names[n], "builtin:pine") == 0;
    CHECK(n >= 1 && pine == 1);
    veg_rules r = veg_rules_defaults(NULL, VEG_TREE);
    CHECK(r.density_per_ha > 0.0f && r.min_spacing_m > 0.0f);
    veg_species_desc sd = {};
    sd.name = "pine";
    sd.model = "builtin:pine";
    veg_species *sp = NULL;
    sy_error e = {};
    REQUIRE(veg_species_create(&sd, &sp, &e) == SY_OK);
    CHECK(sp->kind == VEG_TREE && sp->variant_count >= 1 && sp->height > 1.0f);
    CHECK(veg_mesh_triangles(&sp->lod[0][0]) > veg_mesh_triangles(&sp->lod[0][1]));
    veg_species_destroy(sp);
    return 0;
}

static int t_scene()
{
    CHECK(std::strlen(scene_default_ini) > 0);
    scene_config *cfg = NULL;
    sy_error e = {};
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    CHECK(scene_config_species_count(cfg) >= 1);
    CHECK(scene_config_set(cfg, "terrain.size_x_m=512", "--set", &e) == SY_OK);
    const terrain_desc td = scene_config_terrain(cfg);
    CHECK(td.size_x_m == 512.0f);
    sy_error bad = {};
    CHECK(scene_config_set(cfg, "no_such_section.key=1", "--set", &bad) == SY_ERR_INPUT);
    scene_config_destroy(cfg);
    return 0;
}

static int t_render()
{
    CHECK(std::strcmp(render_backend_name(RENDER_BACKEND_EGL), "egl") == 0);
    CHECK(std::strcmp(render_backend_name(RENDER_BACKEND_OSMESA), "osmesa") == 0);
    // Bad sizes are refused before any backend is touched.
    render_context_desc cd = {};
    cd.width = -3;
    render_context *ctx = NULL;
    sy_error e = {};
    CHECK(render_context_create(&cd, &ctx, &e) == SY_ERR_INPUT && ctx == NULL);
    render_camera cam = {};
    cam.fov_y_deg = 50.0f;
    CHECK(cam.fov_y_deg == 50.0f);
    return 0;
}

TEST_MAIN(TEST(t_version), TEST(t_core), TEST(t_terrain), TEST(t_wind), TEST(t_vegetation), TEST(t_scene),
          TEST(t_render))
