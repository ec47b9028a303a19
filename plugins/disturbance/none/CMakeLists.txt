recoil_add_plugin(none KIND disturbance SOURCES none.cpp)
