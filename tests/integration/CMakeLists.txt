recoil_add_gtest(recoil_determinism_tests SOURCES determinism_test.cpp)

# The `recoil` command end to end: the test runs the real binary.
recoil_add_gtest(recoil_cli_tests SOURCES cli_test.cpp)
target_compile_definitions(recoil_cli_tests PRIVATE RECOIL_TEST_BINARY="$<TARGET_FILE:recoil>")
add_dependencies(recoil_cli_tests recoil)
if(RECOIL_WITH_TORCH)
  target_compile_definitions(recoil_cli_tests PRIVATE RECOIL_WITH_TORCH=1)  # validate checks [train] too
endif()
