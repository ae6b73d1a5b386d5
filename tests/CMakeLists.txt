# flockmap_add_test(NAME SOURCE LIBS...): one Catch2 executable, registered with ctest.
function(flockmap_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} Catch2::Catch2WithMain flockmap::warnings)
  add_test(NAME ${name} COMMAND ${name} --durations yes)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS unit)
endfunction()

flockmap_add_test(test_scenario scenario/test_scenario.cpp flockmap::scenario)
flockmap_add_test(test_swarm sim/test_swarm.cpp flockmap::sim)
flockmap_add_test(test_membership sim/test_membership.cpp flockmap::sim)
flockmap_add_test(test_faults sim/test_faults.cpp flockmap::sim)
flockmap_add_test(test_locality sim/test_locality.cpp flockmap::sim)
flockmap_add_test(test_pose_rings sim/test_pose_rings.cpp flockmap::sim)
flockmap_add_test(test_membership_rule protocol/test_membership_rule.cpp flockmap::protocol)
flockmap_add_test(test_mailbox protocol/test_mailbox.cpp flockmap::protocol)
flockmap_add_test(test_convert dds/test_convert.cpp flockmap::dds)
flockmap_add_test(test_bounds dds/test_bounds.cpp flockmap::runtime flockmap::sim)
flockmap_add_test(test_participant_id dds/test_participant_id.cpp flockmap::dds)
flockmap_add_test(test_guarded dds/test_guarded.cpp flockmap::runtime flockmap::wire)
target_include_directories(test_guarded PRIVATE ${PROJECT_SOURCE_DIR}/common/src/dds)
flockmap_add_test(test_writer_qos dds/test_writer_qos.cpp flockmap::dds)
target_include_directories(test_writer_qos PRIVATE ${PROJECT_SOURCE_DIR}/common/src/dds)
flockmap_add_test(test_peers dds/test_peers.cpp flockmap::dds)
flockmap_add_test(test_name_binding dds/test_name_binding.cpp flockmap::dds)
target_include_directories(test_name_binding PRIVATE ${PROJECT_SOURCE_DIR}/common/src/dds)
flockmap_add_test(test_thread_wait dds/test_thread_wait.cpp flockmap::dds)
target_include_directories(test_thread_wait PRIVATE ${PROJECT_SOURCE_DIR}/common/src/dds)
flockmap_add_test(test_work_done runtime/test_work_done.cpp flockmap::runtime)
flockmap_add_test(test_options runtime/test_options.cpp flockmap::runtime)
flockmap_add_test(test_flock_settle sim/test_flock_settle.cpp flockmap::scenario)

# In the AddressSanitizer build (FLOCKMAP_SANITIZE=address) a report in any process of a test
# that runs processes fails it (asan/run.sh), whatever exit status the test expected.
set(FLOCKMAP_SANITIZER_RUN)
if(FLOCKMAP_SANITIZE STREQUAL "address")
  set(FLOCKMAP_SANITIZER_RUN bash ${CMAKE_CURRENT_SOURCE_DIR}/asan/run.sh)
endif()

# Command-line and scenario errors, through the real binary.
add_test(NAME cli_bad_input
         COMMAND ${FLOCKMAP_SANITIZER_RUN} bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh
                 $<TARGET_FILE:flockmap>
                 ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml)
flockmap_add_test(test_consensus core/test_consensus.cpp flockmap::core)
flockmap_add_test(test_fusion core/test_fusion.cpp flockmap::core)
flockmap_add_test(test_flocking core/test_flocking.cpp flockmap::core)
flockmap_add_test(test_field_grid core/test_field_grid.cpp flockmap::core)
flockmap_add_test(test_plot plot/test_plot.cpp flockmap::plot flockmap::sim)
add_test(NAME cli_compare COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/compare.sh $<TARGET_FILE:flockmap>)
add_test(NAME cli_plot COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot.sh $<TARGET_FILE:flockmap>)
set_tests_properties(cli_bad_input cli_compare cli_plot PROPERTIES LABELS cli)

# DDS system tests: real processes over Fast DDS, each inside a private network namespace with
# only loopback (scripts/netns-run), on its own domain, one at a time (RESOURCE_LOCK).
add_executable(map_subscriber dds/map_subscriber.cpp)
target_link_libraries(map_subscriber PRIVATE flockmap::wire)
add_executable(chaos_publisher dds/chaos_publisher.cpp)
target_link_libraries(chaos_publisher PRIVATE flockmap::dds flockmap::wire)
add_executable(flood_publisher dds/flood_publisher.cpp)
target_link_libraries(flood_publisher PRIVATE flockmap::dds flockmap::wire)
add_executable(secure_writer dds/secure_writer.cpp)
target_link_libraries(secure_writer PRIVATE flockmap::dds flockmap::wire)
set(FLOCKMAP_NETNS ${PROJECT_SOURCE_DIR}/scripts/netns-run)
if(FLOCKMAP_SANITIZE STREQUAL "thread")
  # Under ThreadSanitizer a report in any process of a test fails it (tsan/run.sh).
  list(PREPEND FLOCKMAP_NETNS bash ${CMAKE_CURRENT_SOURCE_DIR}/tsan/run.sh
       ${CMAKE_CURRENT_SOURCE_DIR}/tsan/tsan.supp)
endif()
list(PREPEND FLOCKMAP_NETNS ${FLOCKMAP_SANITIZER_RUN})
set(FLOCKMAP_BIN $<TARGET_FILE_DIR:flockmap>)
function(flockmap_add_dds_test name script)
  add_test(NAME ${name}
           COMMAND ${FLOCKMAP_NETNS} bash ${CMAKE_CURRENT_SOURCE_DIR}/dds/${script} ${FLOCKMAP_BIN}
                   ${PROJECT_SOURCE_DIR} ${ARGN})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 RESOURCE_LOCK dds LABELS dds)
endfunction()
flockmap_add_dds_test(dds_run_vs_sim run_vs_sim.sh 11)
flockmap_add_dds_test(dds_late_subscriber late_subscriber.sh 12 $<TARGET_FILE:map_subscriber>)
flockmap_add_dds_test(dds_kill_agents kill_agents.sh 13)
flockmap_add_dds_test(dds_chaos chaos.sh 14 $<TARGET_FILE:chaos_publisher>)
flockmap_add_dds_test(dds_process_bad_input process_bad_input.sh)

# Two test hosts: network namespaces joined by a veth pair (the script makes its own sandbox,
# so not through netns-run); peers and discovery-server profiles across them. Root only:
# exits 77 (skipped) otherwise.
add_test(NAME dds_two_hosts
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dds/two_hosts.sh $<TARGET_FILE_DIR:flockmap>
                 ${PROJECT_SOURCE_DIR} 21)
set_tests_properties(dds_two_hosts PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 RESOURCE_LOCK dds
                                              LABELS "dds;netns")
flockmap_add_dds_test(dds_stop_cleanly stop_cleanly.sh 15)
# Many test hosts: three network namespaces on a bridge (and a fourth for the discovery server),
# made inside netns-run's namespace, started cold; the lossy one needs flockmap-link-delay
# (tools/, built with libnetfilter-queue-dev: scripts/deps.sh --tests).
flockmap_add_dds_test(dds_many_hosts_server many_hosts.sh 50 server)
flockmap_add_dds_test(dds_many_hosts_lossy many_hosts.sh 52 lossy)
set_property(TEST dds_many_hosts_server dds_many_hosts_lossy APPEND PROPERTY LABELS multihost)
flockmap_add_dds_test(dds_hung_agent hung_agent.sh 16)
flockmap_add_dds_test(dds_pause_rejoin pause_rejoin.sh 17)
# An agent made deaf by a firewall rule on its UDP ports makes its participant anew when every
# peer's lease runs out at once, and rejoins (docs/MEMBERSHIP.md, "A paused process").
flockmap_add_dds_test(dds_deaf_agent deaf_agent.sh 28)
# A pause shorter than the lease (4 s, lease 6 s): nothing changes, the map is sim's, the agent
# keeps its participant (docs/MEMBERSHIP.md, "A paused process").
flockmap_add_dds_test(dds_short_pause short_pause.sh 27)
# An agent whose participant is wedged (its event thread blocked for good, as in Fast DDS
# 2.9.1's deadlock, eProsima/Fast-DDS#6502) makes a new one and leaves the old one be: nobody
# is dropped and the run is sim's, bit for bit (docs/MEMBERSHIP.md, "A wedged participant").
flockmap_add_dds_test(dds_wedged_participant wedged_participant.sh 29)
# A stall stays local over DDS: 50 agents, the one at the flock's edge paused 15 s (lease 40 s);
# each agent's lead over it against its hops from it (docs/LOCALITY.md, "How far a stall
# spreads"), then the run byte-identical to sim's.
flockmap_add_dds_test(dds_stall_local stall_local.sh 31)
# Its own waits add up to more than the default 300 s (150 steps within 240 s, the 15 s pause,
# the rest within 240 s): on a loaded machine ctest killed it at 300 s without a word (once, in
# a whole-suite run; 109 s alone minutes later), before its own limits could say what was slow.
set_tests_properties(dds_stall_local PROPERTIES TIMEOUT 600)
flockmap_add_dds_test(dds_join_running join_running.sh 18)
flockmap_add_dds_test(dds_config_refused config_refused.sh 19)
flockmap_add_dds_test(dds_kill_leader kill_leader.sh 20)
flockmap_add_dds_test(dds_kill_monitor kill_monitor.sh 22)
flockmap_add_dds_test(dds_monitor_after_agents monitor_after_agents.sh 23)
flockmap_add_dds_test(dds_squatter squatter.sh 24 $<TARGET_FILE:chaos_publisher>)
flockmap_add_dds_test(dds_flood flood.sh 25 $<TARGET_FILE:flood_publisher>)
flockmap_add_dds_test(dds_tiles tiles.sh 26)

# The compose swarm (docker/compose.yaml): monitor, leader and 3 agents in containers of the
# prebuilt image (scripts/images.sh; scripts/test.sh builds it before ctest), peers then a
# discovery server. The script makes its own loopback-only sandbox (not through netns-run) and
# fails if the image is missing or out of date. Root only: exits 77 (skipped) otherwise.
add_test(NAME container_compose
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/containers/compose.sh $<TARGET_FILE_DIR:flockmap>
                 ${PROJECT_SOURCE_DIR} 40)
set_tests_properties(container_compose PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 RESOURCE_LOCK dds
                                                  LABELS container)

# Another vendor's DDS reads the map: the C example tool on Eclipse Cyclone DDS
# (tools/cyclone_map_reader), before and after the monitor, against map.csv. scripts/test.sh
# installs Cyclone DDS (scripts/deps.sh --tests); without it the tool is not built and this
# test fails, saying so.
flockmap_add_test(test_shortest tools/test_shortest.cpp flockmap_shortest fmt::fmt)
if(FLOCKMAP_CYCLONE_READER_BUILT)
  set(FLOCKMAP_CYCLONE_READER $<TARGET_FILE:flockmap-cyclone-map-reader>)
else()
  set(FLOCKMAP_CYCLONE_READER ${CMAKE_BINARY_DIR}/bin/flockmap-cyclone-map-reader)
endif()
flockmap_add_dds_test(dds_cyclone_reader cyclone_reader.sh 60 ${FLOCKMAP_CYCLONE_READER} final)
flockmap_add_dds_test(dds_cyclone_held cyclone_reader.sh 61 ${FLOCKMAP_CYCLONE_READER} held)
set_property(TEST dds_cyclone_reader dds_cyclone_held APPEND PROPERTY LABELS interop)
# unstable (scripts/test.sh leaves it out): in 2 of 9 runs, one of them on a quiet machine, the
# swarm did not finish within 300 s after its leader was stopped (SIGSTOP) and resumed: a
# stall of the swarm, not of the reader, still to be found.
set_property(TEST dds_cyclone_held APPEND PROPERTY LABELS unstable)

# DDS Security (docs/SECURITY.md): a secure run against the plain one and impostors, what
# each certificate may do, a tool with and without one, /dev/shm searched for the map;
# certificates that are expired or wrong.
flockmap_add_dds_test(dds_secure_run secure_run.sh 70 $<TARGET_FILE:chaos_publisher>
                      $<TARGET_FILE:map_subscriber> $<TARGET_FILE:secure_writer>)
flockmap_add_dds_test(dds_secure_certs secure_certs.sh 71)
# The paused agent of dds_pause_rejoin, under --secure auto: Fast DDS 2.9 does not
# authenticate again a participant it still holds, so the agent makes its participant anew
# (DdsBus::reopen); without that it never heard from the swarm again (3 of 7 checks failed).
flockmap_add_dds_test(dds_secure_pause_rejoin pause_rejoin.sh 72)
set_tests_properties(dds_secure_pause_rejoin PROPERTIES ENVIRONMENT "FLOCKMAP_TEST_DDS_ARGS=--secure auto")
set_tests_properties(dds_secure_run dds_secure_certs dds_secure_pause_rejoin PROPERTIES LABELS "dds;secure")
# A plain and a secure swarm across two test hosts joined by a veth (made inside netns-run's
# namespace, tests/dds/hosts_lib.sh), every frame captured and searched for the map's and the
# poses' doubles: the plain run's hold them, the secure run's none.
flockmap_add_dds_test(dds_secure_veth secure_veth.sh 98)
# (two runs of at most 120 s each: TIMEOUT 360)
set_tests_properties(dds_secure_veth PROPERTIES LABELS "dds;secure" TIMEOUT 360)
# The Cyclone DDS tool with the tool certificate reads a secure swarm's map (= map.csv); without
# a certificate, or with another CA's, it reads nothing.
flockmap_add_dds_test(dds_cyclone_secure cyclone_secure.sh 96 ${FLOCKMAP_CYCLONE_READER})
set_property(TEST dds_cyclone_secure APPEND PROPERTY LABELS interop secure)
# (a 2500-step secure run: up to about 4 minutes under load)
set_tests_properties(dds_cyclone_secure PROPERTIES TIMEOUT 420)

# The monitor's live view: its snapshot and --http parser in-process; then the page in headless
# Chromium over a real swarm (flockmap run --http), inside scripts/netns-run like the DDS
# tests. live_view_browser checks that chromium and chromium-driver are installed (scripts/test.sh
# installs them: scripts/deps.sh --tests); live_view requires it.
flockmap_add_test(test_live_snapshot live/test_live_snapshot.cpp flockmap::live_view)
flockmap_add_test(test_checkpoint monitor/test_checkpoint.cpp flockmap::sim)
add_test(NAME live_view_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live/check_browser.sh)
set_tests_properties(live_view_browser PROPERTIES TIMEOUT 60 FIXTURES_SETUP browser LABELS dds)
add_test(NAME live_view
         COMMAND ${FLOCKMAP_NETNS} bash ${CMAKE_CURRENT_SOURCE_DIR}/live/live_view.sh ${FLOCKMAP_BIN}
                 ${PROJECT_SOURCE_DIR} 21 80)
set_tests_properties(live_view PROPERTIES TIMEOUT 300 RESOURCE_LOCK dds LABELS dds
                                          FIXTURES_REQUIRED browser)

# The ThreadSanitizer build (FLOCKMAP_SANITIZE=thread, scripts/build-tsan.sh) builds only what
# these DDS tests need (target tsan_tests) and scripts/test.sh runs them (label tsan), every
# process instrumented; the README's testing section says why these. A lease of 20 s for the
# run that must lose no one: slowed by TSan on a busy machine, a process missed the 4 s one.
if(FLOCKMAP_SANITIZE STREQUAL "thread")
  # DdsBus constructed while a peer already publishes: only TSan can see what it looks for.
  add_executable(bus_construct_race dds/bus_construct_race.cpp)
  target_link_libraries(bus_construct_race PRIVATE flockmap::dds flockmap::wire flockmap::warnings)
  flockmap_add_dds_test(dds_bus_construct_race bus_construct_race.sh 22
                        $<TARGET_FILE:bus_construct_race> 20 200)
  add_custom_target(tsan_tests DEPENDS flockmap flockmap-agent flockmap-leader flockmap-monitor
                                       bus_construct_race)
  set(FLOCKMAP_TSAN_TESTS dds_bus_construct_race dds_run_vs_sim)
  set_property(TEST ${FLOCKMAP_TSAN_TESTS} APPEND PROPERTY LABELS tsan)
  set_tests_properties(${FLOCKMAP_TSAN_TESTS} PROPERTIES TIMEOUT 600)
  set_tests_properties(dds_run_vs_sim PROPERTIES ENVIRONMENT "FLOCKMAP_TEST_DDS_ARGS=--lease 20")
endif()

# ROS 2 (flockmap-monitor --ros2, ros2/README.md): the bytes of each message against its field
# layout written out by hand (test_ros2_cdr); the IDL post-processor's type names against a
# golden list and its refusals (ros2_idl_fixup); readers built with Cyclone DDS from that IDL
# receiving each topic by its ROS 2 name and type beside a swarm, checked against map.csv and
# trajectories.csv (dds_ros2_topics; without Cyclone DDS the reader is not built and it fails,
# saying so).
flockmap_add_test(test_ros2_cdr ros2/test_ros2_cdr.cpp flockmap::ros2)
add_test(NAME ros2_idl_fixup
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros2/idl_fixup.sh ${PROJECT_SOURCE_DIR}
                 ${FLOCKMAP_ROS2_TYPE_NAMES})
set_tests_properties(ros2_idl_fixup PROPERTIES TIMEOUT 120 LABELS unit)
if(FLOCKMAP_CYCLONE_ROS2_READER_BUILT)
  set(FLOCKMAP_CYCLONE_ROS2_READER $<TARGET_FILE:flockmap-cyclone-ros2-reader>)
else()
  set(FLOCKMAP_CYCLONE_ROS2_READER ${CMAKE_BINARY_DIR}/bin/flockmap-cyclone-ros2-reader)
endif()
add_executable(ros2_fastdds_reader ros2/fastdds_ros2_reader.cpp)
target_link_libraries(ros2_fastdds_reader PRIVATE flockmap::ros2_types)
flockmap_add_dds_test(dds_ros2_topics ros2_topics.sh 90 ${FLOCKMAP_CYCLONE_ROS2_READER}
                      $<TARGET_FILE:ros2_fastdds_reader>)
set_property(TEST dds_ros2_topics APPEND PROPERTY LABELS interop)

# The AddressSanitizer + UBSan build (FLOCKMAP_SANITIZE=address, scripts/build-asan.sh) builds
# what the tests of hostile input need (target asan_tests) and scripts/test.sh runs them (label
# asan): scenario files and command lines (test_scenario, cli_bad_input), wire samples
# (test_convert), a hostile peer on the domain (dds_chaos) and bad input to each process
# (dds_process_bad_input), every process instrumented.
if(FLOCKMAP_SANITIZE STREQUAL "address")
  add_custom_target(asan_tests DEPENDS flockmap flockmap-agent flockmap-leader flockmap-monitor
                                       chaos_publisher test_scenario test_convert
                                       test_guarded)
  set(FLOCKMAP_ASAN_TESTS test_scenario test_convert test_guarded cli_bad_input dds_chaos
                          dds_process_bad_input)
  set_property(TEST ${FLOCKMAP_ASAN_TESTS} APPEND PROPERTY LABELS asan)
  set_tests_properties(${FLOCKMAP_ASAN_TESTS} PROPERTIES TIMEOUT 600)
  # The instrumented monitor was not up within the 8 s of hostile samples once in 3 runs at
  # load 10 (it counted none): 20 s, the same samples for longer.
  set_tests_properties(dds_chaos PROPERTIES ENVIRONMENT "FLOCKMAP_TEST_CHAOS_SECONDS=20")
endif()

# The libFuzzer targets, in the same AddressSanitizer build (FLOCKMAP_FUZZ, scripts/
# build-asan.sh; label fuzz): tests/fuzz/CMakeLists.txt.
if(FLOCKMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
