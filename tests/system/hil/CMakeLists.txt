# The hardware-in-the-loop bench on vcan (label vcan): gripsim plays the ESP
# in real time, gripd runs as its own process on the bus with its own
# configuration, hil_recorder listens. On the host when it has vcan0, else in
# the QEMU guest of tests/system/vcan/guest.sh; the recorded logs come back through
# the console and are judged here on the host (hil_check.py, cantools).
#
# Every program the bench runs is built static here (the guest has no shared
# libraries) from the same sources as the normal targets, without the
# sanitizers (they do not link statically) but with the warnings.
option(GRIPD_HIL "Build and run the vcan hardware-in-the-loop bench (heavy: scripts/test.sh runs it in one variant)" ON)
if(NOT GRIPD_HIL)
  return()
endif()
if(NOT TARGET gripd OR NOT TARGET gripsim)
  message(WARNING "tests/system/hil: gripd or gripsim is not built: the bench is not added")
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/system/vcan/GripdGuest.cmake)

# hil_static_flags(TARGET): what a static bench program compiles with.
function(hil_static_flags t)
  target_link_libraries(${t} PRIVATE gripd_warnings)
  target_compile_definitions(${t} PRIVATE _GNU_SOURCE)
  target_link_options(${t} PRIVATE -static)
endfunction()

# hil_sources(TARGET VAR): TARGET's sources with absolute paths (a target
# lists them relative to its own folder).
function(hil_sources t var)
  get_target_property(srcs ${t} SOURCES)
  get_target_property(dir ${t} SOURCE_DIR)
  set(out "")
  foreach(s IN LISTS srcs)
    if(NOT IS_ABSOLUTE "${s}")
      set(s ${dir}/${s})
    endif()
    list(APPEND out ${s})
  endforeach()
  set(${var} ${out} PARENT_SCOPE)
endfunction()

# libgripd again, static-link ready (the same sources and definitions; the
# layers' rule is checked by the normal targets, tests/system/layers).
set(lib_sources "")
set(lib_includes "")
foreach(layer base core can service)
  hil_sources(gripd_${layer} layer_sources)
  list(APPEND lib_sources ${layer_sources})
  list(APPEND lib_includes ${PROJECT_SOURCE_DIR}/include/${layer})
endforeach()
add_library(hil_gripd_lib STATIC ${lib_sources})
target_include_directories(hil_gripd_lib PUBLIC ${lib_includes})
target_link_libraries(hil_gripd_lib PUBLIC gripd_warnings m)
target_compile_definitions(hil_gripd_lib PUBLIC _GNU_SOURCE GRIPD_VERSION="${PROJECT_VERSION}")
if(GRIPD_REAL STREQUAL "float")
  target_compile_definitions(hil_gripd_lib PUBLIC GRIPD_REAL_FLOAT=1)
endif()

# gripd, static.
hil_sources(gripd_daemon daemon_sources)
get_target_property(daemon_defs gripd_daemon COMPILE_DEFINITIONS)
add_executable(hil_gripd ${daemon_sources} ${PROJECT_SOURCE_DIR}/src/daemon/main.c)
target_include_directories(hil_gripd PRIVATE ${PROJECT_SOURCE_DIR}/src/daemon)
target_compile_definitions(hil_gripd PRIVATE ${daemon_defs})
target_link_libraries(hil_gripd PRIVATE hil_gripd_lib)
hil_static_flags(hil_gripd)

# gripsim, static.
hil_sources(gripsim_lib sim_sources)
get_target_property(sim_defs gripsim_lib COMPILE_DEFINITIONS)
add_executable(hil_gripsim ${sim_sources} ${PROJECT_SOURCE_DIR}/sim/gripsim.c)
target_include_directories(hil_gripsim PRIVATE ${PROJECT_SOURCE_DIR}/sim)
target_compile_definitions(hil_gripsim PRIVATE ${sim_defs})
target_link_libraries(hil_gripsim PRIVATE hil_gripd_lib)
hil_static_flags(hil_gripsim)

# The recorder (no library) and the player (the project's candump reader).
add_executable(hil_recorder hil_recorder.c hil_can.c)
hil_static_flags(hil_recorder)
add_executable(hil_player hil_player.c hil_can.c)
target_link_libraries(hil_player PRIVATE hil_gripd_lib)
hil_static_flags(hil_player)

set(here ${CMAKE_CURRENT_SOURCE_DIR})

# The recorder's own checks, no CAN needed: usage errors and the clear
# failure where the kernel has no CAN (or there is no such interface).
add_test(NAME hil_recorder_usage COMMAND hil_recorder -t nonsense)
set_tests_properties(hil_recorder_usage PROPERTIES LABELS unit TIMEOUT 20
  PASS_REGULAR_EXPRESSION "-t 'nonsense': not a CAN id")
add_test(NAME hil_recorder_no_iface COMMAND hil_recorder -i gripdnosuch0 -d 1)
set_tests_properties(hil_recorder_no_iface PROPERTIES LABELS unit TIMEOUT 20
  PASS_REGULAR_EXPRESSION "hil_recorder: (socket\\(PF_CAN, SOCK_RAW, CAN_RAW\\): Address family not supported|interface gripdnosuch0: No such device)")

if(NOT GRIPD_PYTHON)
  message(STATUS "tests/system/hil: GRIPD_PYTHON is not set (cantools decodes the estimates): the vcan bench is not added")
  return()
endif()

# The bench: four runs of the paper's chicane (nominal; ESP_WHEEL_SPEEDS
# stops for 1 s; ESP_WHEEL_SPEEDS with bad CRCs for 1 s; bus-off for 1 s).
add_test(NAME hil_bench
  COMMAND ${here}/hil-test.sh
    --guest ${PROJECT_SOURCE_DIR}/tests/system/vcan/guest.sh --cache ${GRIPD_GUEST_CACHE}
    --python ${GRIPD_PYTHON} --work ${CMAKE_CURRENT_BINARY_DIR}/bench
    --gripd $<TARGET_FILE:hil_gripd> --gripsim $<TARGET_FILE:hil_gripsim>
    --recorder $<TARGET_FILE:hil_recorder> --player $<TARGET_FILE:hil_player>
    --conf ${here}/gripd-hil.conf --dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
set_tests_properties(hil_bench PROPERTIES LABELS vcan TIMEOUT 900
  PASS_REGULAR_EXPRESSION "hil-test: PASS" FAIL_REGULAR_EXPRESSION "hil-test: FAIL")
set_tests_properties(hil_bench PROPERTIES FIXTURES_SETUP hil_console)

# The judge must fail a damaged bench: the console of hil_bench with one
# run's recorded log damaged at a time (an estimate frame gone, a bad CRC,
# beta off, VALID on stale inputs and on heartbeats, a foreign ESP frame).
add_test(NAME hil_check_mutants
  COMMAND ${GRIPD_PYTHON} ${here}/hil_mutate.py --console ${CMAKE_CURRENT_BINARY_DIR}/bench/console.log
    --work ${CMAKE_CURRENT_BINARY_DIR}/mutants --
    --dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc --gripsim $<TARGET_FILE:hil_gripsim>
    --gripd $<TARGET_FILE:hil_gripd> --conf ${here}/gripd-hil.conf)
set_tests_properties(hil_check_mutants PROPERTIES LABELS vcan TIMEOUT 300 FIXTURES_REQUIRED hil_console
  PASS_REGULAR_EXPRESSION "6 of 6 damaged benches failed as they must")
