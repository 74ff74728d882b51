# import: readers of other tools' subject and implant data (MeshLab picked points, the Grand
# Challenge data sets, OpenSim models) that write genu configuration files.
add_library(genu_import
  grand_challenge.cc
  osim.cc
  osim_contact.cc
  osim_document.cc
  osim_importer.cc
  osim_ligaments.cc
  osim_muscles.cc
  osim_skeleton.cc
  osim_wrap_objects.cc
  osim_writer.cc
  picked_points.cc
)
target_link_libraries(genu_import PUBLIC genu_model PRIVATE tinyxml2::tinyxml2)
