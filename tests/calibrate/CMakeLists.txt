genu_test(calibrate_tests SOURCES solvers_test.cc LIBS genu_calibrate LABELS unit)
genu_test(calibration_tests SOURCES calibration_test.cc LIBS genu_calibrate LABELS calibrate)
