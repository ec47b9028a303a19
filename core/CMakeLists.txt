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
  src/diagnostics.cpp
  src/evaluation.cpp
  src/input_file.cpp
  src/output_file.cpp
  src/plugin_instance.cpp
  src/plugin_library.cpp
  src/rollout.cpp
  src/scenario.cpp
  src/sweep.cpp
  src/sweep_results.cpp
  src/table_reader.cpp
  src/thread_pool.cpp
  src/vec_env.cpp
)
target_include_directories(recoil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recoil_core
  PUBLIC recoil_sdk Eigen3::Eigen tomlplusplus::tomlplusplus Threads::Threads
  PRIVATE PkgConfig::BULLET Boost::filesystem ${CMAKE_DL_LIBS})
target_compile_definitions(recoil_core PRIVATE RECOIL_INSTALL_PLUGIN_RELDIR="${CMAKE_INSTALL_LIBDIR}/recoil/plugins")
