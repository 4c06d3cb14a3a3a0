/* A model file of one format (FUZZ_EXT), with what follows a "#--side"
 * line written beside it as model.mtl (OBJ) or model.bin (glTF's
 * buffer), imported as a species' model is: its structure checked, then
 * read by assimp and turned into sylva's mesh and materials. The fuzzer
 * imports in its own process, where it sees every branch of assimp too,
 * or with SYLVA_FUZZ_ISOLATED set as sylva does, in a child process that
 * may die. Replayed, each file is imported as sylva does and again with
 * the checks skipped, so that the child alone must survive it. */
#include "fuzz.h"
#include "../../vegetation/veg_internal.h"

#include <stdlib.h>

#ifndef FUZZ_EXT
#error "FUZZ_EXT names the model format: obj, gltf, glb or fbx"
#endif

static void _import(const char *path, unsigned flags)
{
    veg_species_desc desc = {.model = path};
    veg_mesh mesh = {0};
    veg_material *mats = NULL;
    int nmat = 0, weights = 0;
    sy_error err = {0};
    sy_status st = veg_import_ex(&desc, flags, &mesh, &mats, &nmat, &weights, &err);
    fuzz_check_error(st, &err);
    if (st) return;
    if (!mesh.vertex_count || !mesh.index_count || mesh.index_count % 3) abort();
    for (size_t k = 0; k < mesh.index_count; k++)
        if (mesh.indices[k] >= mesh.vertex_count) abort();
    for (int k = 0; k < nmat; k++) veg_material_free(&mats[k]);
    sy_free(mats);
    veg_mesh_free(&mesh);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    size_t main_size, side_size;
    const uint8_t *side;
    fuzz_split(data, size, &main_size, &side, &side_size);
    int obj = FUZZ_EXT[0] == 'o';
    if (!fuzz_file(obj ? "model.mtl" : "model.bin", side, side_size)) return 0;
    const char *path = fuzz_file("model." FUZZ_EXT, data, main_size);
    if (!path) return 0;
#ifdef FUZZ_LIBFUZZER
    _import(path, getenv("SYLVA_FUZZ_ISOLATED") ? 0u : VEG_IMPORT_IN_PROCESS);
#else
    _import(path, 0u);
    _import(path, VEG_IMPORT_NO_PRECHECK);
#endif
    return 0;
}
