# The leader's logic (sweep, informed-agent selection) and its protocol runner over a Bus.
add_library(flockmap_leader_node
  src/leader_runner.cpp
)
target_include_directories(flockmap_leader_node PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_leader_node PUBLIC flockmap::core flockmap::protocol PRIVATE flockmap::warnings)
add_library(flockmap::leader_node ALIAS flockmap_leader_node)

add_executable(flockmap-leader src/main.cpp)
target_link_libraries(flockmap-leader PRIVATE flockmap::leader_node flockmap::runtime flockmap::scenario flockmap::warnings)
install(TARGETS flockmap-leader RUNTIME DESTINATION bin)
