# The mutation campaign (label mutation): real logs — the chicane golden,
# a window of the RAV4 recording, the two VW MQB reproducers — mutated by a
# seeded generator (mutate.py: bit flips, truncations, random and binary
# lines, deleted, duplicated and swapped lines, time jumps either way,
# over-long lines, CRLF and NUL, data lengths), each replayed through
# gripd's offline mode to its end: exit 0, output bounded by input, every
# estimate finite. 300 logs in every variant: about 6 s, 26 s under the
# sanitizers. A longer campaign: mutate.py with a larger --count and another
# --seed (see docs/daemon.md).
if(NOT TARGET gripd OR NOT GRIPD_PYTHON)
  return()
endif()
set(dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
set(bases --base chicane=${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf,${dbc},${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log)
set(rav4 ${GRIPD_SHARED_DIR}/data/toyota_rav4_2017)
if(EXISTS ${rav4})
  list(APPEND bases --base rav4=${PROJECT_SOURCE_DIR}/conf/toyota-rav4.conf,${rav4}/toyota_new_mc_pt_generated.dbc,${rav4}/comma2k19_rav4_2018-08-02_seg40_can0.log)
endif()
set(vw_dbc ${GRIPD_SHARED_DIR}/data/vw_mqb/vw_mqb.dbc)
if(EXISTS ${vw_dbc})
  foreach(log vw-mqb-day-gap vw-mqb-time-backwards)
    list(APPEND bases --base ${log}=${PROJECT_SOURCE_DIR}/conf/vw-mqb.conf,${vw_dbc},${PROJECT_SOURCE_DIR}/tests/system/daemon/data/${log}.log)
  endforeach()
endif()
set(count 300)
add_test(NAME mutation_campaign
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mutate.py --gripd $<TARGET_FILE:gripd>
          --dbc-out ${dbc} ${bases} --count ${count} --seed 12)
set_tests_properties(mutation_campaign PROPERTIES LABELS "mutation;daemon" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "mutate: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
# Its twin: with no room for output (K = C = 0) each of five chicane mutants
# (every one of which writes estimates) must fail the bound.
add_test(NAME mutation_campaign_bound_fail
  COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mutate.py --gripd $<TARGET_FILE:gripd>
          --dbc-out ${dbc} --base chicane=${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf,${dbc},${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log
          --count 5 --seed 12 --k 0 --c 0)
set_tests_properties(mutation_campaign_bound_fail PROPERTIES LABELS "mutation;daemon" TIMEOUT 120
  PASS_REGULAR_EXPRESSION "mutate: FAIL: 5 of 5 logs")
