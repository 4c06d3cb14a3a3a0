/* Writes the heightmaps that the command-line tests feed to sylva: good ones
 * of each format and broken ones of every kind. Usage: make_inputs DIR */
#include "core/core.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void put(const char *dir, const char *name, const void *data, size_t n)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "wb");
    if (!f || fwrite(data, 1, n, f) != n) {
        perror(p);
        exit(1);
    }
    fclose(f);
}

static void put_png(const char *dir, const char *name, const sy_image *img)
{
    char p[1024];
    sy_error e = {0};
    snprintf(p, sizeof p, "%s/%s", dir, name);
    if (sy_image_write_png(p, img, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        exit(1);
    }
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_inputs DIR\n");
        return 2;
    }
    const char *dir = argv[1];
    sy_error e = {0};
    sy_image img;
    /* A 16-bit DEM: a massif with a valley. */
    if (sy_image_alloc(&img, 257, 193, 1, 16, &e)) return 1;
    uint16_t *px = img.pixels;
    for (int j = 0; j < 193; j++)
        for (int i = 0; i < 257; i++) {
            double x = i / 256.0, z = j / 192.0;
            double h = exp(-((x - 0.55) * (x - 0.55) + (z - 0.45) * (z - 0.45)) * 9.0) * 0.8 +
                       0.15 * sin(x * 17.0) * cos(z * 13.0) + 0.2 - 0.15 * exp(-(z - 0.8) * (z - 0.8) * 40.0);
            h = h < 0 ? 0 : (h > 1 ? 1 : h);
            px[j * 257 + i] = (uint16_t)(h * 65535.0);
        }
    put_png(dir, "dem16.png", &img);
    char p[1024];
    snprintf(p, sizeof p, "%s/dem16.png", dir);
    void *png;
    size_t n;
    if (sy_file_read(p, &png, &n, &e)) return 1;
    put(dir, "truncated.png", png, n / 2);
    put(dir, "zero.png", png, 0);
    unsigned char *c = png;
    for (size_t k = 40; k < n; k += 17) c[k] ^= 0xa5;
    put(dir, "corrupt.png", png, n);
    sy_free(png);
    /* The same DEM as raw 16-bit and PGM. */
    size_t count = 257 * 193;
    unsigned char *raw = malloc(2 * count + 64);
    for (size_t k = 0; k < count; k++) raw[2 * k] = (unsigned char)px[k], raw[2 * k + 1] = (unsigned char)(px[k] >> 8);
    put(dir, "dem.r16", raw, 2 * count);
    size_t head = (size_t)sprintf((char *)raw, "P5\n257 193\n65535\n");
    for (size_t k = 0; k < count; k++) raw[head + 2 * k] = (unsigned char)(px[k] >> 8), raw[head + 2 * k + 1] = (unsigned char)px[k];
    put(dir, "dem.pgm", raw, head + 2 * count);
    put(dir, "truncated.pgm", raw, head + count);
    free(raw);
    sy_image_free(&img);

    if (sy_image_alloc(&img, 1, 1, 1, 8, &e)) return 1;
    put_png(dir, "one.png", &img);
    sy_image_free(&img);
    if (sy_image_alloc(&img, 16385, 2, 1, 8, &e)) return 1;
    put_png(dir, "wide.png", &img);
    sy_image_free(&img);

    const char *asc = "ncols 5\nnrows 4\nxllcorner 300000\nyllcorner 5000000\ncellsize 25\nNODATA_value -9999\n"
                      "510 520 530 525 515\n500 540 560 -9999 520\n495 530 550 540 510\n490 500 505 500 495\n";
    put(dir, "good.asc", asc, strlen(asc));
    const char *nohead = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3\n4 5 6\n";
    put(dir, "nohead.asc", nohead, strlen(nohead));
    const char *shortrow = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3\n4 5\n";
    put(dir, "shortrow.asc", shortrow, strlen(shortrow));
    const char *text = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3\n4 five 6\n";
    put(dir, "text.asc", text, strlen(text));
    static unsigned char r16[2 * 1000];
    put(dir, "mismatch.r16", r16, sizeof r16);
    const char *badini = "[terrain]\nseed = 4\nheight_max_m = lots\n";
    put(dir, "bad.ini", badini, strlen(badini));
    const char *goodini = "[terrain]\nsource = dem16.png\nheight_max_m = 1500\nsize_x_m = 20000\n";
    put(dir, "dem.ini", goodini, strlen(goodini));
    return 0;
}
