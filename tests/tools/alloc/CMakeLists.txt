# The allocation audit: test programs whose every call to the C allocator
# (malloc, calloc, realloc, free, posix_memalign, aligned_alloc) from gripd's
# code is counted, through the linker's --wrap (alloc_count.c explains what
# that covers, and why it holds in the sanitizer build too).
#
# To add a test: drop tests/tools/alloc/test_alloc_<what>.c here (picked up
# automatically), or call gripd_alloc_test(name src...) below.  In the test,
# #include "alloc_count.h", alloc_count_reset() after start-up, run, then
# assert alloc_count_total() == 0.
add_library(gripd_alloc_count STATIC alloc_count.c)
target_link_libraries(gripd_alloc_count PRIVATE gripd_build)
target_include_directories(gripd_alloc_count PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

set(GRIPD_ALLOC_WRAPPED malloc calloc realloc free posix_memalign aligned_alloc)

# gripd_alloc_test(NAME SOURCES...): a cmocka test linked with libgripd and the
# allocation counter, labelled "alloc".
function(gripd_alloc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gripd_lib gripd_alloc_count PkgConfig::CMOCKA)
  foreach(fn ${GRIPD_ALLOC_WRAPPED})
    target_link_options(${name} PRIVATE "LINKER:--wrap=${fn}")
  endforeach()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS alloc TIMEOUT 120)
endfunction()

file(GLOB GRIPD_ALLOC_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_alloc_*.c)
foreach(src ${GRIPD_ALLOC_TESTS})
  get_filename_component(name ${src} NAME_WE)
  gripd_alloc_test(${name} ${src})
endforeach()
# the observer's audit drives the simulator's truth car
target_link_libraries(test_alloc_observer PRIVATE gripsim_openloop)

# The audit's _fail twin: with an allocation injected into the audited loop
# the UKF audit must report it and fail.
add_test(NAME test_alloc_ukf_fail COMMAND test_alloc_ukf)
set_tests_properties(test_alloc_ukf_fail PROPERTIES LABELS alloc TIMEOUT 120
  ENVIRONMENT GRIPD_ALLOC_INJECT=1
  PASS_REGULAR_EXPRESSION "FAILED  \\] test_ukf_steps_allocate_nothing")
