# recoil bound: the optimiser against closed forms and central differences,
# and the bound never worse than the controllers on a small suite.
recoil_add_gtest(recoil_bound_tests SOURCES bound_test.cpp)
