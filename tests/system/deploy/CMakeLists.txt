# Deployment tests (label deploy): the install layout, the systemd unit
# checked by systemd-analyze, the manual pages, and gripd under systemd in a
# guest. deploy_install builds a distribution-style tree (prefix /usr) and
# stages it with DESTDIR; the other tests read that staging folder.
set(GRIPD_DEPLOY_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(GRIPD_DEPLOY_STAGE ${GRIPD_DEPLOY_WORK}/stage)
set(deploy_dir ${CMAKE_CURRENT_SOURCE_DIR})

# The programs this tree defines (the install test expects exactly these).
set(deploy_programs "")
foreach(t gripd gripsim gripd-example gripd-bench)
  if(TARGET ${t})
    list(APPEND deploy_programs ${t})
  endif()
endforeach()

add_test(NAME deploy_install
  COMMAND ${CMAKE_COMMAND} -E env CMAKE_COMMAND=${CMAKE_COMMAND}
          ${deploy_dir}/install-check.sh ${PROJECT_SOURCE_DIR} ${GRIPD_DEPLOY_WORK}
          ${GRIPD_REAL} ${deploy_programs})
set_tests_properties(deploy_install PROPERTIES LABELS deploy TIMEOUT 600
  FIXTURES_SETUP deploy_stage RESOURCE_LOCK deploy_work
  PASS_REGULAR_EXPRESSION "install-check: PASS" FAIL_REGULAR_EXPRESSION "FAIL")

# systemd-analyze verify and security on the installed unit, and the same
# checks on a broken copy (they must fail there).
set(unit_check ${deploy_dir}/unit-check.sh)
set(sandbox_keys "^(Protect|Private|Restrict|SystemCall|Capability|DynamicUser|NoNew|Memory|Lock|IPAddress|Device|ProcSubset|UMask|RemoveIPC|KeyringMode|AmbientCap)")
add_test(NAME deploy_unit_verify COMMAND ${unit_check} verify ${GRIPD_DEPLOY_STAGE} ${GRIPD_DEPLOY_WORK})
add_test(NAME deploy_unit_verify_catches_unknown_key
  COMMAND ${unit_check} verify ${GRIPD_DEPLOY_STAGE} ${GRIPD_DEPLOY_WORK} --inject WatchdogSecs=2s)
add_test(NAME deploy_unit_verify_realtime COMMAND ${unit_check} verify ${GRIPD_DEPLOY_STAGE} ${GRIPD_DEPLOY_WORK}
  --dropin ${GRIPD_DEPLOY_STAGE}/usr/share/doc/gripd/examples/realtime.conf.example)
add_test(NAME deploy_unit_security COMMAND ${unit_check} security ${GRIPD_DEPLOY_STAGE} ${GRIPD_DEPLOY_WORK})
add_test(NAME deploy_unit_security_catches_no_sandbox
  COMMAND ${unit_check} security ${GRIPD_DEPLOY_STAGE} ${GRIPD_DEPLOY_WORK} --strip "${sandbox_keys}")
set_tests_properties(deploy_unit_verify deploy_unit_verify_catches_unknown_key
  deploy_unit_verify_realtime deploy_unit_security deploy_unit_security_catches_no_sandbox
  PROPERTIES LABELS deploy TIMEOUT 60 FIXTURES_REQUIRED deploy_stage)
set_tests_properties(deploy_unit_verify PROPERTIES PASS_REGULAR_EXPRESSION "unit-check: PASS")
set_tests_properties(deploy_unit_verify_realtime PROPERTIES
  PASS_REGULAR_EXPRESSION "with the drop-in realtime.conf\n.*unit-check: PASS")
set_tests_properties(deploy_unit_security PROPERTIES PASS_REGULAR_EXPRESSION "unit-check: PASS: exposure")
set_tests_properties(deploy_unit_verify_catches_unknown_key PROPERTIES
  PASS_REGULAR_EXPRESSION "Unknown key 'WatchdogSecs'[^\n]*\n[^\n]*unit-check: FAIL")
set_tests_properties(deploy_unit_security_catches_no_sandbox PROPERTIES
  PASS_REGULAR_EXPRESSION "unit-check: FAIL: exposure [0-9.]+ is not below 2.0")

# The manual pages render without warnings, and gripd.conf(5) documents
# every key the parser reads; each check also on a broken copy.
set(man_check ${deploy_dir}/man-check.sh)
set(man8 ${PROJECT_SOURCE_DIR}/docs/man/gripd.8)
set(man5 ${PROJECT_SOURCE_DIR}/docs/man/gripd.conf.5)
set(config_c ${PROJECT_SOURCE_DIR}/src/service/config.c ${PROJECT_SOURCE_DIR}/src/service/config_value.c
  ${PROJECT_SOURCE_DIR}/src/service/config_can.c ${PROJECT_SOURCE_DIR}/src/service/config_vehicle.c
  ${PROJECT_SOURCE_DIR}/src/service/config_private.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${man5})
file(READ ${man5} man5_text)
string(REPLACE ".BI MaxCounterDelta= integer" ".BI MaxCounterJump= integer" man5_text "${man5_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/broken/gripd.conf.5 "${man5_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/broken/gripd.8
     ".TH GRIPD 8\n.SH NAME\ngripd \\- broken on purpose\n.SH SYNOPSIS\n.BOGUS gripd\n")

set(man1 ${PROJECT_SOURCE_DIR}/docs/man/gripsim.1)
add_test(NAME deploy_man_lint COMMAND ${man_check} lint ${man8} ${man5} ${man1})
add_test(NAME deploy_man_lint_catches_warning COMMAND ${man_check} lint ${CMAKE_CURRENT_BINARY_DIR}/broken/gripd.8)
add_test(NAME deploy_man_keys COMMAND ${man_check} keys ${config_c} ${man5})
add_test(NAME deploy_man_keys_catches_missing_key
  COMMAND ${man_check} keys ${config_c} ${CMAKE_CURRENT_BINARY_DIR}/broken/gripd.conf.5)
set_tests_properties(deploy_man_lint deploy_man_lint_catches_warning deploy_man_keys
  deploy_man_keys_catches_missing_key PROPERTIES LABELS deploy TIMEOUT 60)
set_tests_properties(deploy_man_lint_catches_warning PROPERTIES
  PASS_REGULAR_EXPRESSION "macro 'BOGUS' not defined[^\n]*\n.*man-check: FAIL: groff warns")
set_tests_properties(deploy_man_keys_catches_missing_key PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL: key MaxCounterDelta= is not in[^\n]*\n.*FAIL: [^\n]*documents MaxCounterJump=")

# What a reader tries from the pages: synopses that render every option,
# references to gripd's own pages that exist, gripsim scenarios that exist;
# the twin has one of each wrong.
if(TARGET gripsim)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/broken/refs.8
       ".TH REFS 8\n.SH SYNOPSIS\n.SY gripd\n.OP \\-v | \\-q\n.YS\n.SH EXAMPLES\n.EX\n"
       "gripsim \\-\\-scenario chicane \\-\\-replay vcan0\n.EE\n.SH \"SEE ALSO\"\n.BR gripd\\-bench (1)\n")
  add_test(NAME deploy_man_refs COMMAND ${man_check} refs $<TARGET_FILE:gripsim>
           ${PROJECT_SOURCE_DIR}/docs/man ${man8} ${man5} ${man1})
  add_test(NAME deploy_man_refs_catches_broken COMMAND ${man_check} refs $<TARGET_FILE:gripsim>
           ${PROJECT_SOURCE_DIR}/docs/man ${CMAKE_CURRENT_BINARY_DIR}/broken/refs.8)
  set_tests_properties(deploy_man_refs deploy_man_refs_catches_broken PROPERTIES LABELS deploy TIMEOUT 60)
  set_tests_properties(deploy_man_refs PROPERTIES
    PASS_REGULAR_EXPRESSION "man-check: PASS: references, synopses and scenarios")
  set_tests_properties(deploy_man_refs_catches_broken PROPERTIES
    PASS_REGULAR_EXPRESSION "FAIL: refs.8: '.OP .-v | .-q' has 3 words[^\n]*\n.*FAIL: refs.8 refers to gripd-bench .1.[^\n]*\n.*FAIL: refs.8: gripsim has no scenario 'chicane'")
endif()

# gripd under systemd in a guest that boots it (tests/system/vcan/systemd-guest.sh
# --bare: vcan0 comes from our own 80-vcan0.netdev/.network). The installed
# files go where docs/deploy.md tells an administrator to put them.
# One variant runs it (double, no sanitizer): the staged tree is a fresh
# distribution build either way, and a boot costs a minute.
if(GRIPD_REAL STREQUAL "double" AND NOT GRIPD_SANITIZE AND TARGET gripd AND TARGET gripsim)
  include(${PROJECT_SOURCE_DIR}/tests/system/vcan/GripdGuest.cmake)
  add_executable(can_count can_count.c)
  target_link_libraries(can_count PRIVATE gripd_warnings)
  target_compile_definitions(can_count PRIVATE _GNU_SOURCE)
  target_link_options(can_count PRIVATE -static)

  # The estimate frames: gripd's DBC messages sent by node GRIPD; VALID is
  # bit 12 of each (GRIPD_*_VALID : 12|1@1+).
  file(STRINGS ${PROJECT_SOURCE_DIR}/dbc/gripd.dbc est_lines REGEX "^BO_ [0-9]+ GRIPD_[A-Z_]+: [0-9]+ GRIPD")
  set(est_ids "")
  foreach(l IN LISTS est_lines)
    string(REGEX REPLACE "^BO_ ([0-9]+) .*" "\\1" id "${l}")
    list(APPEND est_ids ${id})
  endforeach()
  string(REPLACE ";" " " est_ids "${est_ids}")

  set(s ${GRIPD_DEPLOY_STAGE})
  set(udir ${GRIPD_SYSTEMD_UNITDIR})
  set(ndir ${GRIPD_SYSTEMD_NETWORKDIR})
  if(NOT IS_ABSOLUTE "${udir}")
    set(udir /usr/${udir})
  endif()
  if(NOT IS_ABSOLUTE "${ndir}")
    set(ndir /usr/${ndir})
  endif()
  add_test(NAME deploy_systemd_guest
    COMMAND ${GRIPD_GUEST_DIR}/systemd-guest.sh --bare --cache ${GRIPD_GUEST_CACHE} --timeout 400
      --file ${s}/usr/sbin/gripd:/usr/sbin/gripd
      --file ${s}/usr/share/gripd:/usr/share/gripd
      --file ${s}/etc/gripd/gripd.conf.example:/etc/gripd/gripd.conf
      --file ${s}${udir}/gripd.service:/lib/systemd/system/gripd.service
      --file ${s}${ndir}/80-vcan0.netdev.example:/etc/systemd/network/80-vcan0.netdev
      --file ${s}${ndir}/80-vcan0.network.example:/etc/systemd/network/80-vcan0.network
      --file ${s}${ndir}/80-can0.network.example:/etc/systemd/network/80-can0.network
      --file ${s}/usr/bin/gripsim:gripsim
      --file ${s}/usr/share/doc/gripd/examples/realtime.conf.example:realtime.conf.example
      --file $<TARGET_FILE:can_count>:can_count
      --env "GRIPD_EST_IDS=${est_ids}" --env GRIPD_VALID_BIT=12
      -- ${deploy_dir}/systemd-guest-test.sh)
  set_tests_properties(deploy_systemd_guest PROPERTIES LABELS "deploy;vcan" TIMEOUT 1000
    FIXTURES_REQUIRED deploy_stage
    PASS_REGULAR_EXPRESSION "deploy-guest: PASS[^\n]*\n(.*\n)?GUEST-RESULT: 0"
    FAIL_REGULAR_EXPRESSION "deploy-guest: FAIL")
endif()

# Every program's command line: --help and --version exit 0, usage errors 2
# (the twin: /bin/true, which accepts anything, must be caught).
set(cli_programs "")
foreach(t ${deploy_programs})
  list(APPEND cli_programs $<TARGET_FILE:${t}>)
endforeach()
add_test(NAME deploy_cli COMMAND ${deploy_dir}/cli-check.sh ${PROJECT_VERSION} ${cli_programs})
add_test(NAME deploy_cli_catches_no_usage_error COMMAND ${deploy_dir}/cli-check.sh ${PROJECT_VERSION} true)
set_tests_properties(deploy_cli deploy_cli_catches_no_usage_error PROPERTIES LABELS deploy TIMEOUT 120)
list(LENGTH deploy_programs n_cli)
set_tests_properties(deploy_cli PROPERTIES PASS_REGULAR_EXPRESSION "cli-check: PASS: ${n_cli} programs")
set_tests_properties(deploy_cli_catches_no_usage_error PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL: true -h: no 'Usage: true'[^\n]*\n.*FAIL: true -Z: exit status 0, expected 2.*cli-check: FAILED")

# gripd's "<N>" priority prefixes only when stderr is the journal; the twin,
# a program that always writes them, must be caught.
if(TARGET gripd)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/always-prefixed.sh
       "#!/bin/sh\necho '<6>gripd: x.conf: configuration and DBC files are good' >&2\n")
  file(CHMOD ${CMAKE_CURRENT_BINARY_DIR}/always-prefixed.sh PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE
       GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  add_test(NAME deploy_journal_prefix
    COMMAND ${deploy_dir}/journal-check.sh $<TARGET_FILE:gripd> ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf)
  add_test(NAME deploy_journal_prefix_catches_always
    COMMAND ${deploy_dir}/journal-check.sh ${CMAKE_CURRENT_BINARY_DIR}/always-prefixed.sh
            ${PROJECT_SOURCE_DIR}/conf/gripd-sim.conf)
  set_tests_properties(deploy_journal_prefix deploy_journal_prefix_catches_always PROPERTIES
    LABELS "deploy;daemon" TIMEOUT 60)
  set_tests_properties(deploy_journal_prefix PROPERTIES PASS_REGULAR_EXPRESSION "journal-check: PASS")
  set_tests_properties(deploy_journal_prefix_catches_always PROPERTIES
    PASS_REGULAR_EXPRESSION "FAIL: file: expected a line matching[^\n]*\n.*FAIL: terminal.*journal-check: FAILED")
endif()

# An out-of-tree program built against the staged library with pkg-config;
# the twin expects the other scalar type and must be caught.
if(GRIPD_REAL STREQUAL "float")
  set(other_real double)
else()
  set(other_real float)
endif()
add_test(NAME deploy_pkgconfig
  COMMAND ${CMAKE_COMMAND} -E env CMAKE_COMMAND=${CMAKE_COMMAND}
          ${deploy_dir}/pkgconfig-check.sh ${deploy_dir}/embed/embed.c ${GRIPD_DEPLOY_STAGE} ${GRIPD_REAL}
          ${GRIPD_DEPLOY_WORK}/dist-build)
add_test(NAME deploy_pkgconfig_catches_wrong_real
  COMMAND ${deploy_dir}/pkgconfig-check.sh ${deploy_dir}/embed/embed.c ${GRIPD_DEPLOY_STAGE} ${other_real})
set_tests_properties(deploy_pkgconfig deploy_pkgconfig_catches_wrong_real PROPERTIES
  LABELS deploy TIMEOUT 120 FIXTURES_REQUIRED deploy_stage RESOURCE_LOCK deploy_work)
set_tests_properties(deploy_pkgconfig PROPERTIES PASS_REGULAR_EXPRESSION
  "ok staged: built.*ok prefix: built.*pkgconfig-check: PASS")
set_tests_properties(deploy_pkgconfig_catches_wrong_real PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL: staged: the program ran on another scalar type than ${other_real}")
