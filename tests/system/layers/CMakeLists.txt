# The layers of src/CMakeLists.txt, checked (label layers): a file compiled
# with a layer's own flags (the include folders and definitions its target
# has, taken from the target by generator expressions) sees its own headers
# and those below it, and cannot find the headers of a layer beside or above
# it. Each "refuses" check has its "sees" twin, which must compile, so that a
# probe whose flags are wrong cannot pass by failing for another reason.
#
#   service -> core, can -> base
set(include_check ${CMAKE_CURRENT_SOURCE_DIR}/include-check.sh)

# gripd_layer_check(NAME sees|refuses LAYER HEADER)
function(gripd_layer_check name want layer header)
  set(t gripd_${layer})
  add_test(NAME ${name}
    COMMAND ${include_check} ${want} ${layer} gripd/${header} ${CMAKE_C_COMPILER}
            "$<$<BOOL:$<TARGET_PROPERTY:${t},INCLUDE_DIRECTORIES>>:-I$<JOIN:$<TARGET_PROPERTY:${t},INCLUDE_DIRECTORIES>,;-I>>"
            "$<$<BOOL:$<TARGET_PROPERTY:${t},COMPILE_DEFINITIONS>>:-D$<JOIN:$<TARGET_PROPERTY:${t},COMPILE_DEFINITIONS>,;-D>>"
    COMMAND_EXPAND_LISTS)
  set_tests_properties(${name} PROPERTIES LABELS layers TIMEOUT 60
    PASS_REGULAR_EXPRESSION "include-check: PASS" FAIL_REGULAR_EXPRESSION "include-check: FAIL")
endfunction()

# base: below every layer
gripd_layer_check(layers_base_sees_base sees base ini.h)
gripd_layer_check(layers_base_refuses_core refuses base real.h)
gripd_layer_check(layers_base_refuses_can refuses base candump.h)
# core: no CAN, no service
gripd_layer_check(layers_core_sees_core sees core observer.h)
gripd_layer_check(layers_core_sees_base sees core diag.h)
gripd_layer_check(layers_core_refuses_can refuses core dbc.h)
gripd_layer_check(layers_core_refuses_service refuses core config.h)
# can: no vehicles, no service
gripd_layer_check(layers_can_sees_can sees can codec.h)
gripd_layer_check(layers_can_refuses_core refuses can vehicle.h)
gripd_layer_check(layers_can_refuses_service refuses can service.h)
# service: everything
gripd_layer_check(layers_service_sees_all sees service dbcuse.h)
