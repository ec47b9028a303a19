# The classical baselines: the oracle's LQ arithmetic against brute force, the
# parameter search, and both controllers in the full simulation.
recoil_add_gtest(recoil_classical_tests SOURCES preview_lq_test.cpp tuning_test.cpp classical_policies_test.cpp)
target_include_directories(recoil_classical_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/policy/lq_oracle)
if(RECOIL_WITH_TORCH)
  target_compile_definitions(recoil_classical_tests PRIVATE RECOIL_WITH_TORCH=1)  # the IT-Policy beside the oracle
endif()

# Bad values of the new keys: one line naming the key (and file:line for a range).
add_test(NAME ClassicalPolicies.BadKeyValuesAreRefusedNamingTheKey
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_keys.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
set_tests_properties(ClassicalPolicies.BadKeyValuesAreRefusedNamingTheKey PROPERTIES TIMEOUT 300)

# `recoil tune`: a constraint honoured (and kept when the winner flies again), the tuned policy file flown by eval.
add_test(NAME ClassicalPolicies.TuneHonoursItsConstraintAndItsPolicyFileFlies
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tune_constraint_and_policy_file.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
set_tests_properties(ClassicalPolicies.TuneHonoursItsConstraintAndItsPolicyFileFlies PROPERTIES TIMEOUT 300)
