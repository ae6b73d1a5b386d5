# flockmap_add_test(NAME SOURCE LIBS...): one Catch2 executable, registered with ctest.
function(flockmap_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} Catch2::Catch2WithMain flockmap::warnings)
  add_test(NAME ${name} COMMAND ${name} --durations yes)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endfunction()

flockmap_add_test(test_scenario scenario/test_scenario.cpp flockmap::scenario)
flockmap_add_test(test_swarm sim/test_swarm.cpp flockmap::sim)
flockmap_add_test(test_flock_settle sim/test_flock_settle.cpp flockmap::scenario)

# Command-line and scenario errors, through the real binary.
add_test(NAME cli_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:flockmap>
                 ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml)
flockmap_add_test(test_consensus core/test_consensus.cpp flockmap::core)
flockmap_add_test(test_fusion core/test_fusion.cpp flockmap::core)
flockmap_add_test(test_flocking core/test_flocking.cpp flockmap::core)
flockmap_add_test(test_field_grid core/test_field_grid.cpp flockmap::core)
