# The SDK as a plugin author meets it: install, build an example outside the tree, load it.
add_test(NAME sdk_out_of_tree_example_builds_and_loads
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_example.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:recoil>)
set_tests_properties(sdk_out_of_tree_example_builds_and_loads PROPERTIES TIMEOUT 300)
