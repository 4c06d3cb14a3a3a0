#include "core/core.h"

int sy_box_in_planes(const float planes[6][4], const float lo[3], const float hi[3])
{
    for (int p = 0; p < 6; p++) {
        const float *pl = planes[p];
        /* The box corner farthest along the plane's normal. */
        float x = pl[0] >= 0 ? hi[0] : lo[0], y = pl[1] >= 0 ? hi[1] : lo[1], z = pl[2] >= 0 ? hi[2] : lo[2];
        if (pl[0] * x + pl[1] * y + pl[2] * z + pl[3] < 0) return 0;
    }
    return 1;
}

int sy_box_inside_planes(const float planes[6][4], const float lo[3], const float hi[3])
{
    for (int p = 0; p < 6; p++) {
        const float *pl = planes[p];
        /* The box corner nearest against the plane's normal. */
        float x = pl[0] >= 0 ? lo[0] : hi[0], y = pl[1] >= 0 ? lo[1] : hi[1], z = pl[2] >= 0 ? lo[2] : hi[2];
        if (pl[0] * x + pl[1] * y + pl[2] * z + pl[3] < 0) return 0;
    }
    return 1;
}
