# Golden results of the shipped scenarios and policies (CTest label
# `regression`). tools/update-golden.sh regenerates golden/ on purpose.
add_executable(recoil_regression_tests regression_test.cpp golden_table.cpp)
target_link_libraries(recoil_regression_tests PRIVATE recoil_test_support)
set_target_properties(recoil_regression_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(recoil_regression_tests PRIVATE RECOIL_TEST_BINARY="$<TARGET_FILE:recoil>")
add_dependencies(recoil_regression_tests recoil recoil_plugins)
# RECOIL_UPDATE_GOLDEN passes through from ctest's caller.
gtest_discover_tests(recoil_regression_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 400 LABELS regression ENVIRONMENT "RECOIL_PLUGIN_PATH=")

# The comparison itself, against hand-made tables.
add_executable(recoil_golden_table_tests golden_table_test.cpp golden_table.cpp)
target_link_libraries(recoil_golden_table_tests PRIVATE GTest::gtest_main)
set_target_properties(recoil_golden_table_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
gtest_discover_tests(recoil_golden_table_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS regression)
