# scripts/link-emu's delayer, built when libnetfilter-queue-dev is installed
# (scripts/deps.sh --tests installs it; the multi-host lossy-link test needs it).
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(NFQ IMPORTED_TARGET libnetfilter_queue)
endif()
if(NFQ_FOUND)
  add_executable(flockmap-link-delay link_delay.cpp)
  target_link_libraries(flockmap-link-delay PRIVATE PkgConfig::NFQ flockmap::warnings)
else()
  message(STATUS "libnetfilter_queue not found: no flockmap-link-delay (scripts/deps.sh --tests)")
endif()

# Example tools that read a swarm with another vendor's DDS, written only against
# idl/flockmap.idl and the README's topic table (none of flockmap's code).
#
# FLOCKMAP_CYCLONE_TOOL: AUTO builds flockmap-cyclone-map-reader when Eclipse Cyclone DDS
# (cyclonedds-dev, with idlc from cyclonedds-tools) is found, ON requires it, OFF skips it.
set(FLOCKMAP_CYCLONE_TOOL AUTO CACHE STRING
    "Build the Cyclone DDS example tool (tools/cyclone_map_reader): AUTO, ON or OFF")
set_property(CACHE FLOCKMAP_CYCLONE_TOOL PROPERTY STRINGS AUTO ON OFF)

enable_language(C)
# The number formatter (the text map.csv holds): built always, for its unit test.
add_library(flockmap_shortest STATIC cyclone_map_reader/shortest.c)
target_include_directories(flockmap_shortest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_map_reader)
set_target_properties(flockmap_shortest PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                                                   C_EXTENSIONS OFF)
target_compile_options(flockmap_shortest PRIVATE -Wall -Wextra -Wpedantic -Wconversion
                                                 $<$<BOOL:${FLOCKMAP_WERROR}>:-Werror>)

set(FLOCKMAP_CYCLONE_READER_BUILT OFF PARENT_SCOPE)
if(FLOCKMAP_CYCLONE_TOOL STREQUAL "OFF")
  message(STATUS "flockmap: Cyclone DDS example tool off (FLOCKMAP_CYCLONE_TOOL=OFF)")
  return()
elseif(FLOCKMAP_CYCLONE_TOOL STREQUAL "ON")
  find_package(CycloneDDS 0.10 CONFIG REQUIRED)
elseif(FLOCKMAP_CYCLONE_TOOL STREQUAL "AUTO")
  find_package(CycloneDDS 0.10 CONFIG QUIET)
  if(NOT CycloneDDS_FOUND)
    message(STATUS "flockmap: Cyclone DDS not found, so flockmap-cyclone-map-reader is not "
                   "built (install cyclonedds-dev and cyclonedds-tools: scripts/deps.sh --tests)")
    return()
  endif()
else()
  message(FATAL_ERROR "FLOCKMAP_CYCLONE_TOOL must be AUTO, ON or OFF, not '${FLOCKMAP_CYCLONE_TOOL}'")
endif()
message(STATUS "flockmap: building flockmap-cyclone-map-reader with Cyclone DDS ${CycloneDDS_VERSION}")

# idlc's C types into this build directory only (never committed). Final extensibility: what
# fastddsgen 2.x gives every type (plain CDR, no XTypes headers).
idlc_generate(TARGET flockmap_cyclone_types FILES ${PROJECT_SOURCE_DIR}/idl/flockmap.idl
              DEFAULT_EXTENSIBILITY final)
add_executable(flockmap-cyclone-map-reader cyclone_map_reader/cyclone_map_reader.c)
target_link_libraries(flockmap-cyclone-map-reader PRIVATE flockmap_cyclone_types flockmap_shortest
                                                          CycloneDDS::ddsc m)
set_target_properties(flockmap-cyclone-map-reader PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                                                             C_EXTENSIONS OFF)
# -ffp-contract=off: the cell centres x_min + ix * spacing as the monitor computes them (no
# fused multiply-add), so they are the same doubles.
target_compile_options(flockmap-cyclone-map-reader PRIVATE -ffp-contract=off -Wall -Wextra
                       $<$<BOOL:${FLOCKMAP_WERROR}>:-Werror>)
set(FLOCKMAP_CYCLONE_READER_BUILT ON PARENT_SCOPE)
