# Tests of the learning side (core/learning) and the `mlp` policy plugin.
include(GoogleTest)
find_package(GTest REQUIRED)

add_executable(learning_tests
  gae_test.cpp
  learning_rate_schedule_test.cpp
  running_normalizer_test.cpp
  train_config_test.cpp
  ppo_loss_test.cpp
  checkpoint_test.cpp
  training_test.cpp
  quality_check_test.cpp
  best_quality_policy_test.cpp
  policy_trigger_test.cpp
  policy_world_test.cpp
  archive_check_test.cpp
  privileged_facts_test.cpp
  hover_trim_test.cpp
  ppo_update_test.cpp
  rollout_collection_test.cpp
  distillation_test.cpp
  train_log_test.cpp
  best_evaluation_policy_test.cpp
  curriculum_test.cpp
  population_test.cpp
  networks_test.cpp
)
target_link_libraries(learning_tests PRIVATE GTest::gtest_main recoil_learning)
target_compile_definitions(learning_tests PRIVATE RECOIL_PLUGIN_DIR="${RECOIL_PLUGIN_OUTPUT_DIR}" RECOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Test executables stay out of build/bin, where only `recoil` belongs.
set_target_properties(learning_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The environment loads the plugins at run time (the mlp plugin among them).
add_dependencies(learning_tests recoil_plugins)
gtest_discover_tests(learning_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "RECOIL_PLUGIN_PATH=")

# SIGTERM finishes the epoch, checkpoints and exits 4 without policy.pt; --resume carries on.
add_test(NAME TrainCommand.SigtermCheckpointsExitsInterruptedWithoutPolicyThenResumeFinishes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stop_and_resume.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}/scenarios/train_it_policy.toml)
set_tests_properties(TrainCommand.SigtermCheckpointsExitsInterruptedWithoutPolicyThenResumeFinishes PROPERTIES TIMEOUT 120)

# A checkpoint write that fails (a full disk) is exit 1 with the last good checkpoint kept.
add_test(NAME TrainCommand.AFailedCheckpointWriteIsAnErrorAndKeepsTheLastGoodCheckpoint
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_write_fails.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}/scenarios/train_it_policy.toml)
set_tests_properties(TrainCommand.AFailedCheckpointWriteIsAnErrorAndKeepsTheLastGoodCheckpoint PROPERTIES TIMEOUT 120)

# train.eval_every: a mean-action evaluation that keeps the best policy and leaves the training as it was.
add_test(NAME TrainCommand.EvaluationKeepsTheBestPolicyAndLeavesTrainingUnchanged
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/evaluation_leaves_training_unchanged.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/train_it_policy.toml)
set_tests_properties(TrainCommand.EvaluationKeepsTheBestPolicyAndLeavesTrainingUnchanged PROPERTIES TIMEOUT 180)

# `recoil trim`: the trimmed policy commands hover at hover and exports as before; bad input is one line, exit 1.
add_test(NAME TrimCommand.TrimsAShippedPolicyAndRejectsBadInputWithOneLine
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/trim_command.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
set_tests_properties(TrimCommand.TrimsAShippedPolicyAndRejectsBadInputWithOneLine PROPERTIES TIMEOUT 120)

# A training whose simulation diverges exits 3, as rollout and eval, and writes no policy.
add_test(NAME TrainCommand.ADivergingSimulationExits3WithoutWritingAPolicy
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/train_diverged.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}/scenarios/train_it_policy.toml
          ${RECOIL_TEST_FIXTURE_PLUGIN_DIR})
set_tests_properties(TrainCommand.ADivergingSimulationExits3WithoutWritingAPolicy PROPERTIES TIMEOUT 120)

# [[train.curriculum]]: a stage reaches the episodes after its epoch, not before, and survives a resume.
add_test(NAME TrainCommand.ACurriculumStageTakesEffectAfterItsEpochAndSurvivesAResume
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/curriculum_stage_takes_effect.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/train_it_policy.toml)
set_tests_properties(TrainCommand.ACurriculumStageTakesEffectAfterItsEpochAndSurvivesAResume PROPERTIES TIMEOUT 180)

# train.population: member trainings as child processes, the best check's member shipped, stop and resume.
add_test(NAME TrainCommand.APopulationShipsTheMemberWhoseBestCheckRanksFirstAndMemberOneIsThePlainTraining
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/population_command.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/train_it_policy.toml)
set_tests_properties(TrainCommand.APopulationShipsTheMemberWhoseBestCheckRanksFirstAndMemberOneIsThePlainTraining
  PROPERTIES TIMEOUT 300)

# train.population_selection_episodes: the members flown again on other episodes rank on those flights, not on their records.
add_test(NAME TrainCommand.APopulationFlownAgainShipsTheMemberThatRanksFirstOnTheOtherEpisodes
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/population_flown_again.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/train_field.toml ${PROJECT_SOURCE_DIR}/scenarios/policies/field.pt
          ${PROJECT_SOURCE_DIR}/scenarios/paper.toml)
set_tests_properties(TrainCommand.APopulationFlownAgainShipsTheMemberThatRanksFirstOnTheOtherEpisodes PROPERTIES TIMEOUT 300)
