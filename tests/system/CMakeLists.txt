# The system tier: gripd and gripsim as programs, installed, documented, on
# a CAN bus (tests/CMakeLists.txt lists the tiers).
add_subdirectory(daemon)
add_subdirectory(dbc_startup)
add_subdirectory(deploy)
add_subdirectory(docs)
add_subdirectory(hil)
add_subdirectory(layers)
add_subdirectory(vcan)
