/* Prints a PNG's size and the mean colour of its top and bottom tenth:
 * "W H top_r top_g top_b bottom_r bottom_g bottom_b". Usage: pnginfo F.png */
#include "core/core.h"

int main(int argc, char **argv)
{
    sy_error e = {0};
    sy_image img;
    if (argc != 2 || sy_image_load(argv[1], 3, &img, &e)) {
        fprintf(stderr, "pnginfo: %s\n", e.msg);
        return 1;
    }
    double m[2][3] = {{0}};
    int band = img.height / 10 > 0 ? img.height / 10 : 1;
    const unsigned char *p = img.pixels;
    for (int b = 0; b < 2; b++)
        for (int y = 0; y < band; y++)
            for (int x = 0; x < img.width; x++)
                for (int c = 0; c < 3; c++) {
                    int row = b == 0 ? y : img.height - 1 - y;
                    m[b][c] += p[3 * ((size_t)row * (size_t)img.width + (size_t)x) + (size_t)c];
                }
    double n = (double)band * img.width;
    printf("%d %d %.0f %.0f %.0f %.0f %.0f %.0f\n", img.width, img.height, m[0][0] / n, m[0][1] / n, m[0][2] / n,
           m[1][0] / n, m[1][1] / n, m[1][2] / n);
    sy_image_free(&img);
    return 0;
}
