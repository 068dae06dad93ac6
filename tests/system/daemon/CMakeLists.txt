# The daemon's own tests (labels daemon, replay):
#   - its helpers in-process (cmocka): sd_notify;
#   - the gripd program: command line, and bad input of every kind, each with
#     the exact message and the exit status (expect.sh also fails on a hang
#     or a sanitizer report);
#   - the no-allocation proof of the steady loop (alloc_offline).
# The real cars and the golden replays are in tests/replay.
if(NOT TARGET gripd_daemon)
  return()
endif()

add_executable(test_notify test_notify.c)
target_link_libraries(test_notify PRIVATE gripd_daemon PkgConfig::CMOCKA)
add_test(NAME daemon_notify COMMAND test_notify)
set_tests_properties(daemon_notify PROPERTIES LABELS daemon TIMEOUT 60)

set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(gripd $<TARGET_FILE:gripd>)

# gripd_expect(NAME name RC n [MATCH re...] [NO_MATCH re...] [STDIN file] ARGS gripd-args...)
function(gripd_expect)
  cmake_parse_arguments(PARSE_ARGV 0 E "" "NAME;RC;STDIN" "MATCH;NO_MATCH;ARGS")
  set(cmd ${expect} --rc ${E_RC})
  foreach(m IN LISTS E_MATCH)
    list(APPEND cmd --match "${m}")
  endforeach()
  foreach(m IN LISTS E_NO_MATCH)
    list(APPEND cmd --no-match "${m}")
  endforeach()
  if(E_STDIN)
    list(APPEND cmd --stdin ${E_STDIN})
  endif()
  add_test(NAME ${E_NAME} COMMAND ${cmd} -- ${gripd} ${E_ARGS} WORKING_DIRECTORY ${data})
  set_tests_properties(${E_NAME} PROPERTIES LABELS daemon TIMEOUT 90)
endfunction()

# Command line.
gripd_expect(NAME gripd_help RC 0 ARGS --help
  MATCH "^Usage: gripd \\[OPTION\\]" "--input LOG\\|-" "^Exit status: 0 stopped or input ended, 1 runtime failure, 2 usage,")
gripd_expect(NAME gripd_version RC 0 ARGS --version MATCH "^gripd ${PROJECT_VERSION}$")
gripd_expect(NAME gripd_bad_option RC 2 ARGS --frobnicate
  MATCH "^gripd: unknown option '--frobnicate'$" "^Try 'gripd --help'.$")
gripd_expect(NAME gripd_missing_argument RC 2 ARGS --config
  MATCH "^gripd: option '--config' needs an argument$")
gripd_expect(NAME gripd_stray_argument RC 2 ARGS extra
  MATCH "^gripd: unexpected argument 'extra'$")
gripd_expect(NAME gripd_output_without_input RC 2 ARGS --output x.log
  MATCH "^gripd: --output is for offline mode: it needs --input$")
gripd_expect(NAME gripd_config_missing RC 3 ARGS --config no-such.conf --check
  MATCH "^<3>gripd: configuration error: no-such.conf: cannot open: No such file or directory$")
gripd_expect(NAME gripd_config_bad_section RC 3 ARGS --config bad-section.conf --check
  MATCH "^<3>gripd: configuration error: bad-section.conf:2:11: expected '\\]' to close the section header$")

set(sim_conf ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf)
if(NOT EXISTS ${sim_conf})
  message(WARNING "conf/gripd-sim.conf is missing: gripd's bad-input tests are not added")
  return()
endif()
set(dbc ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc)
set(sim --config ${sim_conf} --dbc-input ${dbc} --dbc-output ${dbc})

# Configurations made from the shipped one: an unknown key at its end, a
# trigger no [Message] section names.
file(READ ${sim_conf} sim_text)
string(REGEX MATCHALL "\n" nl "${sim_text}")
list(LENGTH nl sim_lines)
math(EXPR bogus_line "${sim_lines} + 3")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/unknown-key.conf "${sim_text}\n[Estimator]\nBogus=1\n")
string(REPLACE "Trigger=ESP_DYNAMICS" "Trigger=ESP_NONE" nt_text "${sim_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/no-trigger.conf "${nt_text}")
gripd_expect(NAME gripd_config_unknown_key RC 3
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/unknown-key.conf --dbc-input ${dbc} --dbc-output ${dbc} --check
  MATCH "^<3>gripd: configuration error: [^ ]*/unknown-key.conf:${bogus_line}: unknown key 'Bogus' in \\[Estimator\\]$")
gripd_expect(NAME gripd_config_no_trigger RC 3
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/no-trigger.conf --dbc-input ${dbc} --dbc-output ${dbc} --check
  MATCH "^<3>gripd: configuration error: [^ ]*/no-trigger.conf:[0-9]+: key 'Trigger' in \\[Estimator\\]: no \\[Message ESP_NONE\\] section for the trigger$")
gripd_expect(NAME gripd_dbc_malformed RC 4 ARGS --config ${sim_conf} --dbc-input bad.dbc --check
  MATCH "^<3>gripd: DBC error: bad.dbc:11:42: expected '\\)' after the offset \\(the DBC file of [^ ]*gripd-sim.conf:[0-9]+ \\[DBC\\] Input=\\)$")
gripd_expect(NAME gripd_dbc_missing RC 4 ARGS --config ${sim_conf} --dbc-output no-such.dbc --check
  MATCH "^<3>gripd: DBC error: no-such.dbc[:,].*(No such file|cannot open)")
# An output DBC whose mu field cannot reach MuMax= (gripd.dbc's GRIPD_SS_MU
# as it was: 0.005 per bit, 1.275 at most) is refused at start-up like
# any configuration error, naming the [Output] key and MuMax='s line.
file(READ ${dbc} dbc_text)
string(REPLACE "GRIPD_SS_MU : 40|8@1+ (0.01,0) [0|2.55]" "GRIPD_SS_MU : 40|8@1+ (0.005,0) [0|1.275]"
  narrow_text "${dbc_text}")
if(narrow_text STREQUAL dbc_text)
  message(FATAL_ERROR "tests/system/daemon: GRIPD_SS_MU in dbc/gripd.dbc is not as this test expects")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/narrow-mu.dbc "${narrow_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/mu-max-1.5.conf "${sim_text}\n[Tuning]\nMuMax=1.5\n")
gripd_expect(NAME gripd_mu_range_refused RC 3
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/mu-max-1.5.conf --dbc-input ${dbc}
       --dbc-output ${CMAKE_CURRENT_BINARY_DIR}/narrow-mu.dbc --check
  MATCH "^<3>gripd: configuration error: [^ ]*/mu-max-1.5.conf:[0-9]+: key 'Mu' in \\[Output GRIPD_SIDESLIP\\]: signal GRIPD_SS_MU of the output DBC carries 0..1.275, which does not cover MuMax=1.5 \\(\\[Tuning\\], line ${bogus_line}\\)")
gripd_expect(NAME gripd_mu_range_good RC 0
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/mu-max-1.5.conf --dbc-input ${dbc} --dbc-output ${dbc} --check
  MATCH "configuration and DBC files are good$")
# A value clamped to its field: the first one of each signal is named in the
# log, every one counted per signal. NIS in 0.001 steps saturates
# at 0.255 at once.
string(REPLACE "GRIPD_SS_NIS : 56|8@1+ (0.1,0) [0|25.5]" "GRIPD_SS_NIS : 56|8@1+ (0.001,0) [0|0.255]"
  narrow_nis_text "${dbc_text}")
if(narrow_nis_text STREQUAL dbc_text)
  message(FATAL_ERROR "tests/system/daemon: GRIPD_SS_NIS in dbc/gripd.dbc is not as this test expects")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/narrow-nis.dbc "${narrow_nis_text}")
gripd_expect(NAME gripd_saturation_named RC 0
  ARGS --config ${sim_conf} --dbc-input ${dbc} --dbc-output ${CMAKE_CURRENT_BINARY_DIR}/narrow-nis.dbc
       --input ${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log --output /dev/null
  MATCH "^<5>gripd: signal GRIPD_SS_NIS of GRIPD_SIDESLIP at [0-9]+\\.[0-9]{6}: NIS outside the signal's field, sent as its nearest end \\(further ones are counted\\)$"
        "^<6>gripd: counters: saturated: GRIPD_SS_NIS=[1-9][0-9]*$"
        "^<6>gripd: counters: service: .* encode_saturated=[1-9][0-9]* \\(of GRIPD_SS_NIS\\) encode_failed=")
gripd_expect(NAME gripd_check_good RC 0 ARGS ${sim} --check
  MATCH "^<6>gripd: [^ ]*gripd-sim.conf: configuration and DBC files are good$")

# CAN interfaces: this host's kernel has no CAN; elsewhere the interface is missing.
gripd_expect(NAME gripd_can_open_fails RC 5 ARGS ${sim} --interface gripdnone0
  MATCH "^<3>gripd: CAN interface gripdnone0 \\(input\\): (the kernel has no CAN support|no such network interface)")

# Offline files.
gripd_expect(NAME gripd_input_missing RC 6 ARGS ${sim} --input no-such.log
  MATCH "^<3>gripd: cannot open input log no-such.log: No such file or directory$")
gripd_expect(NAME gripd_output_unwritable RC 6 ARGS ${sim} --input short-frame.log --output /nonexistent-dir/out.log
  MATCH "^<3>gripd: cannot open output log /nonexistent-dir/out.log: No such file or directory$")

# Bad lines and frames: each named, counted, skipped; the replay goes on.
gripd_expect(NAME gripd_line_truncated RC 0 ARGS ${sim} --input truncated.log --output -
  MATCH "^<4>gripd: truncated.log:3:8: bad line, skipped: expected 6 digits of microseconds$"
        "^<4>gripd: truncated.log:4:27: bad line, skipped: odd number of hex digits: expected a second digit of byte 2$"
        "^<4>gripd: truncated.log:5:20: bad line, skipped: expected '#' after the id$"
        "^<4>gripd: truncated.log:2: frame 0B1 \\(ESP_DYNAMICS\\) at 1.010000 rejected: short frame \\(length 7\\)$"
        "counters: lines=5 skipped_lines=0 bad_lines=3 ")
gripd_expect(NAME gripd_line_bad_hex RC 0 ARGS ${sim} --input bad-hex.log
  MATCH "^<4>gripd: bad-hex.log:1:24: bad line, skipped: expected a hex digit or end of line, got 'G'$"
        " bad_lines=1 ")
gripd_expect(NAME gripd_line_dlc_over_8 RC 0 ARGS ${sim} --input dlc-over-8.log
  MATCH "^<4>gripd: dlc-over-8.log:1:38: bad line, skipped: classic frame longer than 8 bytes$"
        " bad_lines=1 ")
gripd_expect(NAME gripd_line_too_long RC 0 ARGS ${sim} --input long-line.log
  MATCH "^<4>gripd: long-line.log:1: bad line, skipped: line longer than 512 bytes$"
        " long_lines=1 frames_in=1 unknown_id=1 ")
gripd_expect(NAME gripd_unknown_id RC 0 ARGS ${sim} --verbose --input unknown-id.log
  MATCH "^<7>gripd: unknown-id.log:1: frame 123 at 1.000000: id not in the configuration, ignored$"
        " frames_in=1 unknown_id=1 rejected=0 ")
gripd_expect(NAME gripd_short_frame RC 0 ARGS ${sim} --input short-frame.log
  MATCH "^<4>gripd: short-frame.log:1: frame 0B1 \\(ESP_DYNAMICS\\) at 1.000000 rejected: short frame \\(length 2\\)$"
        "message ESP_DYNAMICS: frames=1 accepted=0 short=1 ")
gripd_expect(NAME gripd_garbage_input RC 0 ARGS ${sim} --input garbage.bin
  MATCH " frames_in=0 ")
gripd_expect(NAME gripd_time_backwards RC 0 ARGS ${sim} --input backwards.log
  MATCH " frames_in=3 ")
gripd_expect(NAME gripd_error_frames RC 0 ARGS ${sim} --input error-frames.log
  MATCH "^<4>gripd: error-frames.log:1: bus-off reported at 1.000000 \\(error frame 20000040\\)$"
        "^<5>gripd: error-frames.log:2: CAN error frame 20000004 at 1.100000 \\(class 0x4\\)$"
        " error_frames=2 bus_off=1 ")
gripd_expect(NAME gripd_interface_override RC 0 ARGS ${sim} --interface can7 --input ${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log --quiet
  MATCH "^\\([0-9]+\\.[0-9]{6}\\) can7 300#[0-9A-F]{16}$" NO_MATCH " vcan0 ")
# Time that jumps (service and offline mode): gaps of a second, an hour and a
# day, time going back, arrival jitter (test_time_jumps, at the service);
# the same through gripd with the line and times warned, one heartbeat set
# per gap, output bounded by input, the summary and progress lines
# (time-jumps.sh, with the VW MQB reproducers of a day's gap and of time
# going back after a timeout when the VW DBC is there).
add_executable(test_time_jumps test_time_jumps.c)
target_include_directories(test_time_jumps PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
target_link_libraries(test_time_jumps PRIVATE gripd_lib PkgConfig::CMOCKA)
target_compile_definitions(test_time_jumps PRIVATE GRIPD_SIM_CONF="${sim_conf}" GRIPD_DBC="${dbc}")
add_test(NAME daemon_time_jumps_service COMMAND test_time_jumps)
set_tests_properties(daemon_time_jumps_service PROPERTIES LABELS daemon TIMEOUT 120)
set(vw_dbc ${GRIPD_SHARED_DIR}/data/vw_mqb/vw_mqb.dbc)
add_test(NAME daemon_time_jumps
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/time-jumps.sh ${gripd} ${sim_conf} ${dbc}
          ${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log
          ${PROJECT_SOURCE_DIR}/conf/vw-mqb.conf ${vw_dbc} ${data})
set_tests_properties(daemon_time_jumps PROPERTIES LABELS daemon TIMEOUT 300
  PASS_REGULAR_EXPRESSION "time_jumps: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
gripd_expect(NAME gripd_day_gap RC 0 ARGS --config ${PROJECT_SOURCE_DIR}/conf/vw-mqb.conf
    --dbc-input ${vw_dbc} --dbc-output ${dbc} --input vw-mqb-day-gap.log --output /dev/null
  MATCH "^<4>gripd: vw-mqb-day-gap.log:25: a gap of 86399.910000 s in the log "
        "^<5>gripd: vw-mqb-day-gap.log: 25 frames in, 4 estimate sets out \\(20 frames\\), "
  NO_MATCH "deadline does not advance")
gripd_expect(NAME gripd_time_backwards_after_timeout RC 0 ARGS --config ${PROJECT_SOURCE_DIR}/conf/vw-mqb.conf
    --dbc-input ${vw_dbc} --dbc-output ${dbc} --input vw-mqb-time-backwards.log --output /dev/null
  MATCH "^<4>gripd: vw-mqb-time-backwards.log:11: the log's time goes back 0.961000 s "
        " clock_backwards=1$"
  NO_MATCH "deadline does not advance")
if(NOT EXISTS ${vw_dbc})
  set_tests_properties(gripd_day_gap gripd_time_backwards_after_timeout PROPERTIES DISABLED TRUE)
endif()
add_test(NAME gripd_offline_signals COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/offline-signals.sh ${gripd} ${sim_conf})
set_tests_properties(gripd_offline_signals PROPERTIES LABELS daemon TIMEOUT 60
  PASS_REGULAR_EXPRESSION "PASS: SIGUSR1" FAIL_REGULAR_EXPRESSION "FAIL")
gripd_expect(NAME gripd_empty_stdin RC 0 STDIN /dev/null ARGS ${sim} --input -
  MATCH "counters: lines=0 ")

# No heap after start-up: the offline loop over a whole log (good frames,
# faults and bad lines) with the allocation counter armed after start-up.
# alloc_offline sees every allocation in the process (interposed malloc; not
# with the sanitizers' malloc); test_alloc_daemon uses tests/tools/alloc's harness.
set(alloc_log ${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log)
if(NOT GRIPD_SANITIZE)
  add_executable(alloc_offline alloc_offline.c)
  target_link_libraries(alloc_offline PRIVATE gripd_daemon)
  add_test(NAME daemon_alloc_offline_sim
    COMMAND alloc_offline ${sim_conf} ${dbc} ${dbc} ${alloc_log} --expect-bad-lines)
  set_tests_properties(daemon_alloc_offline_sim PROPERTIES LABELS "daemon;alloc" TIMEOUT 120
    PASS_REGULAR_EXPRESSION "alloc_offline: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
  set(rav4 ${GRIPD_SHARED_DIR}/data/toyota_rav4_2017)
  if(EXISTS ${rav4} AND EXISTS ${PROJECT_SOURCE_DIR}/conf/toyota-rav4.conf)
    add_test(NAME daemon_alloc_offline_rav4
      COMMAND alloc_offline ${PROJECT_SOURCE_DIR}/conf/toyota-rav4.conf
              ${rav4}/toyota_new_mc_pt_generated.dbc ${dbc}
              ${rav4}/comma2k19_rav4_2018-08-02_seg40_can0.log)
    set_tests_properties(daemon_alloc_offline_rav4 PROPERTIES LABELS "daemon;alloc" TIMEOUT 120
      PASS_REGULAR_EXPRESSION "alloc_offline: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
  endif()
endif()
if(COMMAND gripd_alloc_test)
  # The function reads the list of wrapped entry points from its own folder's
  # scope: give it the same list here.
  if(NOT GRIPD_ALLOC_WRAPPED)
    set(GRIPD_ALLOC_WRAPPED malloc calloc realloc free posix_memalign aligned_alloc)
  endif()
  gripd_alloc_test(test_alloc_daemon alloc_offline.c)
  target_link_libraries(test_alloc_daemon PRIVATE gripd_daemon)
  target_compile_definitions(test_alloc_daemon PRIVATE GRIPD_ALLOC_HARNESS=1
    ALLOC_DEFAULT_CONF="${sim_conf}" ALLOC_DEFAULT_DBC="${dbc}" ALLOC_DEFAULT_LOG="${alloc_log}")
  set_tests_properties(test_alloc_daemon PROPERTIES
    PASS_REGULAR_EXPRESSION "alloc_offline: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
endif()

# gripd live on a real vcan0 (in the QEMU guest here: this kernel has no
# CAN): static programs, as the busybox guest needs them, so not in the
# sanitizer build.
if(NOT GRIPD_SANITIZE AND TARGET gripsim_lib AND EXISTS ${PROJECT_SOURCE_DIR}/tests/system/vcan/GripdGuest.cmake)
  include(${PROJECT_SOURCE_DIR}/tests/system/vcan/GripdGuest.cmake)
  add_executable(gripd_static ${PROJECT_SOURCE_DIR}/src/daemon/main.c)
  target_link_libraries(gripd_static PRIVATE gripd_daemon)
  target_link_options(gripd_static PRIVATE -static)
  add_executable(gripsim_static ${PROJECT_SOURCE_DIR}/sim/gripsim.c)
  target_link_libraries(gripsim_static PRIVATE gripsim_lib gripd_version)
  target_link_options(gripsim_static PRIVATE -static)
  add_executable(vcan_record vcan_record.c)
  target_link_libraries(vcan_record PRIVATE gripd_lib)
  target_link_options(vcan_record PRIVATE -static)
  gripd_guest_test(NAME daemon_vcan SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/vcan-daemon.sh TIMEOUT 150
    FILES $<TARGET_FILE:gripd_static>:gripd $<TARGET_FILE:gripsim_static>:gripsim
          $<TARGET_FILE:vcan_record> ${sim_conf} ${dbc}
    LABELS daemon)
  set_tests_properties(daemon_vcan PROPERTIES
    PASS_REGULAR_EXPRESSION "daemon_vcan: PASS" FAIL_REGULAR_EXPRESSION "FAIL")

  # canio itself on the real interface: exact filter, kernel timestamps,
  # dropped-frame and send counters.
  add_executable(canio_vcan canio_vcan.c)
  target_link_libraries(canio_vcan PRIVATE gripd_lib)
  target_link_options(canio_vcan PRIVATE -static)
  gripd_guest_test(NAME canio_vcan SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/canio-vcan.sh TIMEOUT 120
    FILES $<TARGET_FILE:canio_vcan> LABELS daemon)
  set_tests_properties(canio_vcan PROPERTIES
    PASS_REGULAR_EXPRESSION "canio_vcan: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
endif()

# The start-up failure sweep: the N-th allocation or open failing, every N.
add_executable(startup_sweep startup_sweep.c)
target_link_libraries(startup_sweep PRIVATE gripd_daemon)
foreach(fn malloc calloc realloc free fopen open)
  target_link_options(startup_sweep PRIVATE "LINKER:--wrap=${fn}")
endforeach()
# Its messages go to a file so that it can see that each failure logged one.
add_test(NAME daemon_startup_sweep
  COMMAND sh -c "\"$0\" \"$1\" \"$2\" \"$2\" 2>startup_sweep.err; s=$?; tail -n 4 startup_sweep.err; exit $s"
          $<TARGET_FILE:startup_sweep> ${sim_conf} ${dbc})
set_tests_properties(daemon_startup_sweep PROPERTIES LABELS daemon TIMEOUT 120
  PASS_REGULAR_EXPRESSION "startup_sweep: PASS" FAIL_REGULAR_EXPRESSION "FAIL")

# The learned state file (--state, [State]): two replays carrying what was
# learned from one to the next, --forget-state, every bad file refused with
# its warning and a cold run (state.sh); the options in --help; no heap in a
# save (alloc_state, interposed malloc: not with the sanitizers' malloc).
add_test(NAME daemon_state
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/state.sh ${gripd} ${sim_conf} ${dbc}
          ${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log)
set_tests_properties(daemon_state PROPERTIES LABELS daemon TIMEOUT 300
  PASS_REGULAR_EXPRESSION "daemon_state: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
gripd_expect(NAME gripd_help_state RC 0 ARGS --help
  MATCH "^      --state FILE         the file of what was learned of the car" "^      --forget-state  ")
gripd_expect(NAME gripd_state_empty_name RC 2 ARGS --state=
  MATCH "^gripd: --state needs a file name$")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/state-relative.conf "${sim_text}\n[State]\nFile=learned.state\n")
gripd_expect(NAME gripd_config_state_relative RC 3
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/state-relative.conf --dbc-input ${dbc} --dbc-output ${dbc} --check
  MATCH "^<3>gripd: configuration error: [^ ]*/state-relative.conf:[0-9]+: key 'File' in \\[State\\]: 'learned.state' is not an absolute path \\(an empty File= means no state file\\)$")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/state-interval.conf "${sim_text}\n[State]\nSaveInterval=2h\n")
gripd_expect(NAME gripd_config_state_interval RC 3
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/state-interval.conf --dbc-input ${dbc} --dbc-output ${dbc} --check
  MATCH "^<3>gripd: configuration error: [^ ]*/state-interval.conf:[0-9]+: key 'SaveInterval' in \\[State\\]: expected a time span")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/state-none.conf "${sim_text}\n[State]\nFile=\nSaveInterval=0\n")
gripd_expect(NAME gripd_config_state_none RC 0
  ARGS --config ${CMAKE_CURRENT_BINARY_DIR}/state-none.conf --dbc-input ${dbc} --dbc-output ${dbc} --check
  MATCH "configuration and DBC files are good$")
if(NOT GRIPD_SANITIZE)
  add_executable(alloc_state alloc_state.c)
  target_link_libraries(alloc_state PRIVATE gripd_daemon)
  add_test(NAME daemon_alloc_state
    COMMAND alloc_state ${sim_conf} ${dbc} ${dbc} ${PROJECT_SOURCE_DIR}/tests/replay/chicane60-faults.log
            ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(daemon_alloc_state PROPERTIES LABELS "daemon;alloc" TIMEOUT 120
    PASS_REGULAR_EXPRESSION "alloc_state: PASS" FAIL_REGULAR_EXPRESSION "FAIL")
endif()
