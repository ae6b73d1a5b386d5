# libFuzzer targets (FLOCKMAP_FUZZ, scripts/build-asan.sh: build-asan/, clang++-14). Each runs
# FLOCKMAP_FUZZ_RUNS executions (label fuzz, tests/fuzz/run.sh) from its seed corpus: the
# text seeds committed in tests/fuzz/corpus/<target>/ and the binary ones fuzz_seeds writes
# into the build tree at build time (valid samples of every topic, serialised by the generated
# type support). A crash, a leak, a sanitizer report, an out-of-memory or a hang fails it.
set(FLOCKMAP_FUZZ_RUNS 100000 CACHE STRING "Executions per fuzz target in the test suite")
set(FLOCKMAP_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/corpus)

add_executable(fuzz_seeds seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE flockmap::runtime flockmap::wire flockmap::warnings)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/common/src/dds)
add_custom_command(OUTPUT ${FLOCKMAP_FUZZ_SEEDS}/stamp
                   COMMAND $<TARGET_FILE:fuzz_seeds> ${FLOCKMAP_FUZZ_SEEDS}
                   COMMAND ${CMAKE_COMMAND} -E touch ${FLOCKMAP_FUZZ_SEEDS}/stamp
                   DEPENDS fuzz_seeds
                   COMMENT "fuzz_seeds: the seed corpus of the wire fuzz targets")
add_custom_target(fuzz_corpus DEPENDS ${FLOCKMAP_FUZZ_SEEDS}/stamp)

set(FLOCKMAP_FUZZ_TARGETS)
function(flockmap_add_fuzz_test name)
  set_tests_properties(${name} PROPERTIES TIMEOUT 1200 LABELS fuzz)
endfunction()

# The scenario parser; its seeds are scenarios/*.yaml and the committed corpus.
add_executable(fuzz_scenario fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE flockmap::scenario flockmap::warnings)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)
list(APPEND FLOCKMAP_FUZZ_TARGETS fuzz_scenario)
add_test(NAME fuzz_scenario
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:fuzz_scenario>
                 ${FLOCKMAP_FUZZ_RUNS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/scenario
                 ${PROJECT_SOURCE_DIR}/scenarios)
flockmap_add_fuzz_test(fuzz_scenario)

# One target per topic (fuzz_wire.cpp, FLOCKMAP_FUZZ_TOPIC).
foreach(topic pose track iterate leader_command role leader_state measurement estimate config
              map)
  set(name fuzz_wire_${topic})
  add_executable(${name} fuzz_wire.cpp)
  target_compile_definitions(${name} PRIVATE FLOCKMAP_FUZZ_TOPIC=${topic})
  target_link_libraries(${name} PRIVATE flockmap::runtime flockmap::wire flockmap::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/common/src/dds)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND FLOCKMAP_FUZZ_TARGETS ${name})
  set(seeds ${FLOCKMAP_FUZZ_SEEDS}/wire_${topic})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/wire_${topic})
    list(APPEND seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/wire_${topic})
  endif()
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:${name}>
                   ${FLOCKMAP_FUZZ_RUNS} ${seeds})
  flockmap_add_fuzz_test(${name})
endforeach()

add_custom_target(fuzz_tests DEPENDS ${FLOCKMAP_FUZZ_TARGETS} fuzz_corpus)
