# Simulation tests of gripsim (label "sim"): the truth against the linear
# single-track model, the Magic Formula, the driver in the ISO 3888-1 lanes,
# the ESP frames, faults, determinism, and a cantools cross-check; in its
# folders gripd against the truth: accuracy/ (the RMSE baselines, the targets,
# the random family) and faults/ (wrong sensors must clear VALID).
add_subdirectory(accuracy)
add_subdirectory(faults)

if(NOT TARGET gripsim_lib)
  return()
endif()

file(GLOB GRIPSIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_*.c)
foreach(src ${GRIPSIM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gripsim_lib PkgConfig::CMOCKA)
  target_compile_definitions(${name} PRIVATE
    GRIPD_SHARED_DIR="${GRIPD_SHARED_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS sim TIMEOUT 300)
endforeach()

# The command line: clear errors, and the same bytes from the same seed.
if(TARGET gripsim)
  add_test(NAME sim_cli_same_bytes COMMAND ${CMAKE_COMMAND} -DGRIPSIM=$<TARGET_FILE:gripsim>
           -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_same_bytes.cmake)
  add_test(NAME sim_cli_list COMMAND gripsim --list)
  set_tests_properties(sim_cli_list PROPERTIES PASS_REGULAR_EXPRESSION
    "chicane60.*chicane80.*chicane-severe.*slalom-wet.*sine-snow.*mu-step.*straight-brake.*circle")
  add_test(NAME sim_cli_unknown_scenario COMMAND gripsim --scenario chicane99)
  set_tests_properties(sim_cli_unknown_scenario PROPERTIES WILL_FAIL TRUE)
  add_test(NAME sim_cli_unknown_scenario_msg COMMAND gripsim --scenario chicane99)
  set_tests_properties(sim_cli_unknown_scenario_msg PROPERTIES PASS_REGULAR_EXPRESSION
    "unknown scenario 'chicane99'; known: chicane60")
  add_test(NAME sim_cli_bad_fault COMMAND gripsim --scenario chicane60 --fault stop:0x0B1:1)
  set_tests_properties(sim_cli_bad_fault PROPERTIES PASS_REGULAR_EXPRESSION "expected stop:ID:T0:DUR")
  # no CAN in this kernel: socket() fails; with CAN (the QEMU guest) the
  # interface does not exist: either way a clear message
  add_test(NAME sim_cli_replay_error COMMAND gripsim --scenario chicane60 --replay nosuchcan0)
  set_tests_properties(sim_cli_replay_error PROPERTIES PASS_REGULAR_EXPRESSION
    "--replay nosuchcan0: (socket\\(PF_CAN\\): Address family not supported|if_nametoindex: No such device)")
  # the random family's options
  add_test(NAME sim_cli_bad_warmup COMMAND gripsim --scenario chicane60 --warmup 5)
  set_tests_properties(sim_cli_bad_warmup PROPERTIES PASS_REGULAR_EXPRESSION "--warmup '5': expected 20 to 600 seconds")
  add_test(NAME sim_cli_bad_mu COMMAND gripsim --scenario ordinary --mu 0)
  set_tests_properties(sim_cli_bad_mu PROPERTIES PASS_REGULAR_EXPRESSION "--mu '0': expected a friction coefficient")
  add_test(NAME sim_cli_bad_glitch COMMAND gripsim --scenario chicane60 --fault glitch:ESP_STR_SWA)
  set_tests_properties(sim_cli_bad_glitch PROPERTIES PASS_REGULAR_EXPRESSION "expected glitch:SIGNAL:T0\\[:VALUE\\]")
  add_test(NAME sim_cli_print_sensors COMMAND gripsim --print-params)
  set_tests_properties(sim_cli_print_sensors PROPERTIES PASS_REGULAR_EXPRESSION
    "\\[Sensors\\]\nYawRateOffset=0.25\n")
  # the dialect before gripd.conf's is refused with its line and the new key
  add_test(NAME sim_cli_old_params COMMAND gripsim --params ${CMAKE_CURRENT_SOURCE_DIR}/params-old-dialect.ini --print-params)
  set_tests_properties(sim_cli_old_params PROPERTIES PASS_REGULAR_EXPRESSION
    "params-old-dialect.ini:3: key 'mass_kg' in \\[vehicle\\]: the old --params dialect: write Mass= in \\[Vehicle\\] \\(kg")
  foreach(t sim_cli_same_bytes sim_cli_list sim_cli_unknown_scenario sim_cli_unknown_scenario_msg
            sim_cli_bad_fault sim_cli_replay_error sim_cli_bad_warmup sim_cli_bad_mu sim_cli_bad_glitch
            sim_cli_print_sensors sim_cli_old_params)
    set_tests_properties(${t} PROPERTIES LABELS sim TIMEOUT 120)
  endforeach()
endif()

# Decode a simulated log with cantools and the project's DBC and find the
# values the simulator sent (needs dbc/gripd.dbc and GRIPD_PYTHON with cantools).
set(GRIPD_DBC ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
if(GRIPD_PYTHON AND TARGET gripsim)
  add_test(NAME sim_cantools_decode
    COMMAND ${GRIPD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cantools_decode.py
            $<TARGET_FILE:gripsim> ${GRIPD_DBC} ${CMAKE_CURRENT_BINARY_DIR}/cantools)
  set_tests_properties(sim_cantools_decode PROPERTIES LABELS "sim;cantools" TIMEOUT 300)
  if(NOT EXISTS ${GRIPD_DBC})
    # until the DBC is merged the test reports itself skipped, not passed
    set_tests_properties(sim_cantools_decode PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()
