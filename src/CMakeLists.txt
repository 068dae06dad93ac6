# libgripd in four layers, each a static library with its own include folder.
# A layer sees its own headers and those of the layers below it, nothing else:
# the include path enforces what STYLE.md says (tests/system/layers checks it).
#
#        service     config_, supervise_, service_, ...: what the daemon wires together
#        /     \
#     core     can   core: la_, ukf_, vehicle_, observer_ (no CAN, no files, no
#        \     /           clocks; built in GRIPD_REAL, double or float)
#         base       can: dbc_, codec_, e2e_, candump_, canio_ (no vehicles)
#                    base: diag_, ini_ (below every layer)
#
# The headers keep their #include "gripd/x.h" names: include/<layer>/gripd/x.h.
# gripd_lib is every layer together, for the programs and tests that embed
# the whole library.

# gripd_layer(NAME SOURCES...): the static library gripd_NAME of the sources
# in src/NAME/, publishing include/NAME. The sources are kept as absolute
# paths: tests/tools/fuzz and tests/system/hil rebuild them from the SOURCES property.
function(gripd_layer name)
  list(TRANSFORM ARGN PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${name}/)
  add_library(gripd_${name} STATIC ${ARGN})
  set_target_properties(gripd_${name} PROPERTIES OUTPUT_NAME gripd_${name})
  target_include_directories(gripd_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include/${name})
  target_link_libraries(gripd_${name} PUBLIC gripd_build)
endfunction()

gripd_layer(base
  diag.c
  ini.c)

gripd_layer(core
  la.c
  learn.c
  mugrid.c
  observer.c
  roll.c
  ukf.c
  vehicle.c)
target_link_libraries(gripd_core PUBLIC gripd_base m)
# The headers' scalar type is the library's: include/core/gripd/real.h.
if(GRIPD_REAL STREQUAL "float")
  target_compile_definitions(gripd_core PUBLIC GRIPD_REAL_FLOAT=1)
endif()

gripd_layer(can
  candump.c
  canio.c
  codec.c
  dbc.c
  e2e.c)
target_link_libraries(gripd_can PUBLIC gripd_base m)

gripd_layer(service
  config.c
  config_can.c
  config_value.c
  config_vehicle.c
  consist.c
  dbcuse.c
  outcheck.c
  persist.c
  plaus.c
  sensor.c
  service.c
  supervise.c
  units.c)
target_link_libraries(gripd_service PUBLIC gripd_core gripd_can gripd_base m)

# The program version, for --version (library code does not print it).
add_library(gripd_version INTERFACE)
target_compile_definitions(gripd_version INTERFACE GRIPD_VERSION="${PROJECT_VERSION}")

# The whole library under its old name.
add_library(gripd_lib INTERFACE)
target_link_libraries(gripd_lib INTERFACE gripd_service gripd_version)

# libgripd.a, the installed archive: the four layers' objects in one library,
# so that an embedder links -lgripd as before (cmake/GripdInstall.cmake).
add_library(gripd_all STATIC
  $<TARGET_OBJECTS:gripd_base> $<TARGET_OBJECTS:gripd_core>
  $<TARGET_OBJECTS:gripd_can> $<TARGET_OBJECTS:gripd_service>)
set_target_properties(gripd_all PROPERTIES OUTPUT_NAME gripd LINKER_LANGUAGE C)

add_subdirectory(tools)
add_subdirectory(daemon)
