# The SDK: what a plugin author compiles against (header-only, installed).
add_library(recoil_sdk INTERFACE)
add_library(recoil::sdk ALIAS recoil_sdk)
target_include_directories(recoil_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(recoil_sdk INTERFACE cxx_std_20)
set_target_properties(recoil_sdk PROPERTIES EXPORT_NAME sdk)

# The simulation core: world, airframes, vector environment, plugin host, scenario.
add_library(recoil_core STATIC
  # The simulation: the hot loop (vec_env.cpp), the episode draws, the task (reward, termination),
  # snapshots, Bullet, threads.
  src/simulation/plugin_output_checks.cpp
  src/simulation/bullet_world.cpp
  src/simulation/state_snapshot.cpp
  src/simulation/task.cpp
  src/simulation/thread_pool.cpp
  src/simulation/vec_env.cpp
  src/simulation/vec_env_observation.cpp
  src/simulation/vec_env_state.cpp
  src/simulation/episode_draws.cpp
  src/simulation/plugin_resolution.cpp
  src/simulation/plugin_bench.cpp
  # The plugin host: loading, checking and calling plugins.
  src/plugin_host/plugin_crash.cpp
  src/plugin_host/plugin_instance.cpp
  src/plugin_host/plugin_library.cpp
  # Configuration: the scenario reader and its diagnostics, the airframe's parameters.
  src/config/airframe_params.cpp
  src/config/diagnostics.cpp
  src/config/input_file.cpp
  src/config/scenario.cpp
  src/config/mission_keys.cpp
  src/config/scenario_overrides.cpp
  src/config/table_reader.cpp
  src/config/world.cpp
  # The pipeline: rollouts, evaluation and its report, sweeps and theirs, figures, tuning, bench.
  src/pipeline/bench.cpp
  src/pipeline/child_process.cpp
  src/pipeline/eval_config.cpp
  src/pipeline/evaluation.cpp
  src/pipeline/evaluation_run.cpp
  src/pipeline/evaluation_summary.cpp
  src/pipeline/figures.cpp
  src/pipeline/policy_world.cpp
  src/pipeline/replay_input.cpp
  src/pipeline/robustness.cpp
  src/pipeline/rollout.cpp
  src/pipeline/sweep.cpp
  src/pipeline/sweep_report.cpp
  src/pipeline/sweep_results.cpp
  src/pipeline/sweep_run.cpp
  src/pipeline/tuning.cpp
  src/pipeline/tuning_files.cpp
  src/pipeline/validation.cpp
  # Outputs: files written atomically, provenance, data dictionary, replay, MCAP.
  src/output/data_dictionary.cpp
  src/output/json_writer.cpp
  src/output/mcap_writer.cpp
  src/output/output_file.cpp
  src/output/provenance.cpp
  src/output/recording.cpp
  src/output/replay.cpp
  # PX4: MAVLink 2 (our codec and its message table) and `recoil sitl`.
  src/px4/mavlink.cpp
  src/px4/mavlink_messages.cpp
  src/px4/sitl.cpp
  src/px4/sitl_model.cpp
  src/px4/tcp_link.cpp
  # PX4: ULog flight logs written and read, and what a flight log identifies.
  src/px4/identify.cpp
  src/px4/ulog_flight_log.cpp
  src/px4/ulog_folder.cpp
  src/px4/ulog_reader.cpp
  src/px4/ulog_writer.cpp
  src/output/replay_airframe.cpp
  # The bound: the best flight found with perfect knowledge (`recoil bound`).
  src/bound/bound_condition.cpp
  src/bound/bound_figure.cpp
  src/bound/bound_report.cpp
  src/bound/episode_problem.cpp
  src/bound/levenberg_marquardt.cpp
  src/bound/warned_problem.cpp
)
target_include_directories(recoil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The version and git commit that provenance.toml records, refreshed at every
# build (the header is rewritten only when they change).
set(build_info ${CMAKE_CURRENT_BINARY_DIR}/generated/recoil_build_info.hpp)
add_custom_target(recoil_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${build_info} -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${build_info}
  COMMENT "Recording the version and git commit")
add_dependencies(recoil_core recoil_build_info)
target_include_directories(recoil_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(recoil_core
  PUBLIC recoil_sdk Eigen3::Eigen tomlplusplus::tomlplusplus Threads::Threads
  PRIVATE PkgConfig::BULLET Boost::filesystem ${CMAKE_DL_LIBS})
target_compile_definitions(recoil_core PRIVATE RECOIL_INSTALL_PLUGIN_RELDIR="${CMAKE_INSTALL_LIBDIR}/recoil/plugins"
  RECOIL_INSTALL_REPLAY_RELDIR="${RECOIL_REPLAY_RELDIR}")
