recoil_add_gtest(recoil_physics_tests SOURCES
  vec_env_episode_test.cpp
  bullet_world_test.cpp
  mixer_test.cpp
  vec_env_physics_test.cpp
  stacked_disturbances_test.cpp
  airframe_layouts_test.cpp
  vec_env_snapshot_test.cpp
  episode_variation_test.cpp
  task_test.cpp
  LIBRARIES Eigen3::Eigen)
