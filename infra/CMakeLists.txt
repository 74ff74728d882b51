# infra: what several layers share and none owns: bad-input errors, the parallel map, sealed
# records and the write-ahead journal, durable writes and the output lock, the checked HDF5
# layer, specification reading (problem collection, TOML quoting), sampling designs, and the
# build's provenance. Depends on no other folder of genu.
add_library(genu_infra
  designs.cc
  durable.cc
  h5.cc
  interpolate.cc
  journal.cc
  parallel.cc
  quoting.cc
  record_codec.cc
  spec_reading.cc
  version.cc
)
target_link_libraries(genu_infra PUBLIC Eigen3::Eigen TBB::tbb tomlplusplus::tomlplusplus
  ${HDF5_C_LIBRARIES})
target_include_directories(genu_infra SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(genu_infra PUBLIC ${HDF5_DEFINITIONS})
target_compile_definitions(genu_infra PRIVATE
  GENU_VERSION="${PROJECT_VERSION}" GENU_BUILD_FLAGS="${GENU_BUILD_FLAGS}")

# The git commit is read at build time so that a rebuild after a commit reports it.
add_custom_target(genu_git_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_version.cc
          -P ${PROJECT_SOURCE_DIR}/cmake/GenuGitVersion.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_version.cc)
target_sources(genu_infra PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/git_version.cc)
add_dependencies(genu_infra genu_git_version)
