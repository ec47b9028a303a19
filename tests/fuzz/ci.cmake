# From the main build: the fuzz targets are built by clang in a sub-build
# (build/fuzz, part of `cmake --build build`), and CTest runs each for
# RECOIL_FUZZ_SECONDS after replaying the kept crashing inputs.
option(RECOIL_FUZZ_TESTS "Build the libFuzzer targets in build/fuzz (clang) and run them in CTest" ON)
set(RECOIL_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz target runs in CTest")
if(NOT RECOIL_FUZZ_TESTS)
  return()
endif()
find_program(RECOIL_CLANG clang)
find_program(RECOIL_CLANGXX clang++)
if(RECOIL_CLANG)
  execute_process(COMMAND ${RECOIL_CLANG} -print-resource-dir OUTPUT_VARIABLE clang_resources OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
if(NOT RECOIL_CLANG OR NOT RECOIL_CLANGXX OR NOT EXISTS "${clang_resources}/lib/linux/libclang_rt.fuzzer-${CMAKE_SYSTEM_PROCESSOR}.a")
  message(FATAL_ERROR "The fuzz tests need clang and libFuzzer (Debian: clang libclang-rt-14-dev, which "
                      "tools/bootstrap.sh installs); or configure with -DRECOIL_FUZZ_TESTS=OFF")
endif()
include(ExternalProject)
ExternalProject_Add(recoil_fuzzers
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${PROJECT_BINARY_DIR}/fuzz
  CMAKE_ARGS -DRECOIL_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRECOIL_WITH_TORCH=${RECOIL_WITH_TORCH}
             -DCMAKE_C_COMPILER=${RECOIL_CLANG} -DCMAKE_CXX_COMPILER=${RECOIL_CLANGXX}
             -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER} -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON)  # the sub-build decides itself what changed

set(run_fuzzers ${CMAKE_CURRENT_LIST_DIR}/run_fuzzers.sh)
add_test(NAME Fuzz.ScenarioReaderWithSetOverrides
  COMMAND ${run_fuzzers} ${PROJECT_BINARY_DIR}/fuzz ${RECOIL_FUZZ_SECONDS} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:recoil> scenario_reader)
set_tests_properties(Fuzz.ScenarioReaderWithSetOverrides PROPERTIES TIMEOUT 300)
add_test(NAME Fuzz.CurveFileReader
  COMMAND ${run_fuzzers} ${PROJECT_BINARY_DIR}/fuzz ${RECOIL_FUZZ_SECONDS} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:recoil> curve_file_reader)
add_test(NAME Fuzz.SweepReaderWithShard
  COMMAND ${run_fuzzers} ${PROJECT_BINARY_DIR}/fuzz ${RECOIL_FUZZ_SECONDS} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:recoil> sweep_reader)
set_tests_properties(Fuzz.CurveFileReader Fuzz.SweepReaderWithShard PROPERTIES TIMEOUT 300)
if(RECOIL_WITH_TORCH)
  add_test(NAME Fuzz.PolicyFileAndCheckpointReaders
    COMMAND ${run_fuzzers} ${PROJECT_BINARY_DIR}/fuzz ${RECOIL_FUZZ_SECONDS} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:recoil> policy_file_readers)
  set_tests_properties(Fuzz.PolicyFileAndCheckpointReaders PROPERTIES TIMEOUT 420)
endif()
