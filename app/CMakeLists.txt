# Command-line options and exit statuses shared by every flockmap binary.
add_library(flockmap_cli
  src/options.cpp
)
target_include_directories(flockmap_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_cli PUBLIC flockmap::scenario CLI11::CLI11 PRIVATE flockmap::warnings)
add_library(flockmap::cli ALIAS flockmap_cli)

add_executable(flockmap
  src/cmd_sim.cpp
  src/flockmap_main.cpp
)
target_link_libraries(flockmap PRIVATE flockmap::cli flockmap::sim fmt::fmt flockmap::warnings)
install(TARGETS flockmap RUNTIME DESTINATION bin)
