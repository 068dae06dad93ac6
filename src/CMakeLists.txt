# libgripd: the one static library that the daemon, the simulator and the tests link.
#   core/    estimator core (la_, ukf_, vehicle_, observer_): no CAN, no files, no clocks;
#            built in GRIPD_REAL (double or float)
#   can/     CAN side (dbc_, codec_, e2e_, candump_, canio_): knows nothing of vehicles
#   service/ what the daemon wires together (config_, supervision, ...)
file(GLOB GRIPD_BASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/base/*.c)
file(GLOB GRIPD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.c)
file(GLOB GRIPD_CAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/can/*.c)
file(GLOB GRIPD_SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*.c)

add_library(gripd_lib STATIC ${GRIPD_BASE_SOURCES} ${GRIPD_CORE_SOURCES} ${GRIPD_CAN_SOURCES} ${GRIPD_SERVICE_SOURCES})
set_target_properties(gripd_lib PROPERTIES OUTPUT_NAME gripd)
target_include_directories(gripd_lib PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(gripd_lib PUBLIC gripd_build m)
if(GRIPD_REAL STREQUAL "float")
  target_compile_definitions(gripd_lib PUBLIC GRIPD_REAL_FLOAT=1)
endif()
target_compile_definitions(gripd_lib PUBLIC GRIPD_VERSION="${PROJECT_VERSION}")

# Programs built on the library, each added when its source is present.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()
