# sweep: many variants in parallel with oneTBB, streamed to one HDF5 file.
add_library(genu_sweep
  analysis.cc
  designs.cc
  journal.cc
  parallel.cc
  record.cc
  runner.cc
  spec.cc
  sweep_file.cc
)
target_link_libraries(genu_sweep PUBLIC genu_results TBB::tbb)
