# PX4: the MAVLink 2 codec, `recoil sitl` against a stand-in for PX4 written on node-mavlink.
recoil_add_gtest(px4_mavlink_tests SOURCES mavlink_test.cpp LIBRARIES recoil_core)
target_compile_definitions(px4_mavlink_tests PRIVATE RECOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
recoil_add_gtest(px4_sitl_model_tests SOURCES sitl_model_test.cpp LIBRARIES recoil_core)

# The codec on the command line, for the node-mavlink cross-checks.
add_executable(px4_mavlink_tool mavlink_tool.cpp)
target_link_libraries(px4_mavlink_tool PRIVATE recoil_core)
set_target_properties(px4_mavlink_tool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# node-mavlink (tools/px4, pinned, installed by tools/bootstrap.sh) against recoil's codec, both ways.
find_program(RECOIL_NODE node REQUIRED)
add_test(NAME Mavlink.NodeMavlinkDecodesRecoilsFramesAndRecoilDecodesNodeMavlinksAndBothRejectACorruptByte
  COMMAND ${RECOIL_NODE} ${PROJECT_SOURCE_DIR}/tools/px4/mavlink_crosscheck.mjs $<TARGET_FILE:px4_mavlink_tool>)
set_tests_properties(Mavlink.NodeMavlinkDecodesRecoilsFramesAndRecoilDecodesNodeMavlinksAndBothRejectACorruptByte
  PROPERTIES TIMEOUT 120)

# `recoil sitl` flown by the stand-in for PX4; the fixture plugins (px4_standin, zero) come from the fixture folder.
add_test(NAME Sitl.StandinFliesTenSecondsThroughAShotInLockstepDeterministicallyAndLikeRollout
  COMMAND ${RECOIL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/sitl_standin.mjs $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/sitl_standin_work)
set_tests_properties(Sitl.StandinFliesTenSecondsThroughAShotInLockstepDeterministicallyAndLikeRollout
  PROPERTIES TIMEOUT 300 ENVIRONMENT "RECOIL_PLUGIN_PATH=${RECOIL_TEST_FIXTURE_PLUGIN_DIR}")
add_test(NAME Sitl.GarbageADisconnectACorruptFrameAndAPortInUseGiveOneErrorAndNoOutput
  COMMAND ${RECOIL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/sitl_bad_input.mjs $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/sitl_bad_input_work)
set_tests_properties(Sitl.GarbageADisconnectACorruptFrameAndAPortInUseGiveOneErrorAndNoOutput
  PROPERTIES TIMEOUT 300 ENVIRONMENT "RECOIL_PLUGIN_PATH=${RECOIL_TEST_FIXTURE_PLUGIN_DIR}")
add_test(NAME Sitl.OffboardRouteSendsThePolicysRatesAndThrustAtThePolicyRateAndHoldsThroughAShot
  COMMAND ${RECOIL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/sitl_offboard.mjs $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/sitl_offboard_work)
set_tests_properties(Sitl.OffboardRouteSendsThePolicysRatesAndThrustAtThePolicyRateAndHoldsThroughAShot
  PROPERTIES TIMEOUT 300 ENVIRONMENT "RECOIL_PLUGIN_PATH=${RECOIL_TEST_FIXTURE_PLUGIN_DIR}")
