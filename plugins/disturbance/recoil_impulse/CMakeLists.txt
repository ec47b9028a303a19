# force_curve.cpp: the "tabulated" profile's CSV reader (also built into the fuzz tests);
# input_file.cpp: the one bounded reader of every input file (recoil/core/input_file.hpp).
recoil_add_plugin(recoil_impulse KIND disturbance SOURCES recoil_impulse.cpp force_curve.cpp
  ${PROJECT_SOURCE_DIR}/core/src/config/input_file.cpp)
target_link_libraries(disturbance_recoil_impulse PRIVATE recoil_plugin_common)
