# model: building an immutable Model from the configuration (the layered TOML files, the key
# checks and their messages, the implant builders and their surface fits, STL and trial-table
# readers, the measured ground reaction's registration, the balanced trunk, the embedded data
# and the build's provenance).
add_library(genu_model
  balance.cc
  build_activity.cc
  build_placement.cc
  build_segments.cc
  build_soft_tissue.cc
  config.cc
  embedded.cc
  ground_reaction_reader.cc
  implant_mesh.cc
  implant_pcr.cc
  model_builder.cc
  shared_parts.cc
  stl.cc
  surface_fit.cc
  trial_table.cc
  version.cc
)
genu_embed_files(genu_model ${GENU_DATA_FILES})
target_link_libraries(genu_model PUBLIC genu_engine tomlplusplus::tomlplusplus)
target_compile_definitions(genu_model PRIVATE
  GENU_VERSION="${PROJECT_VERSION}" GENU_BUILD_FLAGS="${GENU_BUILD_FLAGS}")

# The git commit is read at build time so that a rebuild after a commit reports it.
add_custom_target(genu_git_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_version.cc
          -P ${PROJECT_SOURCE_DIR}/cmake/GenuGitVersion.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_version.cc)
target_sources(genu_model PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/git_version.cc)
add_dependencies(genu_model genu_git_version)
