# results: the HDF5 schema, derived outcomes, reports and plots.
add_library(genu_results
  durable.cc
  geometry_export.cc
  view_export.cc
  h5.cc
  report.cc
  run_file.cc
)
target_link_libraries(genu_results PUBLIC genu_model ${HDF5_C_LIBRARIES})
target_include_directories(genu_results SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(genu_results PUBLIC ${HDF5_DEFINITIONS})
