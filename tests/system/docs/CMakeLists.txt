# The documents as a new user meets them (label docs): every relative link and
# anchor of the Markdown files resolves; gripd.conf(5) and gripd.conf.md agree
# with the parser on booleans and units; every command block of README.md
# and docs/*.md runs as written (against this build, as if it were the main
# job's build/release); the fleet example runs and writes what it says.
# Each has a twin that must fail.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
if(GRIPD_PYTHON)
  set(docs_python ${GRIPD_PYTHON})
else()
  find_package(Python3 COMPONENTS Interpreter)
  if(NOT Python3_Interpreter_FOUND)
    message(STATUS "tests/system/docs: no Python: the documentation tests are left out")
    return()
  endif()
  set(docs_python ${Python3_EXECUTABLE})
endif()
set(docs_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(docs_work ${CMAKE_CURRENT_BINARY_DIR})

# docs_broken_copy(SRC FROM TO OUT): OUT is SRC with FROM replaced by TO, for
# a twin; configuring fails when SRC no longer has FROM (the twin would pass
# for the wrong reason).
function(docs_broken_copy src from to out)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
  file(READ ${src} text)
  string(REPLACE "${from}" "${to}" broken "${text}")
  if(broken STREQUAL text)
    message(FATAL_ERROR "tests/system/docs: ${src} has no '${from}' for its twin to change")
  endif()
  file(WRITE ${out} "${broken}")
endfunction()

# --- links ------------------------------------------------------------------------
add_test(NAME docs_links COMMAND ${docs_python} ${docs_dir}/md-links.py
  --source ${PROJECT_SOURCE_DIR} --shared ${GRIPD_SHARED_DIR})
# the twin: a small tree with a dead link, a dead anchor and a dead mention
file(WRITE ${docs_work}/broken-links/README.md
  "# Top\n\nSee [the daemon](docs/daemon.md#no-such-heading), [a page](docs/nowhere.md),\n"
  "[here](#top) and DBC-SPEC.md.\n")
file(WRITE ${docs_work}/broken-links/docs/daemon.md "# The daemon\n\n## Logging and counters\n")
add_test(NAME docs_links_catches_broken COMMAND ${docs_python} ${docs_dir}/md-links.py
  --source ${docs_work}/broken-links)
set_tests_properties(docs_links docs_links_catches_broken PROPERTIES LABELS docs TIMEOUT 60)
set_tests_properties(docs_links PROPERTIES PASS_REGULAR_EXPRESSION "md-links: PASS")
set_tests_properties(docs_links_catches_broken PROPERTIES PASS_REGULAR_EXPRESSION
  "no heading with the anchor #no-such-heading[^\n]*\n[^\n]*docs/nowhere.md: no such file[^\n]*\n[^\n]*names DBC-SPEC.md[^\n]*\nmd-links: 2 files, 3 links, 1 mentions of .md files checked, 3 broken")

# --- gripd.conf(5) and gripd.conf.md against the parser ----------------------------
set(conf_md ${PROJECT_SOURCE_DIR}/docs/gripd.conf.md)
docs_broken_copy(${conf_md} "`m/s^2`, `m/s2`;" "`m/s^2`, `furlong`;" ${docs_work}/broken-conf/gripd.conf.md)
set(conf_check ${docs_dir}/conf-doc-check.sh ${PROJECT_SOURCE_DIR}/src/base/ini.c
  ${PROJECT_SOURCE_DIR}/src/service/config_value.c ${PROJECT_SOURCE_DIR}/docs/man/gripd.conf.5)
add_test(NAME docs_conf_values COMMAND ${conf_check} ${conf_md})
add_test(NAME docs_conf_values_catches_disagreement COMMAND ${conf_check} ${docs_work}/broken-conf/gripd.conf.md)
set_tests_properties(docs_conf_values docs_conf_values_catches_disagreement PROPERTIES LABELS docs TIMEOUT 60)
set_tests_properties(docs_conf_values PROPERTIES PASS_REGULAR_EXPRESSION "conf-doc-check: PASS")
set_tests_properties(docs_conf_values_catches_disagreement PROPERTIES PASS_REGULAR_EXPRESSION
  "does not list the unit 'm/s2'[^\n]*\n.*lists the unit 'furlong', which the parser refuses")

# --- the demo's explanations: each verdict on its own input; the twin has the
# NIS verdict's comparison turned round ---------------------------------------------
set(demo_awk ${PROJECT_SOURCE_DIR}/scripts/demo-explain.awk)
docs_broken_copy(${demo_awk} "if (nis < lo) {" "if (nis > lo) {" ${docs_work}/broken-demo-explain.awk)
add_test(NAME docs_demo_explain COMMAND ${docs_dir}/demo-explain-check.sh ${demo_awk})
add_test(NAME docs_demo_explain_catches_wrong_verdict
  COMMAND ${docs_dir}/demo-explain-check.sh ${docs_work}/broken-demo-explain.awk)
set_tests_properties(docs_demo_explain docs_demo_explain_catches_wrong_verdict PROPERTIES
  LABELS docs TIMEOUT 60 ENVIRONMENT LC_ALL=C.UTF-8)
set_tests_properties(docs_demo_explain PROPERTIES PASS_REGULAR_EXPRESSION "demo-explain-check: PASS")
set_tests_properties(docs_demo_explain_catches_wrong_verdict PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL: NIS inside: no line matches Inside the band")

# --- the command blocks, and the fleet example ---------------------------------------
# They need the programs and a venv with cantools (GRIPD_PYTHON's, as the main
# job's build/venv).
if(NOT GRIPD_PYTHON OR NOT TARGET gripd OR NOT TARGET gripsim)
  return()
endif()
get_filename_component(docs_venv ${GRIPD_PYTHON} DIRECTORY)
get_filename_component(docs_venv ${docs_venv} DIRECTORY)
file(GLOB docs_md CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
set(docs_commands ${docs_python} ${docs_dir}/docs-commands.py --source ${PROJECT_SOURCE_DIR}
  --build ${PROJECT_BINARY_DIR} --venv ${docs_venv} --shared ${GRIPD_SHARED_DIR})
add_test(NAME docs_commands COMMAND ${docs_commands} ${PROJECT_SOURCE_DIR}/README.md ${docs_md})
# the twin: the README's commands before they were fixed, and a skip marker
file(WRITE ${docs_work}/broken-commands.md
  "# Old\n\n```sh\nbuild/sim/gripsim --list\n```\n\n"
  "```sh\nbuild/release/sim/gripsim -s chicane60 -l chicane60.log\n"
  "python3 -c 'import no_such_module_gripd' < chicane60.log | head\n```\n\n"
  "<!-- docs-test: skip: needs root -->\n```sh\nsudo false\n```\n")
add_test(NAME docs_commands_catches_failure COMMAND ${docs_commands} ${docs_work}/broken-commands.md)
add_test(NAME docs_fleet COMMAND ${docs_python} ${docs_dir}/fleet-check.py
  --docs-commands ${docs_dir}/docs-commands.py --source ${PROJECT_SOURCE_DIR}
  --build ${PROJECT_BINARY_DIR} --venv ${docs_venv} --shared ${GRIPD_SHARED_DIR}
  ${PROJECT_SOURCE_DIR}/docs/fleet.md)
set_tests_properties(docs_commands docs_commands_catches_failure docs_fleet PROPERTIES
  LABELS docs TIMEOUT 600)
set_tests_properties(docs_commands PROPERTIES PASS_REGULAR_EXPRESSION "docs-commands: PASS")
set_tests_properties(docs_commands_catches_failure PROPERTIES PASS_REGULAR_EXPRESSION
  "FAIL: [^\n]*broken-commands.md:3: status 127.*FAIL: [^\n]*broken-commands.md:7: status 1 .*2 blocks run, 2 failed, 1 skipped")
set_tests_properties(docs_fleet PROPERTIES PASS_REGULAR_EXPRESSION "fleet-check: PASS")
