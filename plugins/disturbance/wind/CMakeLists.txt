recoil_add_plugin(wind KIND disturbance SOURCES wind.cpp)
target_link_libraries(disturbance_wind PRIVATE recoil_plugin_common)
