recoil_add_gtest(recoil_sweep_tests SOURCES sweep_test.cpp)
add_test(NAME ReportCommand.TablesMeanAndStdOverSeedsOfAFixtureSweep
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_fixture_sweep.sh $<TARGET_FILE:recoil>)
