# One runner per module. Logic runners need no GL; the image runner uses
# OSMesa and EGL headless and is labelled "image".
function(sylva_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LINKS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LINKS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "${T_LABELS}")
endfunction()

# A test that draws through backends this build left out (SYLVA_WITH_*=OFF)
# is registered but disabled: ctest lists it as not run, and passes.
# sylva_test_needs(TEST ALL|ANY BACKEND...)
function(sylva_test_needs name how)
  set(have 0)
  set(missing)
  foreach(b IN LISTS ARGN)
    if(SYLVA_HAVE_${b})
      math(EXPR have "${have} + 1")
    else()
      list(APPEND missing ${b})
    endif()
  endforeach()
  list(LENGTH ARGN n)
  if((how STREQUAL "ALL" AND have LESS n) OR (how STREQUAL "ANY" AND have EQUAL 0))
    list(JOIN missing " and " missing)
    set_tests_properties(${name} PROPERTIES DISABLED TRUE)
    message(STATUS "sylva: ${name} disabled: built without ${missing}")
  endif()
endfunction()

sylva_test(test_core SOURCES test_core.c LINKS core LABELS logic)
sylva_test(test_terrain SOURCES test_terrain.c LINKS terrain LABELS logic)
sylva_test(test_scene SOURCES test_scene.c LINKS scene LABELS logic)
target_compile_definitions(test_scene PRIVATE SYLVA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
sylva_test(test_render SOURCES test_render.c LINKS scene render LABELS image)
sylva_test_needs(test_render ALL EGL OSMESA)
sylva_test(test_forest SOURCES test_forest.c LINKS scene render LABELS image)
sylva_test_needs(test_forest ANY EGL OSMESA)
# sylva in a host's own EGL context (examples/host_gl.h), through the
# headers as installed.
if(SYLVA_HAVE_EGL)
  sylva_test(test_host SOURCES test_host.c LINKS scene render PkgConfig::EGL LABELS image)
  target_include_directories(test_host PRIVATE ${SYLVA_INCLUDE_DIR} ${CMAKE_SOURCE_DIR}/examples)
  add_dependencies(test_host sylva_headers)
endif()

# Every loader's fuzz target and its corpus (see fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# Command-line tests drive the built program on generated inputs.
add_executable(make_inputs make_inputs.c)
target_link_libraries(make_inputs PRIVATE core)
add_executable(pnginfo pnginfo.c)
target_link_libraries(pnginfo PRIVATE core)
add_executable(pngdiff pngdiff.c)
target_link_libraries(pngdiff PRIVATE core)
add_test(NAME cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:sylva>
                          $<TARGET_FILE:make_inputs> $<TARGET_FILE:pnginfo> ${CMAKE_SOURCE_DIR}/data)
set_tests_properties(cli PROPERTIES LABELS "cli;image")
sylva_test_needs(cli ALL EGL OSMESA)
if(SYLVA_HAVE_GLFW)
  add_executable(glfw_host glfw_host.c)
  target_link_libraries(glfw_host PRIVATE render glfw)
endif()
add_test(NAME window COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/window_test.sh $<TARGET_FILE:sylva>
                             $<TARGET_FILE:pnginfo> $<TARGET_FILE:pngdiff> $<$<BOOL:${SYLVA_HAVE_GLFW}>:$<TARGET_FILE:glfw_host>>)
set_tests_properties(window PROPERTIES LABELS "cli;image" SKIP_RETURN_CODE 77)
sylva_test_needs(window ALL GLFW)
sylva_test(test_apps SOURCES test_apps.c ${CMAKE_SOURCE_DIR}/apps/explore_camera.c ${CMAKE_SOURCE_DIR}/apps/explore_hud.c ${CMAKE_SOURCE_DIR}/apps/explore_edit.c ${CMAKE_SOURCE_DIR}/apps/frame_target.c
           LINKS scene render LABELS logic)
sylva_test(test_wind SOURCES test_wind.c LINKS wind LABELS logic)
sylva_test(test_vegetation SOURCES test_vegetation.c LINKS vegetation LABELS logic)
sylva_test(test_placement SOURCES test_placement.c LINKS vegetation LABELS logic)
sylva_test(test_import SOURCES test_import.c LINKS vegetation PkgConfig::ASSIMP LABELS logic)
target_compile_definitions(test_import PRIVATE SYLVA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The headers as installed (include/sylva/, made by the build) compile as
# C++11, pedantic, and link against libsylva.so as a C++ program would.
include(CheckLanguage)
check_language(CXX)
if(CMAKE_CXX_COMPILER)
  enable_language(CXX)
  add_executable(test_cxx test_cxx.cpp)
  set_target_properties(test_cxx PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(test_cxx PRIVATE -Wall -Wextra -pedantic -Werror)
  target_link_libraries(test_cxx PRIVATE sylva::sylva)
  add_dependencies(test_cxx sylva_headers)
  add_test(NAME test_cxx COMMAND test_cxx)
  set_tests_properties(test_cxx PROPERTIES SKIP_RETURN_CODE 77 LABELS "logic;install")
else()
  message(STATUS "sylva: no C++ compiler: test_cxx is not built")
endif()

# Installs the build into a prefix inside the build tree and builds
# examples/ against it with CMake (sylva::sylva, sylva::sylva_static) and
# with pkg-config (shared, --static), running every program. Not in
# sanitizer builds: their libraries need the sanitizer runtimes loaded
# first, so uninstrumented programs built as a user would cannot run
# against them, and what this test checks (the package) is the same there.
if(NOT SYLVA_SANITIZE)
  add_test(NAME install
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                   ${CMAKE_INSTALL_LIBDIR} ${CMAKE_COMMAND} ${CMAKE_C_COMPILER} $<TARGET_FILE:pngdiff>)
  set_tests_properties(install PROPERTIES LABELS "install" SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
