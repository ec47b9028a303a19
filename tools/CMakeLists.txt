add_executable(recoil
  recoil/main.cpp
  recoil/validate_command.cpp
  recoil/plugins_command.cpp
  recoil/rollout_command.cpp
  recoil/replay_command.cpp
  recoil/bench_command.cpp
  recoil/eval_command.cpp
  recoil/run_command.cpp
  recoil/sweep_command.cpp
  recoil/report_command.cpp
  recoil/identify_command.cpp
  recoil/bound_command.cpp
  recoil/tune_command.cpp
  recoil/sitl_command.cpp
)
target_link_libraries(recoil PRIVATE recoil_core CLI11::CLI11)
if(RECOIL_WITH_TORCH)
  target_sources(recoil PRIVATE recoil/train_command.cpp recoil/export_command.cpp recoil/trim_command.cpp)
  target_link_libraries(recoil PRIVATE recoil_learning recoil_deploy)
  target_compile_definitions(recoil PRIVATE RECOIL_WITH_TORCH=1)
endif()
add_dependencies(recoil recoil_plugins recoil_replay_assets)
install(TARGETS recoil RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
