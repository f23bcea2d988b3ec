# The 3-D run viewer's page in Debian's headless Chromium, as `softpinch view` serves it
# (browser_test.mjs, with playwright-core from the viewer's packages), skipped (exit 77)
# without Chromium or without the viewer in this build. (Its data: app/test_view.cpp.)

if(SOFTPINCH_VIEWER)
  add_test(NAME viewer_browser
           COMMAND ${SOFTPINCH_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs
                   --softpinch $<TARGET_FILE:softpinch> --modules ${PROJECT_BINARY_DIR}/viewer/node_modules
                   --work ${CMAKE_CURRENT_BINARY_DIR}/browser)
else()
  add_test(NAME viewer_browser
           COMMAND sh -c "echo 'SKIP: this build has no viewer (npm or node was not found when it was configured, or SOFTPINCH_BUILD_VIEWER is OFF)'; exit 77")
endif()
set_tests_properties(viewer_browser PROPERTIES SKIP_RETURN_CODE 77)
