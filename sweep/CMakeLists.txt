# sweep: many variants in parallel with oneTBB, streamed to one HDF5 file; across processes
# with MPI when it is found (GENU_WITH_MPI).
add_library(genu_sweep
  analysis.cc
  record.cc
  runner.cc
  spec.cc
  sweep_file.cc
  sweep_view.cc
)
target_link_libraries(genu_sweep PUBLIC genu_results genu_infra)
if(GENU_WITH_MPI)
  target_sources(genu_sweep PRIVATE mpi_transport.cc)
  target_link_libraries(genu_sweep PUBLIC MPI::MPI_CXX)
  target_compile_definitions(genu_sweep PUBLIC GENU_WITH_MPI=1)
endif()
