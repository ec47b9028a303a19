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
  src/airframe.cpp
  src/bullet_world.cpp
  src/child_process.cpp
  src/data_dictionary.cpp
  src/diagnostics.cpp
  src/evaluation.cpp
  src/tuning.cpp
  src/input_file.cpp
  src/mcap_writer.cpp
  src/output_file.cpp
  src/plugin_instance.cpp
  src/plugin_library.cpp
  src/provenance.cpp
  src/recording.cpp
  src/replay.cpp
  src/rollout.cpp
  src/scenario.cpp
  src/table_reader.cpp
  src/thread_pool.cpp
  src/vec_env.cpp
  src/vec_env_state.cpp
  src/state_snapshot.cpp
  # The pipeline: evaluation and its report, sweeps and theirs, the figures.
  src/pipeline/eval_config.cpp
  src/pipeline/evaluation_run.cpp
  src/pipeline/evaluation_summary.cpp
  src/pipeline/figures.cpp
  src/pipeline/sweep.cpp
  src/pipeline/sweep_report.cpp
  src/pipeline/sweep_results.cpp
  src/pipeline/sweep_run.cpp
  src/pipeline/validation.cpp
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
