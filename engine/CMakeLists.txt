# engine: the forward solution model (kinematics, force elements, contact, dynamics, integrator).
add_library(genu_engine
  articular_contact.cc
  balance.cc
  config.cc
  contact.cc
  controller.cc
  convex_hull.cc
  dynamics.cc
  embedded.cc
  forward.cc
  ground_reaction.cc
  hip_closure.cc
  hip_spring.cc
  implant_mesh.cc
  implant_pcr.cc
  integrator.cc
  inverse.cc
  kinematics.cc
  ligament.cc
  ligaments.cc
  model_builder.cc
  muscles.cc
  outputs.cc
  polynomial_surface.cc
  posture.cc
  settle.cc
  shared_parts.cc
  simulate.cc
  stl.cc
  time_series.cc
  trial_table.cc
  version.cc
  workspace.cc
  wrapping.cc
)
genu_embed_files(genu_engine ${GENU_DATA_FILES})
target_link_libraries(genu_engine PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus)
target_compile_definitions(genu_engine PRIVATE
  GENU_VERSION="${PROJECT_VERSION}" GENU_BUILD_FLAGS="${GENU_BUILD_FLAGS}")

# The contact kernel (the hot loop): its reductions use OpenMP SIMD pragmas; sqrt must not set
# errno and FP operations must not be assumed to trap, so that its loops if-convert and
# vectorize (neither changes results). GENU_VECTORIZE_REPORT prints what GCC vectorized in it.
set(_genu_contact_options -fopenmp-simd -fno-math-errno -fno-trapping-math)
if(GENU_VECTORIZE_REPORT)
  list(APPEND _genu_contact_options -fopt-info-vec-optimized -fopt-info-vec-missed)
endif()
set_source_files_properties(contact.cc PROPERTIES COMPILE_OPTIONS "${_genu_contact_options}")

# The git commit is read at build time so that a rebuild after a commit reports it.
add_custom_target(genu_git_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_version.cc
          -P ${PROJECT_SOURCE_DIR}/cmake/GenuGitVersion.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_version.cc)
target_sources(genu_engine PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/git_version.cc)
add_dependencies(genu_engine genu_git_version)
