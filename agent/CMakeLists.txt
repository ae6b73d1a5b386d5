# The agent's node logic (pure: no DDS, no clock) and its protocol runner over a Bus.
add_library(flockmap_agent_node
  src/agent_node.cpp
  src/agent_runner.cpp
  src/factory.cpp
  src/sensor.cpp
)
target_include_directories(flockmap_agent_node PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_agent_node PUBLIC flockmap::core flockmap::protocol flockmap::scenario PRIVATE flockmap::warnings)
add_library(flockmap::agent_node ALIAS flockmap_agent_node)

add_executable(flockmap-agent src/main.cpp)
target_link_libraries(flockmap-agent PRIVATE flockmap::agent_node flockmap::runtime flockmap::warnings)
install(TARGETS flockmap-agent RUNTIME DESTINATION bin)
