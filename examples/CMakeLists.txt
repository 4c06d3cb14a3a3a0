# Programs that use an installed sylva, as a project of one's own would:
#
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/where/sylva/is
#   cmake --build build-examples
#
# SYLVA_LINK picks the library: sylva::sylva (shared, the default) or
# sylva::sylva_static. tests/install_test.sh builds these against a fresh
# install, here and with pkg-config, and runs each with no arguments: a
# program exits 0, or 77 when what it needs is missing here (a GPU, a
# display).
cmake_minimum_required(VERSION 3.16)
project(sylva_examples LANGUAGES C)

find_package(sylva 0.1 REQUIRED)
set(SYLVA_LINK sylva::sylva CACHE STRING "sylva::sylva (shared) or sylva::sylva_static")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

# sylva_example(NAME [PKG module...]): NAME.c, linked with sylva and with
# the pkg-config modules named (a GL loader or window library of its own).
function(sylva_example name)
  cmake_parse_arguments(E "" "" "PKG" ${ARGN})
  add_executable(${name} ${name}.c)
  target_compile_options(${name} PRIVATE -Wall -Wextra -pedantic)
  target_link_libraries(${name} PRIVATE ${SYLVA_LINK} m) # the programs' own sinf, fmaxf...
  if(E_PKG)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(${name}_deps REQUIRED IMPORTED_TARGET ${E_PKG})
    target_link_libraries(${name} PRIVATE PkgConfig::${name}_deps)
  endif()
  # The list the install test reads: one program a line, then its modules.
  list(JOIN E_PKG " " pkgs)
  file(APPEND ${CMAKE_BINARY_DIR}/examples.txt "${name} ${pkgs}\n")
endfunction()
file(WRITE ${CMAKE_BINARY_DIR}/examples.txt "")

# One line per program:
sylva_example(terrain_query)
sylva_example(own_context PKG egl cglm glfw3)
sylva_example(own_renderer PKG egl cglm)
