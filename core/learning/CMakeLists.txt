# The learning side (docs/model.md §4): PPO in libtorch, the policy file the `mlp`
# plugin loads. Torch is confined to the files that need it; the rest
# (configuration, GAE, normaliser, rollout storage, trainer interface) builds
# and tests without it.

# What the `mlp` policy plugin needs: the network and the policy file (read
# through the one bounded reader of input files, input_file.cpp).
add_library(recoil_policy_model STATIC
  src/archive_check.cpp
  src/pickle_walk.cpp
  src/networks.cpp
  src/policy_file.cpp
  src/hover_trim.cpp
  ${PROJECT_SOURCE_DIR}/core/src/config/input_file.cpp
)
target_include_directories(recoil_policy_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(ZLIB REQUIRED)  # archive_check.cpp reads the archives' deflated code records
target_link_libraries(recoil_policy_model PUBLIC recoil_sdk ${TORCH_LIBRARIES} PRIVATE ZLIB::ZLIB)
target_compile_features(recoil_policy_model PUBLIC cxx_std_20)

# The trainer.
add_library(recoil_learning STATIC
  src/train_config.cpp
  src/curriculum.cpp
  src/learning_rate_schedule.cpp
  src/gae.cpp
  src/running_normalizer.cpp
  src/rollout_buffer.cpp
  src/ppo_loss.cpp
  src/checkpoint.cpp
  src/trainer.cpp
  src/rollout_collection.cpp
  src/ppo_update.cpp
  src/distillation.cpp
  src/initial_policy.cpp
  src/quality_checks.cpp
  src/best_quality_policy.cpp
  src/best_evaluation_policy.cpp
  src/train_log.cpp
  src/train_summary.cpp
  src/privileged_facts.cpp
  src/policy_record.cpp
  src/population.cpp
)
target_include_directories(recoil_learning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recoil_learning PUBLIC recoil_core recoil_policy_model ${TORCH_LIBRARIES})
