recoil_add_gtest(recoil_pipeline_tests SOURCES
  eval_config_test.cpp
  evaluation_summary_test.cpp
  sweep_report_test.cpp
  figure_choices_test.cpp
  input_and_output_files_test.cpp
  child_process_test.cpp
  number_text_and_paths_test.cpp)
