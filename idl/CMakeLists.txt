# The wire types: flockmap.idl compiled by fastddsgen into the build tree at build time. Never
# committed.
#
# FLOCKMAP_TYPE_OBJECTS (default OFF): with ON, fastddsgen -typeobject, and every flockmap
# participant announces the type objects and type information of its topics in discovery
# (PID_TYPE_OBJECT, PID_TYPE_INFORMATION), for eProsima tools that discover types at run time
# (Fast DDS Monitor, DDS Record & Replay, Fast DDS Spy). Off by default because other vendors
# refuse Fast DDS 2.9's TYPE_INFORMATION: Cyclone DDS 0.10 rejects every such publication and
# subscription ("invalid parameter list ... pid 75 (TYPE_INFORMATION) invalid") and never
# matches them (README, "Reading the map with Cyclone DDS"). flockmap itself needs neither:
# its content filters read the CDR themselves (common/src/dds/recipient_filter.hpp) and
# Fast DDS matches endpoints by type name when type information is absent.
option(FLOCKMAP_TYPE_OBJECTS
       "Announce type objects and type information in discovery (Fast DDS tools only; other DDS vendors then cannot match)"
       OFF)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(FLOCKMAP_IDL ${CMAKE_CURRENT_SOURCE_DIR}/flockmap.idl)
set(FLOCKMAP_WIRE_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/flockmap/wire)
set(FLOCKMAP_WIRE_SOURCES
  ${FLOCKMAP_WIRE_DIR}/flockmap.cxx
  ${FLOCKMAP_WIRE_DIR}/flockmapPubSubTypes.cxx
)
set(FLOCKMAP_WIRE_HEADERS
  ${FLOCKMAP_WIRE_DIR}/flockmap.h
  ${FLOCKMAP_WIRE_DIR}/flockmapPubSubTypes.h
)
set(FLOCKMAP_FASTDDSGEN_FLAGS -replace)
if(FLOCKMAP_TYPE_OBJECTS)
  list(APPEND FLOCKMAP_WIRE_SOURCES ${FLOCKMAP_WIRE_DIR}/flockmapTypeObject.cxx)
  list(APPEND FLOCKMAP_WIRE_HEADERS ${FLOCKMAP_WIRE_DIR}/flockmapTypeObject.h)
  list(PREPEND FLOCKMAP_FASTDDSGEN_FLAGS -typeobject)
  message(STATUS "flockmap: type objects and type information announced (FLOCKMAP_TYPE_OBJECTS=ON)")
endif()
add_custom_command(
  OUTPUT ${FLOCKMAP_WIRE_SOURCES} ${FLOCKMAP_WIRE_HEADERS}
  # A clean directory: a flockmapTypeObject.h left by a build with the other setting must not
  # be found.
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${FLOCKMAP_WIRE_DIR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FLOCKMAP_WIRE_DIR}
  COMMAND ${FASTDDSGEN} ${FLOCKMAP_FASTDDSGEN_FLAGS} -d ${FLOCKMAP_WIRE_DIR} ${FLOCKMAP_IDL}
  DEPENDS ${FLOCKMAP_IDL} ${CMAKE_CURRENT_LIST_FILE}
  COMMENT "fastddsgen: generating the wire types from idl/flockmap.idl"
  VERBATIM)

add_library(flockmap_wire ${FLOCKMAP_WIRE_SOURCES})
# Generated code: its own include root, warnings of ours off.
target_include_directories(flockmap_wire SYSTEM PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<BUILD_INTERFACE:${FLOCKMAP_WIRE_DIR}>)
target_link_libraries(flockmap_wire PUBLIC fastrtps fastcdr)
# Code that registers the type objects (common/src/dds/bus_impl.cpp, the test publishers)
# does so only with FLOCKMAP_TYPE_OBJECTS=1.
target_compile_definitions(flockmap_wire PUBLIC
  FLOCKMAP_TYPE_OBJECTS=$<IF:$<BOOL:${FLOCKMAP_TYPE_OBJECTS}>,1,0>)
set_target_properties(flockmap_wire PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(flockmap::wire ALIAS flockmap_wire)
