recoil_add_gtest(recoil_determinism_tests SOURCES determinism_test.cpp)

# The `recoil` command end to end: the test runs the real binary.
recoil_add_gtest(recoil_cli_tests SOURCES cli_test.cpp)
target_compile_definitions(recoil_cli_tests PRIVATE RECOIL_TEST_BINARY="$<TARGET_FILE:recoil>")
add_dependencies(recoil_cli_tests recoil)

# Ctrl-C and killed runs leave no partial files; too large an output is refused up front.
add_test(NAME RolloutCommand.SigintLeavesNoPartialFilesAndTooLargeAnOutputIsRefused
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rollout_stop_and_size.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml)
set_tests_properties(RolloutCommand.SigintLeavesNoPartialFilesAndTooLargeAnOutputIsRefused PROPERTIES TIMEOUT 120)
