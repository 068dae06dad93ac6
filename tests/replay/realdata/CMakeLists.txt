# Unit tests run again over the real-car data in GRIPD_SHARED_DIR/data (the
# same executables, given the folder as their argument): label "data".
if(NOT EXISTS ${GRIPD_SHARED_DIR}/data/README.md)
  message(WARNING "GRIPD_SHARED_DIR=${GRIPD_SHARED_DIR} has no data/: the real-car data tests are not added")
  return()
endif()

foreach(t test_candump test_e2e test_codec)
  if(TARGET ${t})
    add_test(NAME ${t}_realdata COMMAND ${t} ${GRIPD_SHARED_DIR})
    set_tests_properties(${t}_realdata PROPERTIES LABELS data TIMEOUT 120)
  endif()
endforeach()
