# Plugin tests: load the built plugin libraries through
# recoil::testing::PluginFixture, no simulator involved.
include(GoogleTest)
find_package(GTest REQUIRED)

if(NOT DEFINED RECOIL_PLUGIN_OUTPUT_DIR)
  message(FATAL_ERROR "tests/plugins needs RECOIL_PLUGIN_OUTPUT_DIR (the folder the plugins are built into)")
endif()

add_executable(plugin_tests
  closed_loop_test.cpp
  disturbance_none_test.cpp
  hot_loop_arithmetic_test.cpp
  plugin_fixture_test.cpp
  position_hold_test.cpp
  rate_pid_test.cpp
  recoil_impulse_draws_test.cpp
  recoil_impulse_test.cpp
  trigger_test.cpp
  wind_test.cpp
)
target_link_libraries(plugin_tests PRIVATE GTest::gtest_main recoil::sdk recoil_plugin_common ${CMAKE_DL_LIBS})
# The rate controller's allocation header, tested on its own (hot_loop_arithmetic_test.cpp).
target_include_directories(plugin_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/controller/rate_pid)
target_compile_definitions(plugin_tests PRIVATE RECOIL_PLUGIN_DIR="${RECOIL_PLUGIN_OUTPUT_DIR}" RECOIL_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           RECOIL_TEST_FIXTURE_PLUGIN_DIR="${RECOIL_TEST_FIXTURE_PLUGIN_DIR}")
# Test executables stay out of build/bin, where only `recoil` belongs.
set_target_properties(plugin_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The tests dlopen these: build them first.
add_dependencies(plugin_tests
  disturbance_none disturbance_recoil_impulse disturbance_wind
  trigger_none trigger_pulse trigger_countdown trigger_countup
  controller_rate_pid policy_position_hold recoil_test_fixtures)
gtest_discover_tests(plugin_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# What a division and a square root cost, one at a time and in paired_math.hpp's
# array forms (the numbers its comment and docs/plugins.md quote).
add_executable(divider_bench divider_bench.cpp)
target_link_libraries(divider_bench PRIVATE recoil_plugin_common)
set_target_properties(divider_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME DividerBench.ReportsNanosecondsPerValue COMMAND divider_bench 20)
set_tests_properties(DividerBench.ReportsNanosecondsPerValue PROPERTIES
  PASS_REGULAR_EXPRESSION "division, one at a time +[0-9.]+\n.*square root, pairs +[0-9.]+")
