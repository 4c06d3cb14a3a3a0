/* The mean absolute difference of two pictures of one size, per channel,
 * in 1/255: "MAD". Exits 1 when it is over LIMIT, 2 on bad input.
 * Usage: pngdiff A.png B.png LIMIT */
#include "core/core.h"

#include <stdlib.h>

int main(int argc, char **argv)
{
    sy_error e = {0};
    sy_image a = {0}, b = {0};
    if (argc != 4 || sy_image_load(argv[1], 3, &a, &e) || sy_image_load(argv[2], 3, &b, &e)) {
        fprintf(stderr, "pngdiff: %s\n", argc != 4 ? "usage: pngdiff A.png B.png LIMIT" : e.msg);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "pngdiff: %dx%d against %dx%d\n", a.width, a.height, b.width, b.height);
        return 2;
    }
    size_t n = (size_t)a.width * (size_t)a.height * 3;
    const unsigned char *p = a.pixels, *q = b.pixels;
    double sum = 0;
    for (size_t k = 0; k < n; k++) sum += abs((int)p[k] - (int)q[k]);
    double mad = sum / (double)n, limit = atof(argv[3]);
    printf("%.3f\n", mad);
    sy_image_free(&a);
    sy_image_free(&b);
    return mad <= limit ? 0 : 1;
}
