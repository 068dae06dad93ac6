# The service layer on the two real cars' data in GRIPD_SHARED_DIR/data:
# the shipped conf/vw-mqb.conf and conf/toyota-rav4.conf against the real
# DBCs, the VW MQB vectors and the RAV4 recording. Label "data".
if(NOT EXISTS ${GRIPD_SHARED_DIR}/data/README.md)
  message(WARNING "GRIPD_SHARED_DIR=${GRIPD_SHARED_DIR} has no data/: the real-car service tests are not added")
  return()
endif()

add_executable(test_service_realcars test_service_realcars.c)
target_link_libraries(test_service_realcars PRIVATE gripd_lib PkgConfig::CMOCKA)
add_test(NAME test_service_realcars
         COMMAND test_service_realcars ${PROJECT_SOURCE_DIR} ${GRIPD_SHARED_DIR})
set_tests_properties(test_service_realcars PROPERTIES LABELS data TIMEOUT 120)
