# engine: the run-time forward solution model (kinematics, force elements, contact, dynamics,
# integrator, settling, outputs) on an immutable Model. Eigen only: building a Model from the
# configuration is model/ (tests/architecture_test.py keeps engine/ free of its headers).
add_library(genu_engine
  articular_contact.cc
  bearing.cc
  contact.cc
  point_cloud.cc
  controller.cc
  convex_hull.cc
  dynamics.cc
  forward.cc
  ground_reaction.cc
  hip_closure.cc
  hip_spring.cc
  integrator.cc
  inverse.cc
  kinematics.cc
  ligament.cc
  ligaments.cc
  ml_spring.cc
  model.cc
  muscles.cc
  outputs.cc
  polynomial_surface.cc
  posture.cc
  settle.cc
  simulate.cc
  time_series.cc
  workspace.cc
  wrapping.cc
)
target_link_libraries(genu_engine PUBLIC Eigen3::Eigen)

# The contact kernel (the hot loop): its reductions use OpenMP SIMD pragmas; sqrt must not set
# errno and FP operations must not be assumed to trap, so that its loops if-convert and
# vectorize (neither changes results). GENU_VECTORIZE_REPORT prints what GCC vectorized in it.
set(_genu_contact_options -fopenmp-simd -fno-math-errno -fno-trapping-math)
if(GENU_VECTORIZE_REPORT)
  list(APPEND _genu_contact_options -fopt-info-vec-optimized -fopt-info-vec-missed)
endif()
set_source_files_properties(contact.cc PROPERTIES COMPILE_OPTIONS "${_genu_contact_options}")
