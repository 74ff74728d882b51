# The `genu` command-line tool.
add_executable(genu
  main.cc
  calibrate.cc
  config_commands.cc
  export_geometry.cc
  import_grand_challenge.cc
  import_osim.cc
  info.cc
  inverse.cc
  outcomes.cc
  report.cc
  run_config.cc
  simulate.cc
  summarize.cc
  static_server.cc
  sweep.cc
  view.cc
)
target_link_libraries(genu PRIVATE genu_calibrate genu_sweep genu_results genu_import genu_model CLI11::CLI11)
# The binary sits at the top of the build tree: build/genu.
set_target_properties(genu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The viewer's bundle (viewer/dist, from ./setup.sh or `npm ci && npm run build` in viewer/),
# compiled into genu when it is there; CONFIGURE_DEPENDS re-runs CMake when files appear or
# vanish, so a bundle built after configuring is picked up by the next build. Without it genu
# still builds, and `genu view` says how to build the bundle (docs/viewer.md).
file(GLOB GENU_VIEWER_ASSETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/viewer/dist/*)
if(GENU_VIEWER_ASSETS)
  message(STATUS "genu view: embedding the viewer bundle (viewer/dist)")
else()
  message(STATUS "genu view: no viewer bundle in viewer/dist; genu view will say how to build it")
endif()
set(GENU_VIEWER_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)
string(REPLACE ";" "|" _genu_viewer_files "${GENU_VIEWER_ASSETS}")
add_custom_command(
  OUTPUT ${GENU_VIEWER_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${GENU_VIEWER_ASSETS_CC} "-DFILES=${_genu_viewer_files}"
          -P ${PROJECT_SOURCE_DIR}/cmake/GenuViewerAssetsScript.cmake
  DEPENDS ${GENU_VIEWER_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/GenuViewerAssetsScript.cmake
  COMMENT "Embedding the viewer bundle into genu"
  VERBATIM)
target_sources(genu PRIVATE ${GENU_VIEWER_ASSETS_CC})
