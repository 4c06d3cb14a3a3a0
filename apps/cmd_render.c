#include "cli.h"

#include <stdio.h>

static int _fail(const sy_error *err)
{
    fprintf(stderr, "sylva: %s\n", err->msg);
    return err->status ? (int)err->status : 1;
}

int cmd_render(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "render", CLI_SCENE | CLI_BACKEND | CLI_SIZE | CLI_CAMERA | CLI_OUT | CLI_LOD,
                  &o, &err))
        return _fail(&err);
    const char *out = o.out ? o.out : "forest.png";
    /* Claim the output first, so an unwritable path fails before any work;
     * the picture only takes the name once it is complete. */
    sy_atomic_file af;
    if (sy_atomic_open(&af, out, &err)) {
        cli_free(&o);
        return _fail(&err);
    }
    cli_session s;
    if (cli_session_open(&o, 0, &s, &err)) {
        sy_atomic_abort(&af);
        cli_free(&o);
        return _fail(&err);
    }
    render_camera cam = cli_camera(&o, &s.scene);
    render_frame_desc frame = {.width = o.width, .height = o.height, .full_detail = o.full_lod};
    cli_sun(&cam, &frame);
    render_stats stats = {0};
    double t0 = sy_time_now();
    render_context_begin_frame(s.ctx);
    render_world_draw(s.world, &cam, &frame, &stats);
    sy_image img = {0};
    void *png = NULL;
    size_t png_size = 0;
    sy_status st = render_context_read(s.ctx, &img, &err);
    double t1 = sy_time_now();
    if (st == SY_OK) st = sy_image_encode_png(&img, &png, &png_size, &err);
    if (st == SY_OK && fwrite(png, 1, png_size, af.fp) != png_size)
        st = sy_fail(&err, SY_ERR_RUNTIME, "%s: write failed", out);
    if (st == SY_OK) st = sy_atomic_commit(&af, &err);
    else sy_atomic_abort(&af);
    sy_free(png);
    sy_image_free(&img);
    if (st == SY_OK)
        printf("wrote %s (%dx%d; camera %.1f,%.1f,%.1f,%.1f,%.1f; %zu terrain triangles; %.0f ms)\n", out,
               o.width, o.height, (double)cam.eye[0], (double)cam.eye[1], (double)cam.eye[2],
               (double)cam.yaw_deg, (double)cam.pitch_deg, stats.terrain_triangles, (t1 - t0) * 1000.0);
    cli_session_close(&s);
    cli_free(&o);
    return st ? _fail(&err) : 0;
}
