# libFuzzer targets, built only in a tree of their own with clang and
# AddressSanitizer + UndefinedBehaviorSanitizer:
#   cmake -S . -B build-fuzz -DRECOIL_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz -j2
#   tests/fuzz/run_fuzzers.sh build-fuzz 600    # 600 s each (CI: tests/fuzz via the main build)
# Only the readers are compiled here, from the same sources as the real build:
# scenarios (with --set), force curves, sweeps, policy files and checkpoints.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RECOIL_FUZZ=ON needs clang (libFuzzer): -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()
set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-fsanitize=fuzzer-no-link ${sanitizers} -g)
add_link_options(${sanitizers})
set(core ${PROJECT_SOURCE_DIR}/core)

# The scenario reader (TOML, --set, every section's checks).
add_library(recoil_fuzz_scenario STATIC
  ${core}/src/config/airframe_params.cpp ${core}/src/config/diagnostics.cpp ${core}/src/config/input_file.cpp
  ${core}/src/config/scenario.cpp ${core}/src/config/scenario_overrides.cpp ${core}/src/config/table_reader.cpp
  ${core}/src/config/world.cpp ${core}/src/config/mission_keys.cpp)
target_include_directories(recoil_fuzz_scenario PUBLIC ${core}/include)
target_link_libraries(recoil_fuzz_scenario PUBLIC tomlplusplus::tomlplusplus Eigen3::Eigen)
add_executable(scenario_reader_fuzz scenario_reader_fuzz.cpp)
target_link_libraries(scenario_reader_fuzz PRIVATE recoil_fuzz_scenario -fsanitize=fuzzer)

# recoil_impulse's tabulated force curve reader (curve_file).
set(recoil_impulse ${PROJECT_SOURCE_DIR}/plugins/disturbance/recoil_impulse)
add_executable(curve_file_reader_fuzz curve_file_reader_fuzz.cpp ${recoil_impulse}/force_curve.cpp)
target_include_directories(curve_file_reader_fuzz PRIVATE ${recoil_impulse})
target_link_libraries(curve_file_reader_fuzz PRIVATE recoil_fuzz_scenario -fsanitize=fuzzer)

# The sweep file reader, the job grid and --shard.
add_executable(sweep_reader_fuzz sweep_reader_fuzz.cpp ${core}/src/pipeline/sweep.cpp ${core}/src/pipeline/child_process.cpp)
target_link_libraries(sweep_reader_fuzz PRIVATE recoil_fuzz_scenario -fsanitize=fuzzer)

if(NOT RECOIL_WITH_TORCH)
  return()
endif()
# policy.pt and checkpoint.pt. C++17: clang 14's C++20 mode cannot read
# libtorch's headers (these sources are kept C++17-clean for it).
find_package(Torch REQUIRED)
add_library(recoil_fuzz_policy STATIC
  ${core}/learning/src/archive_check.cpp ${core}/learning/src/pickle_walk.cpp ${core}/learning/src/checkpoint.cpp
  ${core}/learning/src/networks.cpp
  ${core}/learning/src/policy_file.cpp ${core}/src/config/input_file.cpp
  ${core}/learning/src/running_normalizer.cpp)
set_target_properties(recoil_fuzz_policy PROPERTIES CXX_STANDARD 17)
target_include_directories(recoil_fuzz_policy PUBLIC ${core}/include ${core}/learning/include)
find_package(ZLIB REQUIRED)
target_link_libraries(recoil_fuzz_policy PUBLIC tomlplusplus::tomlplusplus ${TORCH_LIBRARIES} ZLIB::ZLIB)
add_executable(policy_file_readers_fuzz policy_file_readers_fuzz.cpp)
set_target_properties(policy_file_readers_fuzz PROPERTIES CXX_STANDARD 17)
target_link_libraries(policy_file_readers_fuzz PRIVATE recoil_fuzz_policy -fsanitize=fuzzer)
