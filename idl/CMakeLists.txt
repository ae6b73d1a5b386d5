# The wire types: flockmap.idl compiled by fastddsgen (with type objects, which Fast DDS 2.9
# needs for SQL content filters) into the build tree at build time. Never committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(FLOCKMAP_IDL ${CMAKE_CURRENT_SOURCE_DIR}/flockmap.idl)
set(FLOCKMAP_WIRE_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/flockmap/wire)
set(FLOCKMAP_WIRE_SOURCES
  ${FLOCKMAP_WIRE_DIR}/flockmap.cxx
  ${FLOCKMAP_WIRE_DIR}/flockmapPubSubTypes.cxx
  ${FLOCKMAP_WIRE_DIR}/flockmapTypeObject.cxx
)
set(FLOCKMAP_WIRE_HEADERS
  ${FLOCKMAP_WIRE_DIR}/flockmap.h
  ${FLOCKMAP_WIRE_DIR}/flockmapPubSubTypes.h
  ${FLOCKMAP_WIRE_DIR}/flockmapTypeObject.h
)
add_custom_command(
  OUTPUT ${FLOCKMAP_WIRE_SOURCES} ${FLOCKMAP_WIRE_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FLOCKMAP_WIRE_DIR}
  COMMAND ${FASTDDSGEN} -typeobject -replace -d ${FLOCKMAP_WIRE_DIR} ${FLOCKMAP_IDL}
  DEPENDS ${FLOCKMAP_IDL}
  COMMENT "fastddsgen: generating the wire types from idl/flockmap.idl"
  VERBATIM)

add_library(flockmap_wire ${FLOCKMAP_WIRE_SOURCES})
# Generated code: its own include root, warnings of ours off.
target_include_directories(flockmap_wire SYSTEM PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<BUILD_INTERFACE:${FLOCKMAP_WIRE_DIR}>)
target_link_libraries(flockmap_wire PUBLIC fastrtps fastcdr)
set_target_properties(flockmap_wire PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(flockmap::wire ALIAS flockmap_wire)
