cmake_minimum_required(VERSION 3.25)
project(sylva VERSION 0.1.0 LANGUAGES C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SYLVA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SYLVA_WERROR "Treat warnings as errors" OFF)
# The libFuzzer targets of tests/fuzz (clang only): every module is built
# with coverage for the fuzzer and with the sanitizers.
option(SYLVA_FUZZ "Build the fuzzers in tests/fuzz with libFuzzer (clang; implies SYLVA_SANITIZE)" OFF)
if(SYLVA_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SYLVA_FUZZ needs clang's libFuzzer: configure with CC=clang-14 (this is ${CMAKE_C_COMPILER_ID})")
  endif()
  set(SYLVA_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# The backends: AUTO builds each one whose package is found (and says so);
# ON insists on it, OFF leaves it out. See cmake/backends.cmake.
set(SYLVA_WITH_GLFW AUTO CACHE STRING "Build the GLFW window backend: AUTO, ON or OFF")
set(SYLVA_WITH_EGL AUTO CACHE STRING "Build the headless EGL backend: AUTO, ON or OFF")
set(SYLVA_WITH_OSMESA AUTO CACHE STRING "Build the headless OSMesa backend: AUTO, ON or OFF")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra -Wconversion -Wshadow
                    $<$<COMPILE_LANGUAGE:C>:-Wstrict-prototypes>)
if(SYLVA_WERROR)
  add_compile_options(-Werror)
endif()
if(SYLVA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Linked into every program of a sanitizer build (see the file); from
  # below the libraries on, since an archive that carried it would give
  # libsylva.so one copy per module.
  add_library(sanitize_keep_loaded OBJECT cmake/sanitize_keep_loaded.c)
endif()
# Every module goes into libsylva.so too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# POSIX for rename, fsync, pthreads, clock_gettime.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
find_package(meshoptimizer REQUIRED)
pkg_check_modules(CGLM REQUIRED IMPORTED_TARGET cglm)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
# JPEG through libjpeg-turbo: stb_image 2.27 (Debian 12's) shifts out of
# range on corrupt entropy-coded data, which fuzzing reaches in a second.
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_library(MATH_LIBRARY m REQUIRED)
include(cmake/backends.cmake)

# stb: headers only. Every stb implementation sylva uses is compiled inside
# it, private (core/image.c, terrain/terrain_perlin.c,
# vegetation/veg_perlin.c); the shared libstb is never linked, so a
# program's own stb can never meet sylva's.
pkg_check_modules(STB REQUIRED stb)
add_library(sylva_stb_headers INTERFACE)
target_include_directories(sylva_stb_headers SYSTEM INTERFACE ${STB_INCLUDE_DIRS})

# sylva_version(), the library's own version (declared in sylva.h).
configure_file(cmake/sylva_version.c.in ${CMAKE_BINARY_DIR}/generated/sylva_version.c @ONLY)

# A module exposes exactly one header, <module>/<module>.h. Only that copy is
# put on the include path of the module and of whatever links it, so a module
# that includes a header it may not use fails to compile.
function(sylva_module name)
  cmake_parse_arguments(M "" "" "SOURCES;LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  # Position-independent for libsylva.so, yet free to inline the module's
  # own functions into each other (nothing interposes them).
  target_compile_options(${name} PRIVATE -fno-semantic-interposition)
  set(pub ${CMAKE_BINARY_DIR}/public/${name})
  configure_file(${CMAKE_SOURCE_DIR}/${name}/${name}.h ${pub}/${name}/${name}.h COPYONLY)
  target_include_directories(${name} PUBLIC ${pub})
  target_link_libraries(${name} PUBLIC ${M_LINKS} PRIVATE ${M_PRIVATE_LINKS})
endfunction()

sylva_module(core
  SOURCES core/error.c core/log.c core/rng.c core/alloc.c core/image.c
          core/file.c core/cache.c core/thread.c core/frustum.c ${CMAKE_BINARY_DIR}/generated/sylva_version.c
  LINKS ${MATH_LIBRARY} Threads::Threads
  PRIVATE_LINKS sylva_stb_headers PkgConfig::TURBOJPEG)

sylva_module(terrain
  SOURCES terrain/heightfield.c terrain/sources.c terrain/procedural.c
          terrain/sample.c terrain/raycast.c terrain/chunks.c terrain/view.c
          terrain/lighting.c terrain/terrain_perlin.c terrain/cache.c
  LINKS core
  PRIVATE_LINKS embree sylva_stb_headers)
# Cache entries (terrain/cache.c, the renderer's bakes) are named by what
# made them: sylva_code_id(FILE MACRO sources...) defines MACRO in FILE as a
# hash of those sources and the compiler and flags that build them. An edit
# of the sources runs CMake again, so a stale entry is never taken.
function(sylva_code_id file macro)
  get_directory_property(options COMPILE_OPTIONS)
  set(id "${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_C_FLAGS} ${options}")
  foreach(f IN LISTS ARGN)
    file(SHA256 ${CMAKE_SOURCE_DIR}/${f} sum)
    string(APPEND id " ${sum}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${f})
  endforeach()
  string(SHA256 id "${id}")
  set_property(SOURCE ${file} APPEND PROPERTY COMPILE_DEFINITIONS "${macro}=\"${id}\"")
endfunction()
sylva_code_id(terrain/cache.c TERRAIN_GENERATOR_ID
  terrain/procedural.c terrain/terrain_perlin.c terrain/terrain_perlin.h core/rng.c)

add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/generated/scene_default_ini.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/data/default.ini
          -DOUT=${CMAKE_BINARY_DIR}/generated/scene_default_ini.c -DNAME=scene_default_ini
          -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/data/default.ini ${CMAKE_SOURCE_DIR}/cmake/embed.cmake)

sylva_module(wind
  SOURCES wind/gust.c wind/pendulum.c wind/field.c
  LINKS core)
# sqrt never sees a negative and nothing reads FP exception flags here;
# without errno and trapping math the group loops vectorise.
target_compile_options(wind PRIVATE -fno-math-errno -fno-trapping-math)

sylva_module(vegetation
  SOURCES vegetation/mesh.c vegetation/texture.c vegetation/import.c vegetation/builtin.c
          vegetation/lod.c vegetation/species.c vegetation/store.c vegetation/placement.c vegetation/select.c
          vegetation/canopy.c vegetation/veg_perlin.c
  LINKS core terrain
  PRIVATE_LINKS meshoptimizer::meshoptimizer PkgConfig::ASSIMP sylva_stb_headers)

sylva_module(scene
  SOURCES scene/scene.c ${CMAKE_BINARY_DIR}/generated/scene_default_ini.c
  LINKS core terrain vegetation wind
  PRIVATE_LINKS PkgConfig::INIH)

sylva_module(render
  SOURCES render/gl.c render/context.c render/context_glfw.c
          render/context_egl.c render/context_osmesa.c render/shader.c
          render/terrain_draw.c render/sky.c render/frame.c render/plant_draw.c render/overlay.c
          render/forest_draw.c
  LINKS core terrain vegetation wind
  PRIVATE_LINKS ${SYLVA_BACKEND_LINKS} PkgConfig::CGLM sylva_stb_headers)
sylva_code_id(vegetation/species.c VEG_LOD1_ID vegetation/species.c vegetation/lod.c vegetation/mesh.c
  vegetation/texture.c core/rng.c)
sylva_code_id(scene/scene.c SCENE_PLACE_ID vegetation/placement.c vegetation/store.c vegetation/veg_perlin.c
  core/rng.c terrain/raycast.c terrain/sample.c)
sylva_code_id(render/terrain_draw.c RENDER_LIGHT_ID terrain/lighting.c terrain/sample.c render/terrain_draw.c
  render/sky.c render/shader.c)
sylva_code_id(render/forest_draw.c RENDER_IMPOSTOR_ID
  render/forest_draw.c render/plant_draw.c render/shader.c vegetation/texture.c)
# A backend left out still compiles: its entry points say so and fail.
target_compile_definitions(render PRIVATE SYLVA_HAVE_GLFW=${SYLVA_HAVE_GLFW}
                           SYLVA_HAVE_EGL=${SYLVA_HAVE_EGL} SYLVA_HAVE_OSMESA=${SYLVA_HAVE_OSMESA})

# The installable library: libsylva.so, libsylva.a, include/sylva/, the
# CMake package and sylva.pc (see the file).
include(cmake/package.cmake)

if(SYLVA_SANITIZE)
  link_libraries(sanitize_keep_loaded)
endif()

add_executable(sylva apps/main.c apps/cli.c apps/cmd_render.c apps/cmd_explore.c apps/explore_camera.c apps/explore_hud.c apps/explore_edit.c
  apps/cmd_wind.c apps/cmd_scatter.c apps/cmd_bench.c apps/frame_target.c)
target_link_libraries(sylva PRIVATE scene render)
target_compile_definitions(sylva PRIVATE SYLVA_VERSION="${PROJECT_VERSION}")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Benchmarks: built, never run as tests (timings belong in reports, not asserts).
add_executable(bench_raycast bench/bench_raycast.c)
target_link_libraries(bench_raycast PRIVATE terrain)
add_executable(bench_wind bench/bench_wind.c)
target_link_libraries(bench_wind PRIVATE wind)
add_executable(bench_scatter bench/bench_scatter.c)
target_link_libraries(bench_scatter PRIVATE vegetation)

install(TARGETS sylva RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
sylva_summary()
