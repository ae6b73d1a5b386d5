# The monitor's logic (global map, centralised baseline, series, metrics), its protocol
# runner over a Bus, and the results folder writer.
add_library(flockmap_monitor_node
  src/monitor_node.cpp
  src/monitor_runner.cpp
  src/results.cpp
)
target_include_directories(flockmap_monitor_node PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_monitor_node
  PUBLIC flockmap::core flockmap::protocol flockmap::scenario nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt flockmap::warnings)
add_library(flockmap::monitor_node ALIAS flockmap_monitor_node)

add_executable(flockmap-monitor src/main.cpp)
target_link_libraries(flockmap-monitor PRIVATE flockmap::monitor_node flockmap::process flockmap::warnings)
install(TARGETS flockmap-monitor RUNTIME DESTINATION bin)
