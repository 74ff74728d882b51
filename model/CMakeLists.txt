# model: building an immutable Model from the configuration (the layered TOML files, the key
# checks and their messages, the implant builders and their surface fits, STL and trial-table
# readers, the measured ground reaction's registration, the balanced trunk, the embedded data
# and the build's provenance).
add_library(genu_model
  balance.cc
  build_bearing.cc
  build_activity.cc
  build_placement.cc
  build_segments.cc
  build_soft_tissue.cc
  config.cc
  config_files.cc
  embedded.cc
  ground_reaction_reader.cc
  implant_geometry.cc
  implant_mesh.cc
  implant_parametric.cc
  key_schema.cc
  mesh_steps.cc
  model_builder.cc
  shared_parts.cc
  stl.cc
  surface_fit.cc
  trial_table.cc
)
genu_embed_files(genu_model ${GENU_DATA_FILES})
target_link_libraries(genu_model PUBLIC genu_engine genu_infra tomlplusplus::tomlplusplus)
