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
