/* An image as a model's texture arrives: the first byte picks the name it
 * comes under (.png, .jpg, .tga, .bmp, or no extension as for an image
 * embedded in a model, known by its signature), the rest is the file. The
 * header is read alone first, as callers do to refuse sizes, then the
 * image is decoded to 4 channels, as textures are, and to its own. */
#include "fuzz.h"

#include <stdlib.h>

static const char *const _names[] = {"texture.png", "texture.jpg", "texture.tga", "texture.bmp", "*0"};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1) return 0;
    const char *name = _names[data[0] % (sizeof _names / sizeof _names[0])];
    data++, size--;
    sy_image info, img;
    sy_error err = {0};
    sy_status st = sy_image_info_memory(data, size, name, &info, &err);
    fuzz_check_error(st, &err);
    if (st) return 0;
    for (int want = 0; want <= 4; want += 4) {
        sy_error e = {0};
        sy_status s = sy_image_load_memory(data, size, name, want, &img, &e);
        fuzz_check_error(s, &e);
        if (s) continue;
        /* What the header said is what was decoded. */
        if (img.width != info.width || img.height != info.height || !img.pixels) abort();
        if (want && img.channels != want) abort();
        sy_image_free(&img);
    }
    return 0;
}
