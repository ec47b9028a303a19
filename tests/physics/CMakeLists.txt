recoil_add_gtest(recoil_physics_tests SOURCES
  vec_env_episode_test.cpp
  bullet_world_test.cpp
  mixer_test.cpp
  vec_env_physics_test.cpp
  stacked_disturbances_test.cpp
  airframe_layouts_test.cpp
  vec_env_snapshot_test.cpp
  episode_variation_test.cpp
  mission_and_tank_test.cpp
  task_test.cpp
  noise_free_frame_test.cpp
  rotation_test.cpp
  LIBRARIES Eigen3::Eigen)
# The tests that fly the mlp policy plugin exist only where it is built.
if(RECOIL_WITH_TORCH)
  target_compile_definitions(recoil_physics_tests PRIVATE RECOIL_TEST_HAS_MLP_PLUGIN=1)
endif()

# One part of `recoil bench` alone in its process, for an instruction counter
# (valgrind cannot run the libtorch-linked recoil binary).
add_executable(hot_loop_bench hot_loop_bench.cpp)
target_link_libraries(hot_loop_bench PRIVATE recoil_core)
target_compile_definitions(hot_loop_bench PRIVATE RECOIL_PLUGIN_DIR="${RECOIL_PLUGIN_OUTPUT_DIR}")
set_target_properties(hot_loop_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(hot_loop_bench recoil_plugins)
add_test(NAME HotLoopBench.TimesTheStackAlone COMMAND hot_loop_bench stack 8 5)
set_tests_properties(HotLoopBench.TimesTheStackAlone PROPERTIES PASS_REGULAR_EXPRESSION "^stack: 8 environments, 5 steps, ")
add_test(NAME HotLoopBench.TimesRawBulletAlone COMMAND hot_loop_bench raw 8 5)
set_tests_properties(HotLoopBench.TimesRawBulletAlone PROPERTIES PASS_REGULAR_EXPRESSION "^raw: 8 environments, 5 steps, ")
