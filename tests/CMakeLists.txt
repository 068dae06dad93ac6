# gripd's tests, in tiers whose names say what runs where:
#   unit/    cmocka, one program per module, in-process (below)
#   replay/  recorded CAN in, estimates out: the goldens, the real cars'
#            logs and data (realcars/, realdata/), cantools' decoding (cantools/)
#   sim/     gripsim against its truth: the simulator, the accuracy baselines
#            (accuracy/), wrong sensors (faults/)
#   system/  the programs as a system: the daemon, its start-up checks
#            (dbc_startup/), installation (deploy/), the docs, the include
#            layers (layers/), the vcan bench and guest (hil/, vcan/)
#   tools/   harnesses that drive the library: fuzzing, mutation, the
#            benchmark smoke test, the allocation audit
# pylib/ is the Python checks' shared helper, not a tier.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# gripd_unit_test(NAME SOURCES...): a cmocka test linked with libgripd, labelled "unit".
function(gripd_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gripd_lib PkgConfig::CMOCKA)
  add_test(NAME ${name} COMMAND ${name})
  # under qemu-user (a cross build) a unit test runs some 50 times slower
  if(CMAKE_CROSSCOMPILING)
    set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 900
      ENVIRONMENT GRIPD_UNDER_EMULATOR=1)
  else()
    set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 120)
  endif()
endfunction()

file(GLOB GRIPD_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(src ${GRIPD_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  gripd_unit_test(${name} ${src})
endforeach()
# the observer's tests against the simulator's truth car
target_link_libraries(test_observer PRIVATE gripsim_openloop)
target_link_libraries(test_observer_learn PRIVATE gripsim_openloop)

add_subdirectory(replay)
add_subdirectory(sim)
# tools before system: tools/alloc defines gripd_alloc_test(), which
# system/daemon's test_alloc_daemon uses
add_subdirectory(tools)
add_subdirectory(system)
