# gripd_guest_test(): a ctest test whose script needs real SocketCAN. It runs
# through tests/system/vcan/guest.sh: on the host when the host has vcan0, else in a
# QEMU guest with Debian's kernel (systemd-guest.sh with SYSTEMD: a guest that
# boots systemd). Include this file from any tests/<x>/CMakeLists.txt.
#
#   gripd_guest_test(NAME name SCRIPT guest-script.sh
#                    [SYSTEMD] [TIMEOUT seconds]       # the guest's, default 120
#                    [MODE auto|host|guest]            # default auto (guest.sh --mode)
#                    [FILES src[:dest] ...]            # static binaries, data, configs;
#                                                      # SYSTEMD: a /dest goes into the root fs
#                    [ENV NAME=VALUE ...] [ARGS arg ...] [LABELS label ...])
# Every such test has the label "vcan".
include_guard(GLOBAL)

set(GRIPD_GUEST_CACHE "${CMAKE_BINARY_DIR}/guest-cache" CACHE PATH
    "Cache of the SocketCAN guests (Debian kernel, root file systems); may be shared by several build folders")
set(GRIPD_GUEST_DIR "${CMAKE_CURRENT_LIST_DIR}" CACHE INTERNAL "Where guest.sh is")

function(gripd_guest_test)
  cmake_parse_arguments(PARSE_ARGV 0 G "SYSTEMD" "NAME;SCRIPT;TIMEOUT;MODE" "FILES;ENV;ARGS;LABELS")
  if(NOT G_NAME OR NOT G_SCRIPT)
    message(FATAL_ERROR "gripd_guest_test: NAME and SCRIPT are required")
  endif()
  if(NOT G_TIMEOUT)
    set(G_TIMEOUT 120)
  endif()
  get_filename_component(script "${G_SCRIPT}" ABSOLUTE)
  if(G_SYSTEMD)
    set(runner "${GRIPD_GUEST_DIR}/systemd-guest.sh")
    math(EXPR ctest_timeout "${G_TIMEOUT} + 600") # a first run builds the root file system
  else()
    set(runner "${GRIPD_GUEST_DIR}/guest.sh")
    math(EXPR ctest_timeout "${G_TIMEOUT} + 180") # a first run downloads the kernel
  endif()
  set(cmd "${runner}" --cache "${GRIPD_GUEST_CACHE}" --timeout ${G_TIMEOUT})
  if(G_MODE)
    list(APPEND cmd --mode ${G_MODE})
  endif()
  foreach(f IN LISTS G_FILES)
    list(APPEND cmd --file "${f}")
  endforeach()
  foreach(e IN LISTS G_ENV)
    list(APPEND cmd --env "${e}")
  endforeach()
  list(APPEND cmd -- "${script}" ${G_ARGS})
  add_test(NAME ${G_NAME} COMMAND ${cmd})
  set(labels vcan ${G_LABELS})
  set_tests_properties(${G_NAME} PROPERTIES LABELS "${labels}" TIMEOUT ${ctest_timeout})
endfunction()
