# Programs on the estimator core alone: the example of embedding the
# observer, and the benchmark of one observer step.
add_executable(gripd-example example.c)
target_link_libraries(gripd-example PRIVATE gripd_core gripd_version)

add_executable(gripd-bench bench.c)
target_link_libraries(gripd-bench PRIVATE gripd_core gripd_version)

install(TARGETS gripd-example gripd-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
