# `recoil export`: the exported C and ONNX against libtorch, the exported
# plugin in `recoil eval`, the C on a flight-controller target, bad input.
find_program(RECOIL_NODE node)
find_program(RECOIL_ARM_GCC arm-none-eabi-gcc)

# Without libtorch: the protobuf encoder, the C literals, the header and PX4-module writers.
recoil_add_gtest(deploy_writer_tests SOURCES protobuf_writer_test.cpp c_header_test.cpp LIBRARIES recoil_deploy_writers)

add_executable(deploy_tests exported_policy_test.cpp)
target_link_libraries(deploy_tests PRIVATE GTest::gtest_main recoil_deploy recoil_learning ${CMAKE_DL_LIBS})
target_compile_definitions(deploy_tests PRIVATE
  RECOIL_PLUGIN_DIR="${RECOIL_PLUGIN_OUTPUT_DIR}" RECOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RECOIL_C_COMPILER="${CMAKE_C_COMPILER}" RECOIL_NODE="${RECOIL_NODE}")
set_target_properties(deploy_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(deploy_tests recoil_plugins)
gtest_discover_tests(deploy_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "RECOIL_PLUGIN_PATH=")

# Batch-1 inference: the exported C beside libtorch through the mlp plugin.
add_executable(export_bench export_bench.cpp)
target_link_libraries(export_bench PRIVATE recoil_deploy recoil_learning ${CMAKE_DL_LIBS})
target_compile_definitions(export_bench PRIVATE
  RECOIL_PLUGIN_DIR="${RECOIL_PLUGIN_OUTPUT_DIR}" RECOIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RECOIL_C_COMPILER="${CMAKE_C_COMPILER}" RECOIL_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
target_include_directories(export_bench PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
set_target_properties(export_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(export_bench recoil_plugins)
add_test(NAME ExportBench.RunsAndReportsNanosecondsPerCall COMMAND export_bench --quick)
set_tests_properties(ExportBench.RunsAndReportsNanosecondsPerCall PROPERTIES TIMEOUT 300 ENVIRONMENT "RECOIL_PLUGIN_PATH=")

add_test(NAME ExportCommand.RejectsBadInputWithOneLineAndLeavesNoPartialExport
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export_command_bad_input.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${CMAKE_C_COMPILER})
set_tests_properties(ExportCommand.RejectsBadInputWithOneLineAndLeavesNoPartialExport PROPERTIES TIMEOUT 120)

add_test(NAME ExportedC.CompilesForACortexM7WithNoDependencyBeyondMath
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/arm_target_compiles.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          "${RECOIL_ARM_GCC}")
set_tests_properties(ExportedC.CompilesForACortexM7WithNoDependencyBeyondMath PROPERTIES TIMEOUT 120)

add_test(NAME ExportedPlugin.FliesThePaperProtocolLikeThePt
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/exported_plugin_flies_like_pt.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:recoil>)
set_tests_properties(ExportedPlugin.FliesThePaperProtocolLikeThePt PROPERTIES TIMEOUT 600 ENVIRONMENT "RECOIL_PLUGIN_PATH=")

add_test(NAME ExportedHeader.CarriesTheTrainingScenarioValues
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/export_header_values.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${CMAKE_C_COMPILER})
set_tests_properties(ExportedHeader.CarriesTheTrainingScenarioValues PROPERTIES TIMEOUT 120 ENVIRONMENT "RECOIL_PLUGIN_PATH=")

add_test(NAME ExportedPx4Module.IsWrittenAndItsObservationCodeMatchesTheHeader
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/px4_module_skeleton.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          ${CMAKE_C_COMPILER})
set_tests_properties(ExportedPx4Module.IsWrittenAndItsObservationCodeMatchesTheHeader PROPERTIES TIMEOUT 120
                     ENVIRONMENT "RECOIL_PLUGIN_PATH=")
