/* core: the ground every sylva module stands on.
 *
 * What it does: status codes with one-line messages, a log callback that
 * tests can capture, a seeded PCG32 random generator whose streams can be
 * split per tile, allocation hooks, image (PNG, JPEG, TGA, BMP) and whole-file
 * IO with atomic writes (temporary file + rename, so a failure never leaves
 * a partial file), numbers in text the same in every locale, a monotonic
 * clock and a small parallel-for.
 * What it does not: anything about terrain, plants, wind or drawing.
 * Depends on: libc, pthreads, stb_image / stb_image_write.
 *
 * Threads: every function may run on any thread for objects that thread
 * owns. The log callback and level and the allocation hooks are settings of
 * the process: set them before other threads use sylva; the log callback is
 * then called from whichever thread logs, so it must be thread-safe.
 */
#ifndef SYLVA_CORE_H
#define SYLVA_CORE_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* ---- status and errors ------------------------------------------------ */

/* The numeric values are the program's exit statuses. */
typedef enum sy_status {
    SY_OK = 0,
    SY_ERR_RUNTIME = 1, /* the machine failed us: GL, memory, a disk write */
    SY_ERR_INPUT = 2    /* the user's input is wrong: a file, flag or value */
} sy_status;

typedef struct sy_error {
    sy_status status;
    char msg[512]; /* one line, no trailing newline; names what and where */
    char key[128]; /* the setting the failure is about, as a scene file
                    * names it ("terrain.size_x_m", "species.pine.scale_max"),
                    * or "" */
} sy_error;

/* Records a failure in err (which may be NULL) and returns st. The first
 * failure wins: a later call does not overwrite an earlier message. */
sy_status sy_fail(sy_error *err, sy_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* The same for a failure about one setting, `name` in `section`: err->key
 * is set to "section.name" and the message is that key followed by the
 * formatted rest. */
sy_status sy_fail_key(sy_error *err, sy_status st, const char *section, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
sy_status sy_failv(sy_error *err, sy_status st, const char *fmt, va_list ap);
void sy_error_clear(sy_error *err);

/* ---- logging ----------------------------------------------------------- */

typedef enum sy_log_level {
    SY_LOG_DEBUG = 0,
    SY_LOG_INFO = 1,
    SY_LOG_WARN = 2,
    SY_LOG_ERROR = 3
} sy_log_level;

typedef void (*sy_log_fn)(sy_log_level level, const char *msg, void *user);

/* fn == NULL restores the default sink: "sylva: " lines, debug and info
 * on stdout, warnings and errors on stderr. */
void sy_log_set_callback(sy_log_fn fn, void *user);
/* Messages below this level are dropped; default SY_LOG_INFO. */
void sy_log_set_level(sy_log_level min_level);
void sy_log(sy_log_level level, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* ---- random numbers (PCG32) --------------------------------------------- */

typedef struct sy_rng {
    uint64_t state;
    uint64_t inc;
} sy_rng;

/* Different streams of one seed are independent sequences: split work per
 * tile by passing the tile index as the stream, and the result is the same
 * whatever the thread count or tile order. */
void sy_rng_init(sy_rng *rng, uint64_t seed, uint64_t stream);
uint32_t sy_rng_u32(sy_rng *rng);
/* Uniform in [0, 1). */
float sy_rng_float(sy_rng *rng);
double sy_rng_double(sy_rng *rng);
/* Uniform in [lo, hi). */
float sy_rng_range(sy_rng *rng, float lo, float hi);
/* Uniform integer in [0, n), unbiased; n > 0. */
uint32_t sy_rng_below(sy_rng *rng, uint32_t n);
/* A well-mixed 64-bit hash (splitmix64 finaliser), for deriving seeds. */
uint64_t sy_hash64(uint64_t x);
/* FNV-1a over bytes, continuing from `h` (start with SY_FNV_START): the
 * checksum of files sylva writes. */
#define SY_FNV_START 1469598103934665603ull
uint64_t sy_fnv1a64(uint64_t h, const void *data, size_t n);
/* A hash of bytes, continuing from `h`, about ten times faster than
 * FNV-1a on large data (four 64-bit lanes): cache keys and checksums. */
uint64_t sy_hash_bytes(uint64_t h, const void *data, size_t n);

/* ---- allocation hooks --------------------------------------------------- */

typedef struct sy_allocator {
    void *(*alloc)(size_t size, void *user);
    void *(*realloc)(void *ptr, size_t size, void *user);
    void (*free)(void *ptr, void *user);
    void *user;
} sy_allocator;

/* NULL restores libc. Set it before creating any object. */
void sy_set_allocator(const sy_allocator *a);
void *sy_malloc(size_t size);
/* Zeroed; NULL when n * size overflows. */
void *sy_calloc(size_t n, size_t size);
void *sy_realloc(void *ptr, size_t size);
void sy_free(void *ptr);
/* n * size without overflow: returns 0 and leaves *out alone on overflow. */
int sy_size_mul(size_t n, size_t size, size_t *out);
/* A growing array: makes *p hold at least `need` elements of `elem` bytes,
 * doubling its capacity *cap. Returns 0, leaving *p and *cap as they were,
 * when memory runs out or the size overflows. */
int sy_grow(void **p, size_t *cap, size_t need, size_t elem);
char *sy_strdup(const char *s);

/* ---- images ------------------------------------------------------------- */

typedef struct sy_image {
    int width;
    int height;
    int channels; /* 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA */
    int bits;     /* 8 or 16 bits per channel */
    void *pixels; /* rows top to bottom, no padding; sy_free'd */
} sy_image;

/* Loads a PNG, JPEG, TGA or BMP image: the format the name's extension says
 * (.png, .jpg/.jpeg, .tga, .bmp), or for a name without one (an image
 * embedded in a model) a PNG, JPEG or BMP known by its signature. Data of
 * another format than the name says, cut short, or failing a PNG CRC is an
 * input error, found before anything is decoded. want_channels 0 keeps the
 * file's; 16-bit files stay 16-bit, 8-bit files stay 8-bit. */
sy_status sy_image_load(const char *path, int want_channels, sy_image *out, sy_error *err);
sy_status sy_image_load_memory(const void *data, size_t size, const char *name,
                               int want_channels, sy_image *out, sy_error *err);
/* The same checks without decoding: fills width, height, channels and
 * bits from the header (pixels stays NULL), so a caller can refuse sizes
 * before paying for them. */
sy_status sy_image_info_memory(const void *data, size_t size, const char *name, sy_image *out,
                               sy_error *err);
/* PNG bytes of an image (8-bit with 1-4 channels, or 16-bit grey), sy_free'd. */
sy_status sy_image_encode_png(const sy_image *img, void **out, size_t *out_size, sy_error *err);
/* Writes a PNG atomically. */
sy_status sy_image_write_png(const char *path, const sy_image *img, sy_error *err);
sy_status sy_image_alloc(sy_image *img, int width, int height, int channels, int bits,
                         sy_error *err);
void sy_image_free(sy_image *img);
/* Into an 8-bit image of 3 or 4 channels (alpha left as it is): a box
 * from (x0, y0) to (x1, y1) in pixels blended over it by alpha, and a line
 * of text (stb's easy font, 12 px a line at scale 1, at most 511 bytes)
 * with its top left at (x, y); sy_text_width says how wide a text comes. */
void sy_image_fill(sy_image *img, float x0, float y0, float x1, float y1, const unsigned char rgb[3], float alpha);
void sy_image_text(sy_image *img, float x, float y, float scale, const char *text, const unsigned char rgb[3]);
float sy_text_width(const char *text, float scale);

/* ---- files -------------------------------------------------------------- */

/* Reads a whole file; *data is sy_free'd and NUL-terminated past *size. */
sy_status sy_file_read(const char *path, void **data, size_t *size, sy_error *err);
sy_status sy_file_write_atomic(const char *path, const void *data, size_t size, sy_error *err);

/* A file written under a temporary name beside its target and renamed into
 * place by commit; abort (or a failed commit) removes the temporary. */
typedef struct sy_atomic_file {
    FILE *fp;
    char *path;
    char *tmp_path;
} sy_atomic_file;

sy_status sy_atomic_open(sy_atomic_file *af, const char *path, sy_error *err);
sy_status sy_atomic_commit(sy_atomic_file *af, sy_error *err);
void sy_atomic_abort(sy_atomic_file *af);
/* Removes every temporary still open in the process, leaving the atomic
 * files themselves to be freed by nobody: for a program's handler of
 * SIGINT or SIGTERM just before it exits (async-signal-safe). */
void sy_atomic_remove_temporaries(void);

/* ---- a cache on disk ---------------------------------------------------- */

/* What slow steps made, kept in `dir` between runs: one file per entry,
 * KIND-KEY.bin, where `key` hashes every input the data follows from (the
 * code that made it included), so an entry is only taken for the same
 * inputs. sy_cache_read returns 1 with the entry's `size` bytes in *data
 * (sy_free'd); 0 when there is none, or when the file is damaged, cut
 * short or of another size, which is said in one line (the caller makes
 * the data again). sy_cache_write keeps an entry atomically; a failure
 * costs a warning line, never the caller's work. A NULL or empty `dir` is
 * no cache. The payload starts SY_CACHE_HEADER bytes into the file and is
 * followed by sy_hash_bytes(SY_FNV_START, ...) of all that comes before. */
#define SY_CACHE_HEADER 32u
int sy_cache_read(const char *dir, const char *kind, uint64_t key, size_t size, void **data);
/* The same for an entry of any size, which goes to *size. */
int sy_cache_read_any(const char *dir, const char *kind, uint64_t key, void **data, size_t *size);
/* An entry of n floats, each in 0..1, into out (a sound entry with a value
 * outside is said and not taken, as a damaged one): 1 when taken. */
int sy_cache_read_unit(const char *dir, const char *kind, uint64_t key, size_t n, float *out);
void sy_cache_write(const char *dir, const char *kind, uint64_t key, const void *data, size_t size);
/* The folder is kept under a size: after each write the entries used
 * longest ago (a read counts as a use) are removed until the rest fit in
 * `max_bytes`; the entry just written always stays, and files that are
 * not entries are never touched. 0: no limit. Process-wide; set it before
 * other threads write. The default is SY_CACHE_LIMIT_DEFAULT. */
#define SY_CACHE_LIMIT_DEFAULT ((uint64_t)1024 << 20)
void sy_cache_set_limit(uint64_t max_bytes);
/* The trim on its own, keeping the newest entry: how many it removed. */
size_t sy_cache_trim(const char *dir, uint64_t max_bytes);

/* Last path component's extension, lower-cased into buf ("" when none). */
const char *sy_path_ext(const char *path, char *buf, size_t bufsize);
/* Directory part of path joined with rel (rel returned as is when absolute). */
char *sy_path_join_dir(const char *path_in_dir, const char *rel);
/* dir/name; name alone when dir is "." or empty. */
char *sy_path_join(const char *dir, const char *name);
/* Makes a directory and any missing parents (mode 0755); SY_OK when it
 * exists already. */
sy_status sy_make_dirs(const char *path, sy_error *err);

/* ---- text whatever the locale ------------------------------------------- */

/* A game that links sylva may set a locale (setlocale, or uselocale on a
 * thread) whose decimal separator is a comma, yet scene files, .asc grids,
 * CSV files and the messages that name allowed values all write 0.5. These
 * read and write numbers as the "C" locale does, whatever locale is set:
 * '.' for the decimal point, no digit grouping. Each call switches its own
 * thread, and only for its own length, to one "C" locale made once
 * (newlocale/uselocale, never setlocale), so they are thread-safe and leave
 * the program's and every thread's locale as they were; errno is what the
 * wrapped libc call left. Otherwise they behave as strtod, vsnprintf and
 * vfprintf. sy_fail's and sy_log's messages are formatted through them. */
double sy_strtod(const char *s, char **end);
int sy_snprintf(char *buf, size_t size, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
int sy_vsnprintf(char *buf, size_t size, const char *fmt, va_list ap);
int sy_fprintf(FILE *fp, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* ASCII letters and digits, and ASCII lower case, in every locale (in a
 * Turkish one tolower('I') is a dotless i; an 8-bit one takes 'ç' for a
 * letter): for names and keywords that files spell in ASCII. */
int sy_ascii_isalnum(int c);
int sy_ascii_tolower(int c);

/* ---- culling -------------------------------------------------------------- */

/* Whether an axis-aligned box reaches the inside of six planes (inside where
 * a x + b y + c z + d >= 0): 0 when it lies wholly outside any one. */
int sy_box_in_planes(const float planes[6][4], const float lo[3], const float hi[3]);
/* Whether the box lies whole on the inner side of every plane. */
int sy_box_inside_planes(const float planes[6][4], const float lo[3], const float hi[3]);

/* ---- time and threads ---------------------------------------------------- */

double sy_time_now(void); /* monotonic seconds */
/* Seconds of CPU this process has used, on all its threads (a software
 * rasteriser's included). On a shared or virtual machine, whose wall clock
 * also counts the time other guests held the cores, it is the steadier
 * measure of what a piece of work costs. */
double sy_cpu_time_now(void);
/* Seconds of CPU the calling thread has used: what its own work cost,
 * however long other threads held the cores meanwhile. */
double sy_thread_cpu_time_now(void);
int sy_cpu_count(void);

/* Calls fn on disjoint index ranges covering [0, n) on up to `threads`
 * threads (0 = all cores). Ranges are handed out in order of request, so fn
 * must make its result depend on the indices only, never on the thread. */
typedef void (*sy_range_fn)(size_t begin, size_t end, int thread, void *user);
void sy_parallel_for(size_t n, size_t grain, int threads, sy_range_fn fn, void *user);

#endif
