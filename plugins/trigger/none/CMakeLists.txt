recoil_add_plugin(none KIND trigger SOURCES none.cpp)
