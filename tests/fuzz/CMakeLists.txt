# Fuzz targets, one per loader. Each is built twice where it can be:
#  - fuzz_replay_NAME (any compiler): runs every file of its corpus once,
#    registered as the test fuzz_NAME (labels fuzz, logic), so the corpus
#    and the crashers found so far are replayed by every build, under
#    AddressSanitizer and UBSan in the sanitizer build;
#  - fuzz_NAME (SYLVA_FUZZ=ON, clang's libFuzzer): the fuzzer itself, and
#    the test fuzzing_NAME (label fuzzing) that runs it for
#    SYLVA_FUZZ_SECONDS on a scratch copy of its corpus.
# Run one by hand: build-fuzz/tests/fuzz/fuzz_NAME -max_total_time=600 DIR
# tests/fuzz/corpus/NAME (new inputs go to DIR; crashes to ./crash-*);
# the model fuzzers in their own process want
# ASAN_OPTIONS=fast_unwind_on_malloc=0 so that tests/lsan.supp can name
# assimp's own leaks.
set(SYLVA_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzzer runs as a test (SYLVA_FUZZ=ON)")
set(FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(CRASHERS ${CMAKE_SOURCE_DIR}/tests/data/fuzz)

add_library(fuzz_common STATIC fuzz_common.c)
target_link_libraries(fuzz_common PUBLIC core)
target_include_directories(fuzz_common PUBLIC ${FUZZ_DIR})
if(SYLVA_FUZZ)
  add_custom_target(fuzzers)
endif()

# sylva_fuzz(NAME SOURCE FILE LINKS libs... DEFINES defs... CRASHERS globs... ENV vars...)
# CRASHERS: files of tests/data/fuzz (findings so far) replayed and
# fuzzed beside the corpus; ENV: the environment of the fuzzing test.
function(sylva_fuzz name)
  cmake_parse_arguments(F "" "SOURCE" "LINKS;DEFINES;CRASHERS;ENV" ${ARGN})
  set(inputs ${FUZZ_DIR}/corpus/${name})
  foreach(g IN LISTS F_CRASHERS)
    file(GLOB found ${CRASHERS}/${g})
    list(APPEND inputs ${found})
  endforeach()
  add_executable(fuzz_replay_${name} ${F_SOURCE} replay.c)
  target_link_libraries(fuzz_replay_${name} PRIVATE fuzz_common ${F_LINKS})
  target_compile_definitions(fuzz_replay_${name} PRIVATE ${F_DEFINES})
  add_test(NAME fuzz_${name} COMMAND fuzz_replay_${name} ${inputs})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS "fuzz;logic")
  if(SYLVA_FUZZ)
    add_executable(fuzz_${name} ${F_SOURCE})
    target_link_libraries(fuzz_${name} PRIVATE fuzz_common ${F_LINKS})
    target_compile_definitions(fuzz_${name} PRIVATE ${F_DEFINES} FUZZ_LIBFUZZER)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${name})
    set(crashers ${inputs})
    list(REMOVE_AT crashers 0)
    add_test(NAME fuzzing_${name}
             COMMAND sh ${FUZZ_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}> ${SYLVA_FUZZ_SECONDS}
                     ${CMAKE_CURRENT_BINARY_DIR}/work/${name} ${FUZZ_DIR}/corpus/${name} ${crashers})
    set_tests_properties(fuzzing_${name} PROPERTIES LABELS "fuzzing" TIMEOUT 600 ENVIRONMENT "${F_ENV}")
  endif()
endfunction()

foreach(ext png pgm r16 asc)
  sylva_fuzz(heightmap_${ext} SOURCE fuzz_heightmap.c LINKS terrain DEFINES FUZZ_EXT="${ext}" CRASHERS "*.${ext}")
endforeach()
sylva_fuzz(image SOURCE fuzz_image.c LINKS core CRASHERS "*.img")
sylva_fuzz(scene SOURCE fuzz_scene.c LINKS scene CRASHERS "*.ini")
sylva_fuzz(set SOURCE fuzz_scene.c LINKS scene DEFINES FUZZ_SET)
sylva_fuzz(svi SOURCE fuzz_instances.c LINKS vegetation DEFINES FUZZ_SVI)
sylva_fuzz(csv SOURCE fuzz_instances.c LINKS vegetation)
foreach(ext obj gltf glb fbx)
  # As a test the fuzzer imports as sylva does, in a child process, so
  # that what it checks is that no file crashes sylva (assimp has crashes
  # of its own the child dies of); by hand, without SYLVA_FUZZ_ISOLATED,
  # it imports in its own process, where the fuzzer sees inside assimp.
  sylva_fuzz(model_${ext} SOURCE fuzz_model.c LINKS vegetation DEFINES FUZZ_EXT="${ext}" CRASHERS "*.${ext}"
             ENV SYLVA_FUZZ_ISOLATED=1)
endforeach()
