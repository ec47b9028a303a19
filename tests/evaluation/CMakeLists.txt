recoil_add_gtest(recoil_evaluation_tests SOURCES
  aim_flight_test.cpp
  episode_metrics_test.cpp
  shared_episodes_test.cpp
  robustness_suite_test.cpp)
add_test(NAME EvalCommand.WritesTablesReportAndNonEmptyFiguresAndRepeatsExactly
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval_command_writes_results.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml)
set_tests_properties(EvalCommand.WritesTablesReportAndNonEmptyFiguresAndRepeatsExactly PROPERTIES TIMEOUT 120)
if(RECOIL_WITH_TORCH)
  add_test(NAME EvalCommand.PoliciesOfDifferentHistoryAndTriggerShareOneEvaluation
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/per_policy_settings.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
  set_tests_properties(EvalCommand.PoliciesOfDifferentHistoryAndTriggerShareOneEvaluation PROPERTIES TIMEOUT 180)
endif()
add_test(NAME EvalCommand.SuiteWritesTheRobustnessTableAndHeatMapAndRefusesABadConditionBeforeAnyWork
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval_suite_command.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml)
set_tests_properties(EvalCommand.SuiteWritesTheRobustnessTableAndHeatMapAndRefusesABadConditionBeforeAnyWork PROPERTIES TIMEOUT 120)
add_test(NAME RunCommand.NamesItselfInItsMessagesAndSaysWhenASuitePolicyIsFlownOnce
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_command_messages.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml)
set_tests_properties(RunCommand.NamesItselfInItsMessagesAndSaysWhenASuitePolicyIsFlownOnce PROPERTIES TIMEOUT 120)
