recoil_add_gtest(recoil_scenario_tests SOURCES
  scenario_errors_test.cpp
  scenario_overrides_test.cpp
  rotors_and_disturbances_test.cpp
  plugin_config_test.cpp
  value_origins_test.cpp
  world_test.cpp
  protocol_world_changes_test.cpp)
