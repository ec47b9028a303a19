recoil_add_gtest(recoil_determinism_tests SOURCES determinism_test.cpp)

# The `recoil` command end to end: the test runs the real binary.
recoil_add_gtest(recoil_cli_tests SOURCES cli_test.cpp)
target_compile_definitions(recoil_cli_tests PRIVATE RECOIL_TEST_BINARY="$<TARGET_FILE:recoil>")
add_dependencies(recoil_cli_tests recoil)
if(RECOIL_WITH_TORCH)
  target_compile_definitions(recoil_cli_tests PRIVATE RECOIL_WITH_TORCH=1)  # validate checks [train] too
endif()

# provenance.toml and the resolved scenarios beside every command's results.
if(RECOIL_WITH_TORCH)
  set(provenance_with_torch 1)
else()
  set(provenance_with_torch 0)
endif()
add_test(NAME Provenance.EveryCommandRecordsVersionCommitCommandAndPluginFiles
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/provenance_written.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${provenance_with_torch})
set_tests_properties(Provenance.EveryCommandRecordsVersionCommitCommandAndPluginFiles PROPERTIES TIMEOUT 120)
add_test(NAME DataDictionary.EveryCsvColumnIsDefinedWithItsUnitBesideTheFile
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/data_dictionary.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${provenance_with_torch})
set_tests_properties(DataDictionary.EveryCsvColumnIsDefinedWithItsUnitBesideTheFile PROPERTIES TIMEOUT 120)

# Ctrl-C and killed runs leave no partial files; too large an output is refused up front.
add_test(NAME RolloutCommand.SigintOrSigtermOfRolloutAndEvalExits4LeavesNoPartialFilesAndTooLargeAnOutputIsRefused
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rollout_stop_and_size.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml)
set_tests_properties(RolloutCommand.SigintOrSigtermOfRolloutAndEvalExits4LeavesNoPartialFilesAndTooLargeAnOutputIsRefused PROPERTIES TIMEOUT 120)

# Plugin outputs outside plugin_abi.h's ranges are refused, naming plugin, env, time and value.
add_test(NAME PluginOutputs.ControllerAndPolicyOutOfRangeAreRefusedByRolloutAndEvalWithExit1
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugin_output_out_of_range.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${RECOIL_TEST_FIXTURE_PLUGIN_DIR})
set_tests_properties(PluginOutputs.ControllerAndPolicyOutOfRangeAreRefusedByRolloutAndEvalWithExit1 PROPERTIES TIMEOUT 120)

# A plugin that segfaults is named in one line, and the process still ends by the signal.
if(RECOIL_SANITIZE)
  set(crash_test_sanitized 1)
else()
  set(crash_test_sanitized 0)
endif()
add_test(NAME PluginCrash.ASegfaultingTriggerOrPolicyIsNamedInOneLineAndLeavesNoPartialFile
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugin_crash_named.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${RECOIL_TEST_FIXTURE_PLUGIN_DIR} ${crash_test_sanitized})
set_tests_properties(PluginCrash.ASegfaultingTriggerOrPolicyIsNamedInOneLineAndLeavesNoPartialFile PROPERTIES TIMEOUT 120)

# Folders, devices, pipes and files where another kind is due: one line naming it, before the work.
add_test(NAME Files.HostileFilesAndFoldersAreOneLineNamingThemBeforeTheWork
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/files_and_folders.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${provenance_with_torch})
set_tests_properties(Files.HostileFilesAndFoldersAreOneLineNamingThemBeforeTheWork PROPERTIES TIMEOUT 240
  ENVIRONMENT "RECOIL_PLUGIN_PATH=")
