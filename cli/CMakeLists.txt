# The `genu` command-line tool.
add_executable(genu
  main.cc
  calibrate.cc
  config_commands.cc
  export_geometry.cc
  import_grand_challenge.cc
  import_osim.cc
  info.cc
  inverse.cc
  outcomes.cc
  report.cc
  run_config.cc
  simulate.cc
  summarize.cc
  sweep.cc
)
target_link_libraries(genu PRIVATE genu_calibrate genu_sweep genu_results genu_import genu_model CLI11::CLI11)
# The binary sits at the top of the build tree: build/genu.
set_target_properties(genu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
