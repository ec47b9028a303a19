# ULog flight logs (core/src/px4/): the reader's unit tests; recoil's reader
# against @foxglove/ulog (tools/ulog/node_modules, installed by
# tools/bootstrap.sh) on the real PX4 logs of tests/fixtures/px4_logs and on
# recoil's own; rollout --ulog and eval --ulog read back against
# timeseries.csv; `recoil identify` on the real logs, on a known shot, its
# fragment flown; and bad input.
recoil_add_gtest(recoil_ulog_tests SOURCES ulog_reader_test.cpp)

find_program(RECOIL_NODE node REQUIRED)
set(here ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME Ulog.ReaderListsTheSameTopicsAndCountsAsFoxgloveUlog
  COMMAND ${here}/reader_matches_foxglove.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME Ulog.RolloutAndEvalLogsReadByFoxgloveEqualTheTimeseries
  COMMAND ${here}/values_equal_timeseries.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME Identify.RealLogsPrintHoverThrustImuNoiseAndRateResponseWithWindows
  COMMAND ${here}/identify_real_logs.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
add_test(NAME Identify.KnownShotImpulseWithin5PercentAndDurationWithin2Ms
  COMMAND ${here}/identify_shot.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME Identify.FragmentValidatesAndFlies
  COMMAND ${here}/identify_fragment_flies.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME Ulog.BadLogsFailWithOneLineNamingTheFileAndLeaveNothing
  COMMAND ${here}/ulog_bad_input.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(Ulog.ReaderListsTheSameTopicsAndCountsAsFoxgloveUlog
  Ulog.RolloutAndEvalLogsReadByFoxgloveEqualTheTimeseries Identify.RealLogsPrintHoverThrustImuNoiseAndRateResponseWithWindows
  Identify.KnownShotImpulseWithin5PercentAndDurationWithin2Ms Identify.FragmentValidatesAndFlies
  Ulog.BadLogsFailWithOneLineNamingTheFileAndLeaveNothing
  PROPERTIES TIMEOUT 180 ENVIRONMENT "RECOIL_PLUGIN_PATH=")
