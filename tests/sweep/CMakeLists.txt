recoil_add_gtest(recoil_sweep_tests SOURCES sweep_test.cpp)
add_test(NAME ReportCommand.TablesMeanAndStdOverSeedsAndNamesEveryJobLeftOut
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_fixture_sweep.sh $<TARGET_FILE:recoil>)
if(RECOIL_WITH_TORCH)  # the jobs train
  add_test(NAME SweepCommand.SigintAndSigtermStopTheJobsResumablyALockRefusesASecondSweepARerunResumes
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_stop_and_resume.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
  set_tests_properties(SweepCommand.SigintAndSigtermStopTheJobsResumablyALockRefusesASecondSweepARerunResumes
    PROPERTIES TIMEOUT 240)
  # SIGKILL of the sweep: every running training still writes its checkpoint.
  add_test(NAME SweepCommand.AKilledSweepsTrainingsFinishTheirEpochAndWriteTheirCheckpoints
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_killed.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
  set_tests_properties(SweepCommand.AKilledSweepsTrainingsFinishTheirEpochAndWriteTheirCheckpoints PROPERTIES TIMEOUT 240)
  # A real single-node Slurm (tools/slurm-test.sh starts and stops its daemons).
  add_test(NAME Slurm.TheEmittedJobArrayOfATinySweepReportsWhatALocalRunReports
    COMMAND ${PROJECT_SOURCE_DIR}/tools/slurm-test.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Slurm.TheEmittedJobArrayOfATinySweepReportsWhatALocalRunReports PROPERTIES TIMEOUT 600)
endif()
add_test(NAME SweepCommand.EveryJobIsCheckedBeforeAnythingIsListedEmittedOrWritten
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_checked_before_listing.sh $<TARGET_FILE:recoil> ${PROJECT_SOURCE_DIR}
          $<IF:$<BOOL:${RECOIL_WITH_TORCH}>,torch,notorch>)
