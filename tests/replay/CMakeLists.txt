# The replay page and the recording (core/src/output/replay.cpp, recording.cpp, json_writer.cpp,
# mcap_writer.cpp): unit tests, the page in Debian's headless chromium, the
# recording read back by @mcap/core, and bad input. The node scripts use the
# packages of tools/web/node_modules (tools/bootstrap.sh installs them and chromium).
recoil_add_gtest(recoil_replay_tests SOURCES replay_data_test.cpp rotor_columns_test.cpp json_writer_test.cpp)

find_program(RECOIL_NODE node REQUIRED)
set(web_modules ${PROJECT_SOURCE_DIR}/tools/web/node_modules)
if(RECOIL_WITH_TORCH)
  set(page_run paper)  # the paper's run of the shipped policies
else()
  set(page_run plugins)
endif()
add_test(NAME Replay.PageInHeadlessChromiumShowsTheTimeseriesPosesWithoutErrors
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay_in_browser.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${web_modules}
          ${page_run} ${PROJECT_BINARY_DIR}/replay_screenshot.png)
add_test(NAME Replay.RecordingReadsBackWithMcapCoreAgainstTheTimeseries
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/recording_reads_back.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml ${web_modules})
add_test(NAME Replay.BadInputFailsCleanlyAndLargeRunsAreDecimatedWithANote
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay_bad_input.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml ${PROJECT_BINARY_DIR})
add_test(NAME Replay.AnUnreadableEpisodesCsvIsRefusedAndNonFinitePositionsAreNamed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay_checks_its_input.sh $<TARGET_FILE:recoil>
          ${PROJECT_SOURCE_DIR}/scenarios/hover_one_shot.toml)
set_tests_properties(Replay.AnUnreadableEpisodesCsvIsRefusedAndNonFinitePositionsAreNamed
  PROPERTIES TIMEOUT 120 ENVIRONMENT "RECOIL_PLUGIN_PATH=")
add_test(NAME Replay.PageDrawsTheAirframesOwnRotorsSixForAHexacopter
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rotors_in_browser.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR} ${web_modules})
set_tests_properties(Replay.PageInHeadlessChromiumShowsTheTimeseriesPosesWithoutErrors
  Replay.PageDrawsTheAirframesOwnRotorsSixForAHexacopter
  Replay.RecordingReadsBackWithMcapCoreAgainstTheTimeseries Replay.BadInputFailsCleanlyAndLargeRunsAreDecimatedWithANote
  PROPERTIES TIMEOUT 600 ENVIRONMENT "RECOIL_PLUGIN_PATH=")
