# bench_ukf: the generic UKF's cost per step on a toy 8-state model (not a
# timed test; the smoke test only checks that it runs).  Instruction count:
#   valgrind --tool=callgrind --toggle-collect=bench_steps tests/tools/bench/bench_ukf --count 1000
# (Ir / 1000 = instructions per predict + update).
add_executable(bench_ukf bench_ukf.c)
target_link_libraries(bench_ukf PRIVATE gripd_lib)
add_test(NAME bench_ukf_smoke COMMAND bench_ukf 200)
set_tests_properties(bench_ukf_smoke PROPERTIES LABELS bench TIMEOUT 60)
