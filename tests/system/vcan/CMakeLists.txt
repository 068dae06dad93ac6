# SocketCAN tests on a real vcan0 (label vcan): on the host where it has vcan,
# else in a QEMU guest booting Debian's kernel (guest.sh). Never skipped.
include(${CMAKE_CURRENT_SOURCE_DIR}/GripdGuest.cmake)

# The probe is linked static to run in the busybox guest. Static linking and
# the sanitizers do not mix, so it takes the warnings only, never gripd_build.
add_executable(vcan_probe vcan_probe.c)
target_link_libraries(vcan_probe PRIVATE gripd_warnings)
target_compile_definitions(vcan_probe PRIVATE _GNU_SOURCE)
target_link_options(vcan_probe PRIVATE -static)

gripd_guest_test(NAME vcan_probe SCRIPT probe.sh TIMEOUT 120
                 FILES $<TARGET_FILE:vcan_probe>)

# The harness itself (shell only, the same in every build variant, so
# registered in the double build alone; the probe above runs in all three):
# a status and a hang that must fail, a download that must fail clearly, the
# host path, the systemd guest.
if(GRIPD_REAL STREQUAL "double" AND NOT GRIPD_SANITIZE)
  set(guest ${CMAKE_CURRENT_SOURCE_DIR}/guest.sh --cache ${GRIPD_GUEST_CACHE})
  add_test(NAME vcan_guest_status COMMAND ${guest} --timeout 120 -- ${CMAKE_CURRENT_SOURCE_DIR}/selftest/status.sh)
  set_tests_properties(vcan_guest_status PROPERTIES LABELS vcan TIMEOUT 300
    PASS_REGULAR_EXPRESSION "path[^\n]*, status 3, "
    FAIL_REGULAR_EXPRESSION "status 0, ")
  add_test(NAME vcan_guest_timeout COMMAND ${guest} --timeout 10 -- ${CMAKE_CURRENT_SOURCE_DIR}/selftest/hang.sh)
  set_tests_properties(vcan_guest_timeout PROPERTIES LABELS vcan TIMEOUT 200
    PASS_REGULAR_EXPRESSION "no verdict within 10 s|timed out after 10 s"
    FAIL_REGULAR_EXPRESSION "GUEST-RESULT: 0")
  add_test(NAME vcan_guest_download_fails COMMAND ${guest} --mode guest --timeout 60 -- ${CMAKE_CURRENT_SOURCE_DIR}/selftest/true.sh)
  set_tests_properties(vcan_guest_download_fails PROPERTIES LABELS vcan TIMEOUT 120
    ENVIRONMENT "GRIPD_GUEST_KERNEL_VERSION=0~gripd-no-such-version"
    PASS_REGULAR_EXPRESSION "could not download the kernel package linux-image-[^ ]* \\(0~gripd-no-such-version\\)"
    FAIL_REGULAR_EXPRESSION "GUEST-RESULT")

  # The host fast path, exercised inside the guest (always: the script deletes
  # vcan0, which must never happen to a developer's own): a static bash runs
  # guest.sh there.
  find_program(GRIPD_BASH_STATIC bash-static PATHS /bin /usr/bin)
  if(NOT GRIPD_BASH_STATIC)
    set(GRIPD_BASH_STATIC /bin/bash-static) # guest.sh then fails naming it: never a skip
  endif()
  gripd_guest_test(NAME vcan_guest_host_path SCRIPT selftest/host-path.sh TIMEOUT 180 MODE guest
                   FILES ${GRIPD_BASH_STATIC}:bash ${CMAKE_CURRENT_SOURCE_DIR}/guest.sh
                         ${CMAKE_CURRENT_SOURCE_DIR}/guest-lib.sh ${CMAKE_CURRENT_SOURCE_DIR}/probe.sh
                         $<TARGET_FILE:vcan_probe>)

  # The systemd guest (for the deployment test): a trivial unit installed before
  # boot runs, networkd brings up vcan0, the probe passes under systemd.
  gripd_guest_test(NAME vcan_systemd_guest SCRIPT selftest/systemd-unit.sh SYSTEMD TIMEOUT 300
                   FILES ${CMAKE_CURRENT_SOURCE_DIR}/selftest/gripd-selftest.service:/lib/systemd/system/gripd-selftest.service
                         $<TARGET_FILE:vcan_probe>)
endif()
