# gripsim: the truth vehicle and its ESP traffic. The simulator's modules are
# a static library (plain double, not gd_real) that the tests link too; the
# gripsim program is its command line.

# gripd's DBC built into the program, so that gripsim needs no file to run
# (--dbc FILE reads another). Regenerated when dbc/gripd.dbc changes.
set(GRIPSIM_DBC ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
set(GRIPSIM_DBC_C ${CMAKE_CURRENT_BINARY_DIR}/sim_dbc_text.c)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GRIPSIM_DBC})
file(READ ${GRIPSIM_DBC} dbc_hex HEX)
string(LENGTH "${dbc_hex}" dbc_hex_len)
math(EXPR dbc_len "${dbc_hex_len} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," dbc_bytes "${dbc_hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" dbc_bytes "${dbc_bytes}")
file(WRITE ${GRIPSIM_DBC_C}.tmp
  "/* Generated from dbc/gripd.dbc by sim/CMakeLists.txt: do not edit. */\n"
  "#include \"sim_dbc_text.h\"\n"
  "const char sim_dbc_text[] = {\n${dbc_bytes}0};\n"
  "const size_t sim_dbc_text_len = ${dbc_len};\n")
file(COPY_FILE ${GRIPSIM_DBC_C}.tmp ${GRIPSIM_DBC_C} ONLY_IF_DIFFERENT)

add_library(gripsim_lib STATIC
  sim_driver.c
  sim_esp.c
  sim_fault.c
  sim_output.c
  sim_path.c
  sim_replay.c
  sim_rng.c
  sim_road.c
  sim_run.c
  sim_scenario.c
  sim_sensor.c
  sim_truth.c
  sim_truthfile.c
  sim_tyre.c
  sim_vehicle.c
  ${GRIPSIM_DBC_C})
set_target_properties(gripsim_lib PROPERTIES OUTPUT_NAME gripsim)
target_include_directories(gripsim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The simulator speaks CAN (dbc_, codec_, e2e_, candump_) and reads its truth
# file with the base's ini_ and the service's time spans (config_parse_timespan,
# sim_truthfile.c); its vehicle is its own, it calls nothing of the core.
target_link_libraries(gripsim_lib PUBLIC gripd_service gripd_can gripd_base gripd_build m)
target_compile_definitions(gripsim_lib PUBLIC
  GRIPSIM_TRUTH_INI="${CMAKE_CURRENT_SOURCE_DIR}/truth.ini"
  GRIPSIM_DBC_FILE="${GRIPSIM_DBC}")

# The simulator's car driven open loop, its sensors read into the core's
# observer_sample: the truth of the unit tests, the example and the benchmark.
# Apart from the simulator's library because it alone reaches the core.
add_library(gripsim_openloop STATIC sim_openloop.c)
target_link_libraries(gripsim_openloop PUBLIC gripsim_lib gripd_core)

add_executable(gripsim gripsim.c)
target_link_libraries(gripsim PRIVATE gripsim_lib gripd_version)
install(TARGETS gripsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
