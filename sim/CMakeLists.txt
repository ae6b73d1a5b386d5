# The single-process reference: the in-memory bus and the swarm that runs agents, leader and
# monitor over it.
add_library(flockmap_sim
  src/in_memory_bus.cpp
  src/neighbour_audit.cpp
  src/swarm.cpp
)
target_include_directories(flockmap_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_sim
  PUBLIC flockmap::agent_node flockmap::leader_node flockmap::monitor_node flockmap::scenario
  PRIVATE flockmap::warnings)
add_library(flockmap::sim ALIAS flockmap_sim)
