# Programs on libgripd: the example (the README's main job for now) and the
# benchmark of one observer step.
add_executable(gripd-example example.c)
target_link_libraries(gripd-example PRIVATE gripd_lib gripsim_lib)

add_executable(gripd-bench bench.c)
target_link_libraries(gripd-bench PRIVATE gripd_lib gripsim_lib)

install(TARGETS gripd-example gripd-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
