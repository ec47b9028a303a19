# Its own executable: it replaces the global operator new with a counting one.
recoil_add_gtest(recoil_allocation_tests SOURCES step_allocation_test.cpp)
