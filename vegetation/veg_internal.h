/* Private to vegetation/: the mesh builder shared by the generators, the
 * importer and the LOD code. */
#ifndef SYLVA_VEG_INTERNAL_H
#define SYLVA_VEG_INTERNAL_H

#include "vegetation/vegetation.h"

/* Shared between the files of the module only: kept out of the shared
 * library's exported names. */
#pragma GCC visibility push(hidden)

/* Triangles are collected with a material each; veg_build_finish sorts them into
 * one submesh per material. A failed allocation sets `nomem` and later
 * calls do nothing, so builders check once at the end. */
typedef struct veg_build {
    veg_vertex *v;
    size_t nv, capv;
    uint32_t *idx;  /* 3 per triangle */
    int *tri_mat;   /* 1 per triangle */
    size_t ntri, capt, capi;
    int nomem;
} veg_build;

uint32_t veg_build_vertex(veg_build *b, const veg_vertex *v);
void veg_build_tri(veg_build *b, uint32_t a, uint32_t c, uint32_t d, int material);
sy_status veg_build_finish(veg_build *b, int material_count, veg_mesh *out, sy_error *err);
void veg_build_free(veg_build *b);

void veg_mesh_free(veg_mesh *m);
sy_status veg_mesh_copy(const veg_mesh *src, veg_mesh *dst, sy_error *err);
void veg_mesh_bounds(const veg_mesh *m, float lo[3], float hi[3]);
void veg_material_free(veg_material *m);

/* A stored plant when its cell (cz * cells_x + cx) is known: what
 * veg_store_get finds by a binary search first. */
void veg_store_get_at(const veg_store *s, size_t cell, size_t index, veg_instance *out);

/* Imports a model file: pre-transformed to plant space (metres, y up,
 * base at the origin), one submesh per material (merged by material), and
 * the materials with their textures (from the material, else from a
 * binding, else white). Sets *weights_set when weights came from a vertex
 * colour channel (desc->weight_channel). */
sy_status veg_import(const veg_species_desc *desc, veg_mesh *out, veg_material **materials, int *material_count,
                     int *weights_set, sy_error *err);
/* The import runs in a child process that may crash or hit its memory and
 * time limits; before assimp sees a file, its structure is checked (OBJ
 * indices, glTF/GLB containers, JSON and byte ranges). For tests:
 * VEG_IMPORT_NO_PRECHECK skips the checks, so the child alone stands
 * between a hostile file and the caller; VEG_IMPORT_IN_PROCESS imports
 * without a child (a file that crashes assimp then crashes the caller),
 * where a debugger or a sanitizer sees the whole import. */
enum { VEG_IMPORT_NO_PRECHECK = 1u, VEG_IMPORT_IN_PROCESS = 2u };
sy_status veg_import_ex(const veg_species_desc *desc, unsigned flags, veg_mesh *out, veg_material **materials,
                        int *material_count, int *weights_set, sy_error *err);

/* The built-in plants: their model-dependent defaults, and the plants. */
void veg_builtin_defaults(veg_species_desc *desc);
sy_status veg_builtin_create(const veg_species_desc *desc, veg_species *s, sy_error *err);

/* LOD1 of a mesh: solid parts simplified with meshoptimizer, foliage cards
 * thinned with area compensation. */
sy_status veg_lod_reduce(const veg_mesh *lod0, const veg_material *materials, float ratio, uint64_t seed,
                         veg_mesh *out, sy_error *err);

/* A plant's outline from the impostor's views (2 elevations times
 * VEG_IMPOSTOR_VIEWS azimuths, 80x80 each, 1 where covered), framed by
 * the bounds of `frame` so two levels of one plant line up; and the
 * agreement of two outlines, overlap over union. veg_silhouette_agreement
 * is the two together. */
#define VEG_OUTLINE_BYTES (2 * VEG_IMPOSTOR_VIEWS * 80 * 80)
void veg_outline(const veg_mesh *frame, const veg_mesh *m, const veg_material *materials, unsigned char *bits);
float veg_outline_agreement(const unsigned char *a, const unsigned char *b);

#pragma GCC visibility pop

#endif
