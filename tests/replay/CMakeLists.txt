# The replay tier (label replay): candump logs in, estimate frames out.
#   golden     committed logs (*.log) against committed expectations
#              (*.expected, *.float.expected for the float build), byte for
#              byte; regenerate with tests/replay/regenerate.sh BUILD-DIR
#   rav4       the real Toyota RAV4 recording against its independent decodings
#   vw_mqb     the real VW MQB frames through the E2E checks
#   sim        a gripsim chicane, frames decoded by cantools against the filter
# and in its folders: cantools/ (gripd's DBC parser and codec against
# cantools), realcars/ (the service on the real cars' data), realdata/ (unit
# programs again over the real-car data).
add_subdirectory(cantools)
add_subdirectory(realcars)
add_subdirectory(realdata)

if(NOT TARGET gripd)
  return()
endif()
set(here ${CMAKE_CURRENT_SOURCE_DIR})
set(dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
set(sim_conf ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf)
if(NOT EXISTS ${sim_conf})
  message(WARNING "conf/gripd-sim.conf is missing: the replay tests are not added")
  return()
endif()

if(GRIPD_REAL STREQUAL "float")
  set(suffix float.expected)
else()
  set(suffix expected)
endif()
file(GLOB golden_logs CONFIGURE_DEPENDS ${here}/*.log)
foreach(log ${golden_logs})
  get_filename_component(name ${log} NAME_WE)
  get_filename_component(dir ${log} DIRECTORY)
  add_test(NAME replay_golden_${name}
    COMMAND ${here}/golden.sh $<TARGET_FILE:gripd> ${sim_conf} ${log} ${dir}/${name}.${suffix}
            --dbc-input ${dbc} --dbc-output ${dbc})
  set_tests_properties(replay_golden_${name} PROPERTIES LABELS replay TIMEOUT 120
    PASS_REGULAR_EXPRESSION "PASS: stdin" FAIL_REGULAR_EXPRESSION "FAIL")
endforeach()

if(NOT GRIPD_PYTHON)
  return()
endif()

set(rav4 ${GRIPD_SHARED_DIR}/data/toyota_rav4_2017)
if(EXISTS ${rav4} AND EXISTS ${PROJECT_SOURCE_DIR}/conf/toyota-rav4.conf)
  add_test(NAME replay_rav4
    COMMAND ${GRIPD_PYTHON} ${here}/rav4_check.py $<TARGET_FILE:gripd>
            ${PROJECT_SOURCE_DIR}/conf/toyota-rav4.conf ${rav4}/toyota_new_mc_pt_generated.dbc ${dbc} ${rav4})
  set_tests_properties(replay_rav4 PROPERTIES LABELS "replay;cantools" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "rav4_check: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
else()
  message(WARNING "no ${rav4} or conf/toyota-rav4.conf: replay_rav4 is not added")
endif()

set(vw ${GRIPD_SHARED_DIR}/data/vw_mqb)
if(EXISTS ${vw} AND EXISTS ${PROJECT_SOURCE_DIR}/conf/vw-mqb.conf)
  add_test(NAME replay_vw_mqb_e2e
    COMMAND ${GRIPD_PYTHON} ${here}/vw_check.py $<TARGET_FILE:gripd>
            ${PROJECT_SOURCE_DIR}/conf/vw-mqb.conf ${vw}/vw_mqb.dbc ${dbc} ${vw}/vw_mqb_crc_test_vectors.txt)
  set_tests_properties(replay_vw_mqb_e2e PROPERTIES LABELS replay TIMEOUT 120
    PASS_REGULAR_EXPRESSION "vw_check: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
else()
  message(WARNING "no ${vw} or conf/vw-mqb.conf: replay_vw_mqb_e2e is not added")
endif()

if(TARGET gripsim)
  add_test(NAME replay_sim_chicane60
    COMMAND ${GRIPD_PYTHON} ${here}/sim_check.py $<TARGET_FILE:gripsim> $<TARGET_FILE:gripd>
            ${sim_conf} ${dbc} chicane60)
  set_tests_properties(replay_sim_chicane60 PROPERTIES LABELS "replay;cantools" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "sim_check: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
endif()
