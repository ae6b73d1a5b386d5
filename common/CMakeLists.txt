# The pure core: field, grid, measurement, consensus, fusion, flocking, path, global map.
# Depends on Eigen only; no DDS, no clock.
add_library(flockmap_core
  src/core/consensus.cpp
  src/core/field.cpp
  src/core/flocking.cpp
  src/core/fusion.cpp
  src/core/graph.cpp
  src/core/grid.cpp
  src/core/map.cpp
  src/core/measurement.cpp
  src/core/path.cpp
  src/core/random.cpp
)
target_include_directories(flockmap_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_core PUBLIC Eigen3::Eigen PRIVATE flockmap::warnings)
add_library(flockmap::core ALIAS flockmap_core)

# Scenario files: YAML parsing and validation shared by every binary, plus the embedded
# default scenario (scenarios/paper.yaml).
set(FLOCKMAP_PAPER_YAML ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FLOCKMAP_PAPER_YAML})
file(READ ${FLOCKMAP_PAPER_YAML} FLOCKMAP_PAPER_YAML_TEXT)
configure_file(src/scenario/builtin_paper.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_paper.cpp @ONLY)

add_library(flockmap_scenario
  src/scenario/scenario.cpp
  src/scenario/scenario_yaml.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_paper.cpp
)
target_include_directories(flockmap_scenario PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_scenario PUBLIC flockmap::core flockmap::protocol PRIVATE yaml-cpp fmt::fmt flockmap::warnings)
add_library(flockmap::scenario ALIAS flockmap_scenario)

# The protocol: message structs (the core-type view of the wire types), the bus interface
# every transport implements, and the mailbox that orders what arrives. No DDS.
add_library(flockmap_protocol
  src/protocol/handover.cpp
  src/protocol/locality.cpp
  src/protocol/mailbox.cpp
  src/protocol/membership.cpp
)
target_include_directories(flockmap_protocol PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_protocol PUBLIC flockmap::core PRIVATE flockmap::warnings)
add_library(flockmap::protocol ALIAS flockmap_protocol)

# The DDS glue: participant profiles, wire conversions with validation, and the Bus over
# Fast DDS that the processes use.
add_library(flockmap_dds
  src/dds/convert.cpp
  src/dds/dds_bus.cpp
  src/dds/bus_impl.cpp
  src/dds/name_binding.cpp
  src/dds/participant.cpp
  src/dds/peers.cpp
  src/dds/recipient_filter.cpp
  src/dds/secure_files.cpp
  src/dds/thread_wait.cpp
)
target_include_directories(flockmap_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(OpenSSL REQUIRED)  # the certificate checks of --secure (secure_files.cpp)
target_link_libraries(flockmap_dds PUBLIC flockmap::protocol flockmap::scenario flockmap::wire fastrtps spdlog::spdlog PRIVATE OpenSSL::Crypto flockmap::warnings)
add_library(flockmap::dds ALIAS flockmap_dds)

# What the three swarm processes and the `flockmap` command share, below them all: command-line
# options and exit statuses, the process set-up (context, logging, signals, stats).
add_library(flockmap_runtime
  src/runtime/options.cpp
  src/runtime/process.cpp
)
target_include_directories(flockmap_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_runtime
  PUBLIC flockmap::scenario flockmap::dds CLI11::CLI11 spdlog::spdlog
  PRIVATE nlohmann_json::nlohmann_json flockmap::warnings)
add_library(flockmap::runtime ALIAS flockmap_runtime)
