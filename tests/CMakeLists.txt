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

sylva_test(test_core SOURCES test_core.c LINKS core LABELS logic)
sylva_test(test_terrain SOURCES test_terrain.c LINKS terrain LABELS logic)
sylva_test(test_scene SOURCES test_scene.c LINKS scene LABELS logic)
target_compile_definitions(test_scene PRIVATE SYLVA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
sylva_test(test_render SOURCES test_render.c LINKS scene render LABELS image)
sylva_test(test_forest SOURCES test_forest.c LINKS scene render LABELS image)

# Command-line tests drive the built program on generated inputs.
add_executable(make_inputs make_inputs.c)
target_link_libraries(make_inputs PRIVATE core)
add_executable(pnginfo pnginfo.c)
target_link_libraries(pnginfo PRIVATE core)
add_test(NAME cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:sylva>
                          $<TARGET_FILE:make_inputs> $<TARGET_FILE:pnginfo> ${CMAKE_SOURCE_DIR}/data)
set_tests_properties(cli PROPERTIES LABELS "cli;image")
add_test(NAME window COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/window_test.sh $<TARGET_FILE:sylva>
                             $<TARGET_FILE:pnginfo>)
set_tests_properties(window PROPERTIES LABELS "cli;image" SKIP_RETURN_CODE 77)
sylva_test(test_apps SOURCES test_apps.c ${CMAKE_SOURCE_DIR}/apps/explore_camera.c ${CMAKE_SOURCE_DIR}/apps/frame_target.c
           LINKS scene render LABELS logic)
sylva_test(test_wind SOURCES test_wind.c LINKS wind LABELS logic)
sylva_test(test_vegetation SOURCES test_vegetation.c LINKS vegetation LABELS logic)
sylva_test(test_placement SOURCES test_placement.c LINKS vegetation LABELS logic)
sylva_test(test_import SOURCES test_import.c LINKS vegetation PkgConfig::ASSIMP LABELS logic)
target_compile_definitions(test_import PRIVATE SYLVA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
