# The `flockmap` command: sim, run, compare, plot.
add_executable(flockmap
  src/cmd_compare.cpp
  src/cmd_plot.cpp
  src/cmd_run.cpp
  src/cmd_sim.cpp
  src/flockmap_main.cpp
)
target_include_directories(flockmap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# flockmap run --secure auto makes its certificates with this script (FLOCKMAP_MAKE_CERTS in
# the environment names another).
target_compile_definitions(flockmap PRIVATE
                           FLOCKMAP_MAKE_CERTS="${PROJECT_SOURCE_DIR}/scripts/make-certs.sh")
target_link_libraries(flockmap PRIVATE flockmap::runtime flockmap::live_view flockmap::sim flockmap::plot fmt::fmt flockmap::warnings)
install(TARGETS flockmap RUNTIME DESTINATION bin)
