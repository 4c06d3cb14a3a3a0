#include "cli.h"

#include <math.h>
#include <stdio.h>

#define _DEG 0.017453292519943f

void explore_camera_step(render_camera *cam, const render_input *in, float dt, explore_motion *m,
                         const terrain_heightfield *hf)
{
    if (in->scroll != 0.0) m->speed_mps *= powf(1.25f, (float)in->scroll);
    m->speed_mps = fminf(fmaxf(m->speed_mps, 0.5f), 2000.0f);
    if (in->looking) {
        cam->yaw_deg += (float)in->look_dx * 0.15f;
        cam->pitch_deg -= (float)in->look_dy * 0.15f;
    }
    cam->yaw_deg = fmodf(cam->yaw_deg, 360.0f);
    if (cam->yaw_deg < 0) cam->yaw_deg += 360.0f;
    cam->pitch_deg = fminf(fmaxf(cam->pitch_deg, -89.0f), 89.0f);
    float yaw = cam->yaw_deg * _DEG, pitch = cam->pitch_deg * _DEG;
    float fwd[3] = {sinf(yaw) * cosf(pitch), sinf(pitch), -cosf(yaw) * cosf(pitch)};
    float right[3] = {cosf(yaw), 0.0f, sinf(yaw)};
    float v = m->speed_mps * (in->fast ? 5.0f : 1.0f) * dt;
    float f = (float)(in->forward - in->back), r = (float)(in->right - in->left), u = (float)(in->up - in->down);
    for (int k = 0; k < 3; k++) cam->eye[k] += v * (f * fwd[k] + r * right[k]);
    cam->eye[1] += v * u;
    /* Never below the ground, wherever the camera flies. */
    float ground = terrain_height(hf, cam->eye[0], cam->eye[2]) + EXPLORE_EYE_HEIGHT_M;
    if (!(cam->eye[1] >= ground)) cam->eye[1] = ground;
}

int cmd_explore(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "explore", CLI_SCENE | CLI_SIZE | CLI_CAMERA | CLI_FRAMES | CLI_SCREENSHOT,
                  &o, &err)) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        return (int)err.status;
    }
    cli_session s;
    if (cli_session_open(&o, 1, &s, &err)) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        cli_free(&o);
        return (int)err.status;
    }
    render_camera cam = cli_camera(&o, &s.scene);
    explore_motion motion = {20.0f};
    render_frame_desc frame = {0};
    cli_sun(&cam, &frame);
    double last = sy_time_now(), title_t = last;
    long frames = 0, title_frames = 0;
    sy_status st = SY_OK;
    for (;;) {
        render_input in;
        render_window_poll(s.ctx, &in);
        if (in.quit) break;
        double now = sy_time_now();
        float dt = (float)fmin(now - last, 0.25);
        last = now;
        if (in.toggle_wireframe & 1) frame.wireframe = !frame.wireframe;
        explore_camera_step(&cam, &in, dt, &motion, &s.scene.terrain);
        render_context_size(s.ctx, &frame.width, &frame.height);
        if (frame.width < 1 || frame.height < 1) continue; /* minimised */
        render_stats stats;
        render_context_begin_frame(s.ctx);
        render_world_draw(s.world, &cam, &frame, &stats);
        frames++;
        title_frames++;
        int last_frame = o.frames && frames >= o.frames;
        if (last_frame && o.screenshot) {
            sy_image img;
            st = render_context_read(s.ctx, &img, &err);
            if (st == SY_OK) st = sy_image_write_png(o.screenshot, &img, &err);
            sy_image_free(&img);
        }
        render_window_swap(s.ctx);
        if (now - title_t > 0.5) {
            char title[256];
            snprintf(title, sizeof title, "sylva - %.0f fps - %zu terrain triangles - %.0f,%.0f,%.0f - speed %.0f m/s",
                     (double)title_frames / (now - title_t), stats.terrain_triangles, (double)cam.eye[0],
                     (double)cam.eye[1], (double)cam.eye[2], (double)motion.speed_mps);
            render_window_set_title(s.ctx, title);
            title_t = now;
            title_frames = 0;
        }
        if (last_frame) break;
    }
    cli_session_close(&s);
    cli_free(&o);
    if (st) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        return (int)st;
    }
    return 0;
}
