genu_test(cli_tests SOURCES cli_test.cc LIBS genu_results LABELS cli)
add_dependencies(cli_tests genu)

genu_test(view_tests SOURCES view_test.cc LABELS cli)
add_dependencies(view_tests genu)

# The page of `genu view` in headless Chromium (tests/cli/view_browser_test.mjs, with
# puppeteer-core from viewer/node_modules): exit 77 (skipped) without node, Chromium, the npm
# packages or the built viewer assets.
find_program(GENU_NODE node)
if(GENU_NODE)
  add_test(NAME ViewBrowser.PageDrawsMovesAndPlots
           COMMAND ${GENU_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.mjs
                   --genu $<TARGET_FILE:genu> --work ${CMAKE_CURRENT_BINARY_DIR}/view_browser)
else()
  add_test(NAME ViewBrowser.PageDrawsMovesAndPlots
           COMMAND sh -c "echo 'SKIP: node is not installed (./setup.sh installs it)'; exit 77")
endif()
set_tests_properties(ViewBrowser.PageDrawsMovesAndPlots PROPERTIES
  LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 900)
