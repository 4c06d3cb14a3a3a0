/* What the fuzz targets share. Each target defines LLVMFuzzerTestOneInput;
 * built with clang's libFuzzer it is a fuzzer, built with any compiler
 * against replay.c it runs the files of its corpus once each (CTest's
 * fuzz_* tests, under the sanitizer build in CI). */
#ifndef SYLVA_FUZZ_H
#define SYLVA_FUZZ_H

#include "core/core.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Writes `size` bytes to `name` in this process's own scratch folder
 * (removed at exit) and returns its path, valid until the next call with
 * the same name; NULL when it cannot be written. */
const char *fuzz_file(const char *name, const void *data, size_t size);

/* The input up to the first line "#--side" (the main file) and what
 * follows it (a file beside it: an OBJ's MTL, a glTF's buffer); without
 * the line, all of it is the main file and the side is empty. */
void fuzz_split(const uint8_t *data, size_t size, size_t *main_size, const uint8_t **side, size_t *side_size);

/* A failed call must say what failed on one line, as an input error or a
 * runtime one (out of memory): anything else aborts, which the fuzzer
 * reports as a finding. */
void fuzz_check_error(sy_status st, const sy_error *err);

/* Set by the replay: fuzz_check_error also prints each outcome. */
extern int fuzz_verbose;

#endif
