# Command-line options and exit statuses shared by every flockmap binary.
add_library(flockmap_cli
  src/options.cpp
)
target_include_directories(flockmap_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_cli PUBLIC flockmap::scenario flockmap::dds CLI11::CLI11 PRIVATE flockmap::warnings)
add_library(flockmap::cli ALIAS flockmap_cli)

# What every swarm process shares: its context from the command line, signals, exit status.
add_library(flockmap_process
  src/process.cpp
)
target_include_directories(flockmap_process PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_process PUBLIC flockmap::cli flockmap::dds spdlog::spdlog PRIVATE nlohmann_json::nlohmann_json flockmap::warnings)
add_library(flockmap::process ALIAS flockmap_process)

add_executable(flockmap
  src/cmd_compare.cpp
  src/cmd_plot.cpp
  src/cmd_run.cpp
  src/cmd_sim.cpp
  src/flockmap_main.cpp
)
target_link_libraries(flockmap PRIVATE flockmap::cli flockmap::process flockmap::live_view flockmap::sim flockmap::plot fmt::fmt flockmap::warnings)
install(TARGETS flockmap RUNTIME DESTINATION bin)
