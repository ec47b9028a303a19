recoil_add_plugin(countup KIND trigger SOURCES countup.cpp)
target_link_libraries(trigger_countup PRIVATE recoil_plugin_common)
