# An out-of-tree recoil plugin, built against the INSTALLED SDK only:
#   cmake --install build --prefix /opt/recoil
#   cmake -S plugins/examples/double_pulse_trigger -B /tmp/dp -DCMAKE_PREFIX_PATH=/opt/recoil
#   cmake --build /tmp/dp && ctest --test-dir /tmp/dp
#   recoil rollout scenarios/hover_one_shot.toml --set trigger.plugin=/tmp/dp/trigger_double_pulse.so
cmake_minimum_required(VERSION 3.25)
project(double_pulse_trigger LANGUAGES CXX)

find_package(recoil 0.2 CONFIG REQUIRED)

recoil_add_plugin(double_pulse KIND trigger SOURCES double_pulse.cpp)

# The plugin author's own test, with the SDK's fixture: no simulator needed.
find_package(GTest)
if(GTest_FOUND)
  enable_testing()
  add_executable(double_pulse_test double_pulse_test.cpp)
  target_link_libraries(double_pulse_test PRIVATE recoil::sdk GTest::gtest_main ${CMAKE_DL_LIBS})
  target_compile_definitions(double_pulse_test PRIVATE PLUGIN_FILE="$<TARGET_FILE:trigger_double_pulse>")
  add_dependencies(double_pulse_test trigger_double_pulse)
  add_test(NAME double_pulse_test COMMAND double_pulse_test)
endif()
