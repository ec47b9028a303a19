add_executable(recoil
  recoil/main.cpp
  recoil/scenario_commands.cpp
  recoil/bench_command.cpp
)
target_link_libraries(recoil PRIVATE recoil_core CLI11::CLI11)
add_dependencies(recoil recoil_plugins)
install(TARGETS recoil RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
