# gripd's fuzz targets (docs/fuzzing.md). Each harness is built two ways:
#   fuzz_replay_<name>  a plain program that runs the harness over its committed
#                       corpus (corpus/<name>/): a ctest, label "fuzz", in every build;
#   fuzz_<name>         the libFuzzer program, with -DGRIPD_FUZZ=ON and clang
#                       (scripts/test.sh's fuzz variant, scripts/fuzz.sh).
# The harnesses start from the real DBCs and the shipped configurations.
if(NOT EXISTS ${GRIPD_SHARED_DIR}/data/README.md)
  message(WARNING "GRIPD_SHARED_DIR=${GRIPD_SHARED_DIR} has no data/: the fuzz targets are not built")
  return()
endif()

if(GRIPD_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRIPD_FUZZ=ON needs clang (libFuzzer): configure with CC=clang")
  endif()
  if(NOT GRIPD_SANITIZE)
    message(FATAL_ERROR "GRIPD_FUZZ=ON needs GRIPD_SANITIZE=ON (the targets run under ASan and UBSan)")
  endif()
  # coverage feedback from the whole library, not only from the harnesses
  target_compile_options(gripd_sanitize INTERFACE -fsanitize=fuzzer-no-link)
  target_link_options(gripd_sanitize INTERFACE -fsanitize=fuzzer-no-link)
endif()

add_library(gripd_fuzz_fail STATIC fuzz_fail.c)
target_link_libraries(gripd_fuzz_fail PUBLIC gripd_build)
add_library(gripd_fuzz_common STATIC fuzz_common.c)
target_link_libraries(gripd_fuzz_common PUBLIC gripd_lib gripd_fuzz_fail)
target_compile_definitions(gripd_fuzz_common PRIVATE
  GRIPD_FUZZ_SOURCE="${PROJECT_SOURCE_DIR}" GRIPD_FUZZ_SHARED="${GRIPD_SHARED_DIR}")

# The observer's harness in float as well, from the core's sources alone
# (the core knows nothing of CAN, so it needs nothing else).
if(GRIPD_FUZZ AND GRIPD_REAL STREQUAL "double")
  get_target_property(core_sources gripd_core SOURCES)
  add_library(gripd_fuzz_core_float STATIC ${core_sources})
  target_include_directories(gripd_fuzz_core_float PUBLIC ${PROJECT_SOURCE_DIR}/include/core)
  target_compile_definitions(gripd_fuzz_core_float PUBLIC GRIPD_REAL_FLOAT=1)
  target_link_libraries(gripd_fuzz_core_float PUBLIC gripd_base gripd_build m)
endif()

set(GRIPD_FUZZ_TARGETS dbc config candump service observer codec)
add_custom_target(fuzz_all)
foreach(name ${GRIPD_FUZZ_TARGETS})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.c)
    continue()
  endif()
  if(name STREQUAL "observer")
    set(libs gripd_lib gripd_fuzz_fail)
  else()
    set(libs gripd_fuzz_common)
  endif()
  add_executable(fuzz_replay_${name} fuzz_${name}.c fuzz_replay.c)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${libs})
  add_test(NAME fuzz_replay_${name}
           COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  # its twin, built with one oracle's expectation broken, must report the
  # failure on the same corpus (the harness's abort is the report: sh keeps
  # ctest from seeing the signal)
  add_executable(fuzz_twin_${name} fuzz_${name}.c fuzz_replay.c)
  target_link_libraries(fuzz_twin_${name} PRIVATE ${libs})
  target_compile_definitions(fuzz_twin_${name} PRIVATE GRIPD_FUZZ_TWIN=1)
  add_test(NAME fuzz_twin_${name}_fails
           COMMAND sh -c "\"$1\" \"$2\" 2>&1; true" sh $<TARGET_FILE:fuzz_twin_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_twin_${name}_fails PROPERTIES LABELS fuzz TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "fuzz oracle failed")
  if(GRIPD_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.c)
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all fuzz_${name})
  endif()
endforeach()
if(TARGET gripd_fuzz_core_float AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_observer.c)
  add_executable(fuzz_observer_float fuzz_observer.c)
  target_link_libraries(fuzz_observer_float PRIVATE gripd_fuzz_core_float gripd_fuzz_fail)
  target_compile_options(fuzz_observer_float PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_observer_float PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_observer_float)
endif()
