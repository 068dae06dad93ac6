# Programs on the estimator core: the example of embedding the observer and
# the benchmark of one observer step, both driven by the simulator's car
# open loop (sim/sim_openloop.h).  The benchmark's plain twin of the filter
# and its inputs are a small library, which test_twin links too.
add_executable(gripd-example example.c)
target_link_libraries(gripd-example PRIVATE gripsim_openloop gripd_version)

add_library(gripd_twin STATIC twin.c bench_inputs.c)
target_include_directories(gripd_twin PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gripd_twin PUBLIC gripsim_openloop m)

add_executable(gripd-bench bench.c)
target_link_libraries(gripd-bench PRIVATE gripd_twin gripd_version)

# gripd-bench's inputs and estimates as CSV, for scripts/bench_filterpy.py
add_executable(gripd-bench-dump bench_dump.c)
target_link_libraries(gripd-bench-dump PRIVATE gripd_twin)

install(TARGETS gripd-example gripd-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
