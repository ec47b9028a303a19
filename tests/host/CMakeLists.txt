recoil_add_gtest(recoil_host_tests SOURCES
  plugin_loading_test.cpp
  plugin_runtime_errors_test.cpp)
