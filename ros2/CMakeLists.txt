# The ROS 2 message types of `flockmap-monitor --ros2` (ros2/README.md), generated at build time
# into the build tree, never committed:
#   ros2/msg/PKG/msg/T.msg  --rosidl translate --to idl-->  rosidl/PKG/msg/T.idl
#   --idl_fixup.py (include guards, wire names pkg::msg::dds_::T_)-->  idl/PKG/msg/T.idl
#   --fastddsgen-->  fastdds/PKG/msg/T.{h,cxx}, TPubSubTypes.{h,cxx}  (flockmap::ros2_types)
#   --idlc (Cyclone DDS, when found)-->  cyclone/PKG/msg/T.{h,c}  (the example reader's types)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(FLOCKMAP_ROSIDL rosidl)
if(NOT FLOCKMAP_ROSIDL)
  message(FATAL_ERROR "rosidl not found: install rosidl-tools, python3-rosidl, python3-empy and "
                      "python3-catkin-pkg (scripts/deps.sh)")
endif()

# The messages, in include order (a message's dependencies before it).
set(FLOCKMAP_ROS2_PACKAGES builtin_interfaces std_msgs geometry_msgs nav_msgs grid_map_msgs)
set(FLOCKMAP_ROS2_builtin_interfaces Time)
set(FLOCKMAP_ROS2_std_msgs Header MultiArrayDimension MultiArrayLayout Float32MultiArray)
set(FLOCKMAP_ROS2_geometry_msgs Point Quaternion Pose PoseArray)
set(FLOCKMAP_ROS2_nav_msgs MapMetaData OccupancyGrid)
set(FLOCKMAP_ROS2_grid_map_msgs GridMapInfo GridMap)

set(ros2_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(rosidl_idl)
set(fixed_idl)
foreach(pkg IN LISTS FLOCKMAP_ROS2_PACKAGES)
  set(msgs)
  set(outs)
  set(deps ${CMAKE_CURRENT_SOURCE_DIR}/msg/${pkg}/package.xml)
  foreach(t IN LISTS FLOCKMAP_ROS2_${pkg})
    list(APPEND msgs msg/${t}.msg)
    list(APPEND deps ${CMAKE_CURRENT_SOURCE_DIR}/msg/${pkg}/msg/${t}.msg)
    list(APPEND outs ${ros2_gen}/rosidl/${pkg}/msg/${t}.idl)
    list(APPEND fixed_idl ${ros2_gen}/idl/${pkg}/msg/${t}.idl)
  endforeach()
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${ros2_gen}/rosidl/${pkg}
    COMMAND ${FLOCKMAP_ROSIDL} translate --to idl -o ${ros2_gen}/rosidl/${pkg} ${pkg} ${msgs}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/msg/${pkg}
    DEPENDS ${deps}
    COMMENT "rosidl translate --to idl: ${pkg}"
    VERBATIM)
  list(APPEND rosidl_idl ${outs})
endforeach()

set(FLOCKMAP_ROS2_TYPE_NAMES ${ros2_gen}/idl/type_names.txt)
add_custom_command(
  OUTPUT ${fixed_idl} ${FLOCKMAP_ROS2_TYPE_NAMES}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${ros2_gen}/idl
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/idl_fixup.py ${ros2_gen}/rosidl
          ${ros2_gen}/idl --names ${FLOCKMAP_ROS2_TYPE_NAMES}
  DEPENDS ${rosidl_idl} ${CMAKE_CURRENT_SOURCE_DIR}/idl_fixup.py
  COMMENT "idl_fixup.py: include guards and ROS 2 wire names"
  VERBATIM)
set(FLOCKMAP_ROS2_TYPE_NAMES ${FLOCKMAP_ROS2_TYPE_NAMES} PARENT_SCOPE)
add_custom_target(flockmap_ros2_idl DEPENDS ${fixed_idl} ${FLOCKMAP_ROS2_TYPE_NAMES})

# fastddsgen, one file at a time (given several, fastddsgen 2.3 wrote empty types for some),
# each into PKG/msg so that the generated #include "PKG/msg/T.h" resolve. fastddsgen also
# writes the types a file includes beside it; only each file's own are compiled. No
# -typeobject: ROS 2 Humble's Fast DDS layer announces none either, and other vendors refuse
# Fast DDS 2.9's type information (idl/CMakeLists.txt).
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(fastdds_sources)
foreach(pkg IN LISTS FLOCKMAP_ROS2_PACKAGES)
  foreach(t IN LISTS FLOCKMAP_ROS2_${pkg})
    set(dir ${ros2_gen}/fastdds/${pkg}/msg)
    set(outs ${dir}/${t}.cxx ${dir}/${t}PubSubTypes.cxx ${dir}/${t}.h ${dir}/${t}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${outs}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
      COMMAND ${FASTDDSGEN} -replace -I ${ros2_gen}/idl -d ${dir} ${pkg}/msg/${t}.idl
      WORKING_DIRECTORY ${ros2_gen}/idl
      DEPENDS ${fixed_idl}
      COMMENT "fastddsgen: ${pkg}/msg/${t}.idl"
      VERBATIM)
    list(APPEND fastdds_sources ${dir}/${t}.cxx ${dir}/${t}PubSubTypes.cxx)
  endforeach()
endforeach()
add_library(flockmap_ros2_types ${fastdds_sources})
target_include_directories(flockmap_ros2_types SYSTEM PUBLIC
  $<BUILD_INTERFACE:${ros2_gen}/fastdds>)
target_link_libraries(flockmap_ros2_types PUBLIC fastrtps fastcdr)
set_target_properties(flockmap_ros2_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(flockmap::ros2_types ALIAS flockmap_ros2_types)

# The ROS 2 messages of a map and of poses (pure functions, unit-tested), and their publisher.
add_library(flockmap_ros2 src/messages.cpp src/publisher.cpp)
target_include_directories(flockmap_ros2 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_ros2
  PUBLIC flockmap::ros2_types flockmap::wire flockmap::dds
  PRIVATE spdlog::spdlog fmt::fmt flockmap::warnings)
add_library(flockmap::ros2 ALIAS flockmap_ros2)

# Cyclone DDS's C types of the same IDL, for tools/cyclone_ros2_reader (built as
# flockmap-cyclone-map-reader is, tools/CMakeLists.txt: FLOCKMAP_CYCLONE_TOOL).
set(FLOCKMAP_CYCLONE_ROS2_READER_BUILT OFF PARENT_SCOPE)
if(FLOCKMAP_CYCLONE_TOOL STREQUAL "OFF")
  return()
elseif(FLOCKMAP_CYCLONE_TOOL STREQUAL "ON")
  find_package(CycloneDDS 0.10 CONFIG REQUIRED)
else()
  find_package(CycloneDDS 0.10 CONFIG QUIET)
  if(NOT CycloneDDS_FOUND)
    message(STATUS "flockmap: Cyclone DDS not found, so flockmap-cyclone-ros2-reader is not built")
    return()
  endif()
endif()
if(TARGET CycloneDDS::idlc)
  set(ros2_idlc CycloneDDS::idlc)
else()
  find_program(ros2_idlc idlc REQUIRED)
endif()
set(cyclone_sources)
foreach(pkg IN LISTS FLOCKMAP_ROS2_PACKAGES)
  foreach(t IN LISTS FLOCKMAP_ROS2_${pkg})
    set(dir ${ros2_gen}/cyclone/${pkg}/msg)
    add_custom_command(
      OUTPUT ${dir}/${t}.c ${dir}/${t}.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
      # Final extensibility, plain CDR (XCDR1): what ROS 2 Humble's Fast DDS layer writes.
      COMMAND ${ros2_idlc} -x final -I ${ros2_gen}/idl -o ${dir} ${pkg}/msg/${t}.idl
      WORKING_DIRECTORY ${ros2_gen}/idl
      DEPENDS ${fixed_idl}
      COMMENT "idlc: ${pkg}/msg/${t}.idl"
      VERBATIM)
    list(APPEND cyclone_sources ${dir}/${t}.c)
  endforeach()
endforeach()
enable_language(C)
add_executable(flockmap-cyclone-ros2-reader
  ${PROJECT_SOURCE_DIR}/tools/cyclone_ros2_reader/cyclone_ros2_reader.c ${cyclone_sources})
target_include_directories(flockmap-cyclone-ros2-reader PRIVATE ${ros2_gen}/cyclone)
target_link_libraries(flockmap-cyclone-ros2-reader PRIVATE CycloneDDS::ddsc m)
set_target_properties(flockmap-cyclone-ros2-reader PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                                                              C_EXTENSIONS OFF)
target_compile_options(flockmap-cyclone-ros2-reader PRIVATE -Wall -Wextra
                       $<$<BOOL:${FLOCKMAP_WERROR}>:-Werror>)
set(FLOCKMAP_CYCLONE_ROS2_READER_BUILT ON PARENT_SCOPE)
