# `recoil export`: a trained policy as dependency-free C99 (with a PX4-module
# skeleton) and as ONNX. The writers work on plain float arrays and build
# without libtorch (recoil_deploy_writers); only dense_policy.cpp, which reads
# the policy file, includes it; training_setup.cpp reads the training
# scenario with recoil_core.
add_library(recoil_deploy_writers STATIC
  src/c_export.cpp
  src/c_header.cpp
  src/onnx_export.cpp
  src/px4_module.cpp
  src/px4_observation.cpp
)
target_include_directories(recoil_deploy_writers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Header only, not the core's library: recoil's one number formatter (recoil/core/number_text.hpp).
target_include_directories(recoil_deploy_writers PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
target_compile_features(recoil_deploy_writers PUBLIC cxx_std_20)
# The ONNX file names its producer version and the exported plugin's CMakeLists.txt asks for this SDK
# (major.minor: the package is SameMinorVersion-compatible); the writers do not link the core, so both
# come as definitions.
target_compile_definitions(recoil_deploy_writers PRIVATE RECOIL_PROJECT_VERSION="${PROJECT_VERSION}"
                           RECOIL_SDK_VERSION="${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")

add_library(recoil_deploy STATIC
  src/dense_policy.cpp
  src/export.cpp
  src/training_setup.cpp
)
target_link_libraries(recoil_deploy PUBLIC recoil_deploy_writers PRIVATE recoil_policy_model recoil_core)
