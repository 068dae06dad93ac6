# Wrong sensors (gripsim --fault stuck/offset/scale/flip/drift) through gripd
# offline (label "sim"): each must clear VALID within its bound and VALID must
# come back after the fault; the clean run must keep VALID; the real RAV4 with
# a wrong yaw-rate unit is caught by the consistency monitor within 0.5 s.
# The whole table (docs/daemon.md) is scripts' work: tests/sim/faults/faults.py --table.
if(NOT GRIPD_PYTHON OR NOT TARGET gripd OR NOT TARGET gripsim)
  return()
endif()
set(faults_args --gripd $<TARGET_FILE:gripd> --gripsim $<TARGET_FILE:gripsim>
    --conf ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf --nominal ${PROJECT_SOURCE_DIR}/tests/sim/accuracy/nominal.conf
    --dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc --check)
set(rav4 ${GRIPD_SHARED_DIR}/data/toyota_rav4_2017)
set(rav4_args)
if(EXISTS ${rav4})
  set(rav4_args --rav4-conf ${PROJECT_SOURCE_DIR}/conf/toyota-rav4.conf
      --rav4-dbc ${rav4}/toyota_new_mc_pt_generated.dbc
      --rav4-log ${rav4}/comma2k19_rav4_2018-08-02_seg40_can0.log)
endif()
add_test(NAME sim_faults_valid COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py ${faults_args} ${rav4_args})
set_tests_properties(sim_faults_valid PROPERTIES LABELS sim TIMEOUT 300
  PASS_REGULAR_EXPRESSION "faults: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# the twin: a wrong steering sign in the "clean" run must be caught
add_test(NAME sim_faults_valid_fail COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/faults.py ${faults_args}
         --clean-fault flip:ESP_STR_SWA:20:5)
set_tests_properties(sim_faults_valid_fail PROPERTIES LABELS sim TIMEOUT 300
  PASS_REGULAR_EXPRESSION "clean circle: [1-9][0-9]* estimate sets without VALID.*faults: FAIL")
