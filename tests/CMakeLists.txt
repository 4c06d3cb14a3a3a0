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
