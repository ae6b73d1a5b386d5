cmake_minimum_required(VERSION 3.22)
project(flockmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLOCKMAP_BUILD_TESTS "Build the test suite" ON)
option(FLOCKMAP_WERROR "Treat warnings as errors" OFF)

# Warnings for every flockmap target (not for third-party code).
add_library(flockmap_warnings INTERFACE)
target_compile_options(flockmap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                   -Wnon-virtual-dtor -Wconversion
                                                   -Wno-sign-conversion)
if(FLOCKMAP_WERROR)
  target_compile_options(flockmap_warnings INTERFACE -Werror)
endif()
add_library(flockmap::warnings ALIAS flockmap_warnings)

# FLOCKMAP_SANITIZE=thread: every target of this project compiled and linked with
# ThreadSanitizer, in a build tree of its own (scripts/build-tsan.sh: build-tsan/). Directory-wide
# on purpose: a translation unit left out is a place TSan cannot see into. Only flockmap's own
# code is instrumented; Debian's Fast DDS is not (tests/tsan/tsan.supp says what that costs).
set(FLOCKMAP_SANITIZE "" CACHE STRING
    "Sanitizer for flockmap's own targets: empty, thread or address (address and undefined)")
set_property(CACHE FLOCKMAP_SANITIZE PROPERTY STRINGS "" thread address)
if(FLOCKMAP_SANITIZE STREQUAL "thread")
  # -g1 (line tables): TSan's stacks, inlined frames and lines included, come out as with -g,
  # and the heaviest files compile in two thirds of the time.
  add_compile_options(-fsanitize=thread -g1 -O1)
  add_link_options(-fsanitize=thread)
  # The interceptor TSan lacks for Fast DDS's timed locks (the file says why), in every binary.
  add_library(flockmap_tsan_clocklock SHARED tests/tsan/clocklock.cpp)
  link_libraries(flockmap_tsan_clocklock)
elseif(FLOCKMAP_SANITIZE STREQUAL "address")
  # FLOCKMAP_SANITIZE=address: AddressSanitizer and UndefinedBehaviorSanitizer, for the tests of
  # hostile input (label asan) and the libFuzzer targets (FLOCKMAP_FUZZ below), in one build
  # tree of their own (scripts/build-asan.sh: build-asan/, clang-14). An undefined behaviour
  # stops the process like a memory error does (no recovery), so it cannot pass unnoticed in a
  # log; tests/asan/run.sh fails a test on any report of any of its processes.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g1 -O1)
  add_link_options(-fsanitize=address,undefined)
elseif(NOT FLOCKMAP_SANITIZE STREQUAL "")
  message(FATAL_ERROR
          "FLOCKMAP_SANITIZE must be empty, thread or address, not '${FLOCKMAP_SANITIZE}'")
endif()

# FLOCKMAP_FUZZ: libFuzzer targets (tests/fuzz), in the AddressSanitizer build (scripts/
# build-asan.sh). Every flockmap target is compiled with coverage for the fuzzer as well, so
# the processes the asan tests run and the fuzz targets share one build of the libraries; only
# the fuzz targets link libFuzzer's main (the sanitizer runtime answers the coverage hooks in
# the processes).
option(FLOCKMAP_FUZZ "Build the libFuzzer targets (clang, FLOCKMAP_SANITIZE=address)" OFF)
if(FLOCKMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FLOCKMAP_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14 (scripts/build-asan.sh)")
  endif()
  if(NOT FLOCKMAP_SANITIZE STREQUAL "address")
    message(FATAL_ERROR "FLOCKMAP_FUZZ needs FLOCKMAP_SANITIZE=address (scripts/build-asan.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

# Every executable in one folder, so `flockmap run` finds the processes it spawns beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(agent)
add_subdirectory(leader)
add_subdirectory(monitor)
add_subdirectory(sim)
add_subdirectory(plot)
add_subdirectory(app)
add_subdirectory(tools)
add_subdirectory(ros2)  # flockmap-monitor --ros2: the ROS 2 message types (ros2/README.md)

if(FLOCKMAP_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  add_subdirectory(tests)
endif()
