# bench_ukf: the generic UKF's cost per step on a toy 8-state model (not a
# timed test; the smoke test only checks that it runs).  Instruction count:
#   valgrind --tool=callgrind --toggle-collect=bench_steps tests/tools/bench/bench_ukf --count 1000
# (Ir / 1000 = instructions per predict + update).
add_executable(bench_ukf bench_ukf.c)
target_link_libraries(bench_ukf PRIVATE gripd_lib)
add_test(NAME bench_ukf_smoke COMMAND bench_ukf 200)
set_tests_properties(bench_ukf_smoke PROPERTIES LABELS bench TIMEOUT 60)

# test_twin: gripd-bench's plain twin is the same filter as observer_step on
# the bench's inputs (beta, forces, mu within stated tolerances).  The twin is
# double in both builds; the float build's gripd is compared with it too.
add_executable(test_twin test_twin.c)
target_link_libraries(test_twin PRIVATE gripd_twin)
add_test(NAME test_twin COMMAND test_twin)
set_tests_properties(test_twin PROPERTIES LABELS bench TIMEOUT 120
  PASS_REGULAR_EXPRESSION "test_twin: PASS")
# the twin with 1 % stiffer rear tyres: the comparison must notice
add_test(NAME test_twin_fail COMMAND test_twin --perturb)
set_tests_properties(test_twin_fail PROPERTIES LABELS bench TIMEOUT 120
  PASS_REGULAR_EXPRESSION "test_twin: FAIL")
