efish_test(viewer SOURCES test_viewer.cpp DEPS efish::viewer efish::studies PkgConfig::HTTPLIB
  LABELS unit)
target_compile_definitions(test_viewer PRIVATE EFISH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               EFISH_VIEWER_DIR="${EFISH_VIEWER_BUILD_DIR}")

# The page in headless Chromium (label `browser`): replay of a 2-D and a 3-D run, a live run,
# bad input. Registered when the install script's Chromium, Node.js and the page's npm packages
# (playwright-core among them) are there.
find_program(EFISH_NODE node)
set(EFISH_CHROMIUM_BIN /usr/bin/chromium)
if(EFISH_NODE AND EXISTS ${EFISH_CHROMIUM_BIN} AND EFISH_VIEWER_COMPLETE
   AND EXISTS ${PROJECT_SOURCE_DIR}/apps/efish/viewer/node_modules/playwright-core)
  add_test(NAME viewer_browser
           COMMAND ${EFISH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/test_view_browser.mjs
                   $<TARGET_FILE:efish> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/viewer/work)
  set_tests_properties(viewer_browser PROPERTIES LABELS "browser" TIMEOUT ${EFISH_TIMEOUT_900}
                       ENVIRONMENT "EFISH_CHROMIUM=${EFISH_CHROMIUM_BIN}")
else()
  message(STATUS "viewer_browser test not registered: needs node, ${EFISH_CHROMIUM_BIN} and "
                 "apps/efish/viewer/node_modules (scripts/install-deps.sh)")
endif()
