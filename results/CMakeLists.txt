# results: the HDF5 schema, derived outcomes, reports and plots.
add_library(genu_results
  geometry_export.cc
  view_export.cc
  report.cc
  run_file.cc
)
target_link_libraries(genu_results PUBLIC genu_model genu_infra)
