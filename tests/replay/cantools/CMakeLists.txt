# Cross-checks of gripd's DBC parser and codec against cantools (added when
# GRIPD_PYTHON names a Python with cantools).
add_executable(dbc-dump dbc-dump.c)
target_link_libraries(dbc-dump PRIVATE gripd_lib)

if(GRIPD_PYTHON)
  # The real-car DBCs live in shared/ beside the clone; a worktree under
  # wt/<name>/ finds it one level further up.
  set(gripd_shared_data ${GRIPD_SHARED_DIR}/data)
  if(NOT EXISTS ${gripd_shared_data}/vw_mqb/vw_mqb.dbc AND
     EXISTS ${PROJECT_SOURCE_DIR}/../../shared/data/vw_mqb/vw_mqb.dbc)
    get_filename_component(gripd_shared_data ${PROJECT_SOURCE_DIR}/../../shared/data ABSOLUTE)
  endif()

  add_test(NAME cantools_codec_gripd
    COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare.py $<TARGET_FILE:dbc-dump>
      ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc ${CMAKE_CURRENT_SOURCE_DIR}/kinds.dbc)
  # Skipped (exit 77, shown by ctest) when shared/data is not there.
  # Also every real frame: the RAV4 recording and the VW test vectors.
  set(vw ${gripd_shared_data}/vw_mqb)
  set(rav4 ${gripd_shared_data}/toyota_rav4_2017)
  add_test(NAME cantools_codec_real_cars
    COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare.py --skip-missing
      --frames ${vw}/vw_mqb.dbc=${vw}/vw_mqb_crc_test_vectors.txt
      --frames ${rav4}/toyota_new_mc_pt_generated.dbc=${rav4}/comma2k19_rav4_2018-08-02_seg40_can0.log
      $<TARGET_FILE:dbc-dump> ${vw}/vw_mqb.dbc ${rav4}/toyota_new_mc_pt_generated.dbc)
  add_test(NAME cantools_loads_gripd_dbc
    COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/load_clean.py ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
  set_tests_properties(cantools_codec_gripd cantools_codec_real_cars cantools_loads_gripd_dbc
    PROPERTIES LABELS cantools TIMEOUT 300)
  set_tests_properties(cantools_codec_real_cars PROPERTIES SKIP_RETURN_CODE 77)
endif()
