# flockmap_add_test(NAME SOURCE LIBS...): one Catch2 executable, registered with ctest.
function(flockmap_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} Catch2::Catch2WithMain flockmap::warnings)
  add_test(NAME ${name} COMMAND ${name} --durations yes)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endfunction()

flockmap_add_test(test_scenario scenario/test_scenario.cpp flockmap::scenario)
