# First-party plugins, one folder per plugin: plugins/<kind>/<name>/, each
# building <kind>_<name>.so into RECOIL_PLUGIN_OUTPUT_DIR.

# Helpers shared by the first-party plugins (config checks, trigger window).
# Not part of the SDK: third-party plugins need only recoil::sdk.
add_library(recoil_plugin_common INTERFACE)
target_include_directories(recoil_plugin_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(recoil_plugin_common INTERFACE recoil::sdk)

add_subdirectory(disturbance/none)
add_subdirectory(disturbance/recoil_impulse)
add_subdirectory(disturbance/constant_force)
add_subdirectory(disturbance/wind)
add_subdirectory(trigger/none)
add_subdirectory(trigger/pulse)
add_subdirectory(trigger/countdown)
add_subdirectory(trigger/countup)
add_subdirectory(controller/rate_pid)
add_subdirectory(policy/position_hold)
add_subdirectory(policy/anticipating_hold)
add_subdirectory(policy/lq_oracle)
if(RECOIL_WITH_TORCH)
  add_subdirectory(policy/mlp)
endif()
