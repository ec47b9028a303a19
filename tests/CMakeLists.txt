# The test suite: CTest + GoogleTest. Physics is checked against closed forms.
#   physics/      BulletWorld, VecEnv and the mixer against closed-form results
#   allocation/   no heap allocation in a step that ends no episode (counting operator new)
#   scenario/     scenario and plugin-configuration errors, --set overrides
#   host/         plugin loading and misbehaving plugins
#   integration/  rollout determinism and the `recoil` command end to end
#   pipeline/     typed evaluation configs, the aggregation, the sweep report, the figure choices
#   fixtures/     test-only plugins (built into their own folder) and scenarios
#   plugins/      the first-party plugins' own tests
#   regression/   golden results of the shipped scenarios and policies (label `regression`)
#   replay/       replay.html in headless chromium, episodes.mcap read back by @mcap/core
#   px4/          MAVLink 2 against node-mavlink, `recoil sitl` against a stand-in for PX4
#   deploy/       `recoil export`: C and ONNX against libtorch, in the loop, on a Cortex-M7
#   fuzz/         libFuzzer targets (a clang sub-build) and their kept crashing inputs
include(GoogleTest)
find_package(GTest REQUIRED)

# recoil_add_gtest(<target> SOURCES <files...> [LIBRARIES <libs...>])
function(recoil_add_gtest target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE recoil_test_support ${ARG_LIBRARIES})
  # Test executables stay out of build/bin, where only `recoil` belongs.
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # The plugins are loaded at run time, not linked: build them first.
  add_dependencies(${target} recoil_test_fixtures recoil_plugins)
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 30
                       PROPERTIES TIMEOUT 60 ENVIRONMENT "RECOIL_PLUGIN_PATH=")
endfunction()

add_subdirectory(fixtures)
add_subdirectory(physics)
add_subdirectory(allocation)  # the allocation-free step (a counting operator new)
add_subdirectory(scenario)
add_subdirectory(host)
add_subdirectory(integration)
add_subdirectory(evaluation)
add_subdirectory(classical)
add_subdirectory(bound)  # recoil bound: the optimiser and the bound
add_subdirectory(sweep)
add_subdirectory(pipeline)
add_subdirectory(replay)
add_subdirectory(px4)  # MAVLink 2 and `recoil sitl`
add_subdirectory(ulog)  # PX4 flight logs: rollout/eval --ulog, the reader, recoil identify
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/CMakeLists.txt)
  add_subdirectory(plugins)
endif()
if(RECOIL_WITH_TORCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/learning/CMakeLists.txt)
  add_subdirectory(learning)
endif()
# Golden results of the shipped policies need the mlp plugin and the trainer.
if(RECOIL_WITH_TORCH)
  add_subdirectory(regression)
  add_subdirectory(deploy)  # `recoil export`
endif()
# The SDK from a plugin author's side: install, build outside the tree, load.
add_subdirectory(sdk)
# The repository stands alone: no reference outside it, no broken doc link.
add_test(NAME Docs.NoFileRefersOutsideTheRepositoryAndEveryDocLinkResolves
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/self_contained.sh ${PROJECT_SOURCE_DIR})
# A licence, a notice, and a changelog whose newest version recoil reports.
add_test(NAME Docs.LicenceNoticeAndChangelogMatchTheReportedVersion
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/release_files.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:recoil>)
add_test(NAME Docs.NoShippedFileUnderScenariosCarriesAnAbsolutePath
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/no_absolute_paths.sh ${PROJECT_SOURCE_DIR})
# The layers keep their direction: output/ includes nothing of the pipeline, config/ nothing of the simulation.
add_test(NAME Layers.OutputIncludesNoPipelineAndConfigNoSimulation
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/include_layers.sh ${PROJECT_SOURCE_DIR})
add_test(NAME Layers.ABackEdgePutIntoACopyOfTheTreeIsFound
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/include_layers.sh --self-test ${PROJECT_SOURCE_DIR})
# libFuzzer on the scenario, policy-file and checkpoint readers (a clang sub-build).
include(fuzz/ci.cmake)
