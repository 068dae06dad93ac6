# gripd's tests, in three tiers: unit (tests/unit), replay against committed
# expectations (tests/replay) and simulation against truth (tests/sim), plus
# the special harnesses (allocation audit, cantools cross-checks, vcan bench).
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
target_link_libraries(test_observer PRIVATE gripsim_lib)
target_link_libraries(test_observer_learn PRIVATE gripsim_lib)

file(GLOB GRIPD_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${GRIPD_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
