/* The explorer's fly camera: plain logic, tested without a window. */
#include "cli.h"

#include <math.h>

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
