/* The explorer's camera logic, without a window. */
#include "../apps/cli.h"

#include "test.h"

static float bumpy(int i, int j) { return 40.0f * sinf((float)i * 0.3f) * cosf((float)j * 0.2f); }

static int t_camera_never_below_ground(void)
{
    static float h[65 * 65];
    for (int j = 0; j < 65; j++)
        for (int i = 0; i < 65; i++) h[j * 65 + i] = bumpy(i, j);
    terrain_heightfield hf;
    sy_error e = {0};
    REQUIRE(terrain_from_heights(65, 65, 640, 640, h, &hf, &e) == SY_OK);
    render_camera cam = {{320, 10, 320}, 45, -30, 0};
    explore_motion m = {20};
    sy_rng r;
    sy_rng_init(&r, 4, 4);
    for (int step = 0; step < 20000; step++) {
        render_input in = {0};
        in.forward = sy_rng_below(&r, 3) == 0;
        in.back = sy_rng_below(&r, 5) == 0;
        in.left = sy_rng_below(&r, 4) == 0;
        in.down = sy_rng_below(&r, 2) == 0; /* pressing down often */
        in.fast = sy_rng_below(&r, 3) == 0;
        in.looking = 1;
        in.look_dx = sy_rng_range(&r, -30, 30);
        in.look_dy = sy_rng_range(&r, -20, 25);
        in.scroll = sy_rng_below(&r, 50) == 0 ? 1.0 : 0.0;
        explore_camera_step(&cam, &in, 1.0f / 60.0f, &m, &hf);
        CHECK(cam.eye[1] >= terrain_height(&hf, cam.eye[0], cam.eye[2]) + EXPLORE_EYE_HEIGHT_M - 1e-3f);
        CHECK(cam.pitch_deg >= -89.0f && cam.pitch_deg <= 89.0f);
        CHECK(cam.yaw_deg >= 0.0f && cam.yaw_deg < 360.0f);
    }
    /* W moves along the view: yaw 90 looks east, +x. */
    render_camera east = {{100, 200, 100}, 90, 0, 0};
    render_input fwd = {.forward = 1};
    explore_motion m2 = {10};
    explore_camera_step(&east, &fwd, 1.0f, &m2, &hf);
    CHECK_NEAR(east.eye[0], 110, 1e-3);
    CHECK_NEAR(east.eye[2], 100, 1e-3);
    terrain_free(&hf);
    return 0;
}

TEST_MAIN(TEST(t_camera_never_below_ground))
