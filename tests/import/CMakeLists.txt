genu_test(import_tests
  SOURCES
    picked_points_test.cc
  LIBS genu_import
  LABELS unit)
