# Accuracy regression (label accuracy): the paper's chicane (gripsim
# chicane60) through gripd's offline mode with the nominal parameters of
# tests/sim/accuracy/nominal.conf; fails when any RMSE grows by more than 10 %
# over the committed baseline of this build's scalar type
# (baseline-double.txt, baseline-float.txt; regenerate with
# scripts/evaluate.sh --baseline and review the diff like a golden output).
# Needs cantools (GRIPD_PYTHON) to decode the estimate frames.
if(NOT GRIPD_PYTHON OR NOT TARGET gripd OR NOT TARGET gripsim)
  return()
endif()

set(acc_args
  --gripd $<TARGET_FILE:gripd> --gripsim $<TARGET_FILE:gripsim>
  --dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc
  --base-conf ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf
  --nominal ${CMAKE_CURRENT_SOURCE_DIR}/nominal.conf
  --scenario chicane60
  --baseline ${CMAKE_CURRENT_SOURCE_DIR}/baseline-${GRIPD_REAL}.txt)

add_test(NAME accuracy_chicane
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/evaluate.py check ${acc_args})

# The check must be able to fail: a deliberately worse configuration (front
# cornering stiffness configured 40 % low) must be reported as grown RMSEs.
add_test(NAME accuracy_chicane_detects_worse
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/evaluate.py check ${acc_args}
          --set Vehicle.CorneringStiffnessFront=35000)
set_tests_properties(accuracy_chicane_detects_worse PROPERTIES
  PASS_REGULAR_EXPRESSION "RMSE\\(s\\) grew by more than 10 % over [^:]*: [a-z0-9_ ]*fy1[12]_rmse")

# Every scenario's accuracy targets: none recorded as met in
# targets-<real>.txt may be missed now.
set(tgt_args
  --gripd $<TARGET_FILE:gripd> --gripsim $<TARGET_FILE:gripsim>
  --dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc
  --base-conf ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf
  --nominal ${CMAKE_CURRENT_SOURCE_DIR}/nominal.conf
  --baseline ${CMAKE_CURRENT_SOURCE_DIR}/targets-${GRIPD_REAL}.txt)
add_test(NAME accuracy_targets
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/evaluate.py targets ${tgt_args})
# ... and it must be able to fail: an observer that declares mu observable
# whatever its sd (MuObservableMaxSD=2) claims it on the straight road
add_test(NAME accuracy_targets_detect_worse
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/evaluate.py targets ${tgt_args}
          --set Tuning.MuObservableMaxSD=2)
set_tests_properties(accuracy_targets_detect_worse PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL straight-brake: mu declared unobservable >= 90 % of the time")

# The evaluation's own arithmetic (RMSE windows, the mu times, the chi-square
# band, the configuration overrides) on synthetic series.
add_test(NAME accuracy_metrics
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_evaluate.py)

set_tests_properties(accuracy_chicane accuracy_chicane_detects_worse accuracy_metrics
  accuracy_targets accuracy_targets_detect_worse
  PROPERTIES LABELS accuracy TIMEOUT 120)

# A small random family of cars (tests/sim/accuracy/family.py): 8 cars,
# each with its user's configuration off by random amounts and its own sensor
# offsets, a subset of the scenarios, cold and warm (and warm from a state
# file when gripd's offline mode has --state). Fails when a median or 90th
# percentile over the family got worse by more than the margin (10 % plus
# an absolute one per figure) over targets-family-<real>.txt; regenerate
# with scripts/family.sh --write after a change of the estimator and review
# the diff.
set(fam_args
  --gripd $<TARGET_FILE:gripd> --gripsim $<TARGET_FILE:gripsim>
  --dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc
  --base-conf ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf
  --nominal ${CMAKE_CURRENT_SOURCE_DIR}/nominal.conf
  --cars 8 --seed 11 --workers 2
  --scenarios ordinary-dry chicane60 sine-snow mu-step chicane60-glitch
  --targets ${CMAKE_CURRENT_SOURCE_DIR}/targets-family-${GRIPD_REAL}.txt)
add_test(NAME accuracy_family
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/family.py check ${fam_args})
# ... and it must be able to fail: every car's front cornering stiffness
# configured 40 % low
add_test(NAME accuracy_family_detects_worse
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/family.py check ${fam_args}
          --scale Vehicle.CorneringStiffnessFront=0.6)
set_tests_properties(accuracy_family_detects_worse PROPERTIES
  PASS_REGULAR_EXPRESSION "family: [0-9]+ figure\\(s\\) worse than targets-family-[a-z]+\\.txt: [^ ]*/[a-z_]+")
set_tests_properties(accuracy_family accuracy_family_detects_worse PROPERTIES
  LABELS accuracy TIMEOUT 600 RUN_SERIAL TRUE)
# family.py's own arithmetic: the cars reproducible and in their ranges.
add_test(NAME accuracy_family_draw
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/family_selftest.py)
set_tests_properties(accuracy_family_draw PROPERTIES LABELS accuracy TIMEOUT 60)
