# recoil bound: the optimiser against closed forms and central differences,
# and the bound never worse than the controllers on a small suite.
recoil_add_gtest(recoil_bound_tests SOURCES bound_test.cpp)
target_include_directories(recoil_bound_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src/bound)  # the episode problem
