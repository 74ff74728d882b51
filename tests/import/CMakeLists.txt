genu_test(import_tests
  SOURCES
    picked_points_test.cc
  LIBS genu_import
  LABELS unit)

# The Grand Challenge JW import end to end on the shared data (skips without it).
genu_test(grand_challenge_tests SOURCES grand_challenge_test.cc LIBS genu_import LABELS import)

# The OpenSim import: bad input (unit), and the DM model end to end against an independent Python
# computation (needs GENU_PYTHON with numpy and the shared data; skips without them).
genu_test(osim_import_tests SOURCES osim_test.cc LIBS genu_import LABELS unit)
genu_test(osim_dm_import_tests SOURCES osim_dm_test.cc LIBS genu_import LABELS import)
