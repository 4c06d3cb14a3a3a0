/* The mean absolute difference of two pictures of one size, per channel,
 * in 1/255: "MAD", over the whole picture or over the box X,Y,W,H (pixels
 * from the top-left). Exits 1 when it is over LIMIT, 2 on bad input.
 * Usage: pngdiff A.png B.png LIMIT [X,Y,W,H] */
#include "core/core.h"

#include <stdlib.h>

int main(int argc, char **argv)
{
    sy_error e = {0};
    sy_image a = {0}, b = {0};
    int x0 = 0, y0 = 0, w = 0, h = 0;
    if ((argc != 4 && argc != 5) || (argc == 5 && (sscanf(argv[4], "%d,%d,%d,%d", &x0, &y0, &w, &h) != 4 ||
                                                  x0 < 0 || y0 < 0 || w < 1 || h < 1))) {
        fprintf(stderr, "pngdiff: usage: pngdiff A.png B.png LIMIT [X,Y,W,H]\n");
        return 2;
    }
    if (sy_image_load(argv[1], 3, &a, &e) || sy_image_load(argv[2], 3, &b, &e)) {
        fprintf(stderr, "pngdiff: %s\n", e.msg);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "pngdiff: %dx%d against %dx%d\n", a.width, a.height, b.width, b.height);
        return 2;
    }
    if (argc == 4) w = a.width, h = a.height;
    if (x0 + w > a.width || y0 + h > a.height) {
        fprintf(stderr, "pngdiff: box %s lies outside %dx%d\n", argv[4], a.width, a.height);
        return 2;
    }
    const unsigned char *p = a.pixels, *q = b.pixels;
    double sum = 0;
    for (int y = y0; y < y0 + h; y++)
        for (size_t k = 3 * ((size_t)y * (size_t)a.width + (size_t)x0); k < 3 * ((size_t)y * (size_t)a.width + (size_t)(x0 + w)); k++)
            sum += abs((int)p[k] - (int)q[k]);
    double mad = sum / (3.0 * w * h), limit = atof(argv[3]);
    printf("%.3f\n", mad);
    sy_image_free(&a);
    sy_image_free(&b);
    return mad <= limit ? 0 : 1;
}
