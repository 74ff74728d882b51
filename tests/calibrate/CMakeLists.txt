genu_test(calibrate_tests SOURCES solvers_test.cc LIBS genu_calibrate LABELS unit)
genu_test(calibration_tests SOURCES calibration_test.cc LIBS genu_calibrate LABELS calibrate)
genu_test(calibration_fit_tests SOURCES identifiability_test.cc LIBS genu_calibrate LABELS calibrate)
genu_test(calibrate_cli_tests SOURCES calibrate_cli_test.cc LIBS genu_engine LABELS calibrate)
