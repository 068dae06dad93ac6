# The tools tier: harnesses that drive the library and the programs with
# generated input or under instruments (tests/CMakeLists.txt lists the tiers).
add_subdirectory(alloc)
add_subdirectory(bench)
add_subdirectory(fuzz)
add_subdirectory(mutation)
