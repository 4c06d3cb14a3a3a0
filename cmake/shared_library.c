/* libsylva.so needs one source of its own: everything in it comes whole
 * from the module archives (see cmake/package.cmake). */
typedef int sylva_shared_library_has_no_code_of_its_own;
