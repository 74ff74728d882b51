genu_test(sweep_tests SOURCES parallel_test.cc designs_test.cc analysis_test.cc sweep_file_test.cc LIBS genu_sweep LABELS unit)
genu_test(sweep_runner_tests SOURCES runner_test.cc kill_resume_test.cc mpi_test.cc durability_test.cc LIBS genu_sweep LABELS sweep)
target_compile_definitions(sweep_runner_tests PRIVATE GENU_MPIEXEC="${MPIEXEC_EXECUTABLE}")
