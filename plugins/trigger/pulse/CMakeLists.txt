recoil_add_plugin(pulse KIND trigger SOURCES pulse.cpp)
target_link_libraries(trigger_pulse PRIVATE recoil_plugin_common)
