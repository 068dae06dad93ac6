# Start-up failure sweep of the DBC parser: fail the N-th allocation of
# dbc_parse_file for every N until it succeeds (reliability.md, after
# SQLite's OOM loops). The sanitize build also proves nothing leaks.
add_executable(test_dbc_alloc_sweep test_dbc_alloc_sweep.c)
target_link_libraries(test_dbc_alloc_sweep PRIVATE gripd_lib)
target_link_options(test_dbc_alloc_sweep PRIVATE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
add_test(NAME test_dbc_alloc_sweep
  COMMAND test_dbc_alloc_sweep ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
set_tests_properties(test_dbc_alloc_sweep PROPERTIES LABELS unit TIMEOUT 60)

# gripd --check on the real cars' configurations with wrong input units (exit
# 3 naming the signal and both units), the bypass, and an output DBC whose
# VALID bit cannot say 0; the unedited files are the twins.
if(TARGET gripd AND EXISTS ${GRIPD_SHARED_DIR}/data/toyota_rav4_2017 AND EXISTS ${GRIPD_SHARED_DIR}/data/vw_mqb)
  add_test(NAME dbc_startup_unit_check
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unit-check.sh $<TARGET_FILE:gripd> ${PROJECT_SOURCE_DIR}
            ${GRIPD_SHARED_DIR}/data)
  set_tests_properties(dbc_startup_unit_check PROPERTIES LABELS daemon TIMEOUT 60
    PASS_REGULAR_EXPRESSION "unit_check: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
endif()
