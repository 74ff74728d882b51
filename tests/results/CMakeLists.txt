genu_test(results_tests SOURCES h5_test.cc report_test.cc run_file_test.cc durable_test.cc LIBS genu_results LABELS unit)
