# The 3-D run viewer: the page's data from the library (GoogleTest), and the page itself in
# Debian's headless Chromium (browser_test.mjs, with playwright-core from the viewer's
# packages), skipped (exit 77) without Chromium or without the viewer in this build.
softpinch_add_test(test_view test_view.cpp)
target_link_libraries(test_view PRIVATE softpinch::app)
target_compile_definitions(test_view PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>")
add_dependencies(test_view softpinch)

if(SOFTPINCH_BUILD_VIEWER)
  add_test(NAME viewer_browser
           COMMAND ${SOFTPINCH_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs
                   --softpinch $<TARGET_FILE:softpinch> --modules ${PROJECT_BINARY_DIR}/viewer/node_modules
                   --work ${CMAKE_CURRENT_BINARY_DIR}/browser)
else()
  add_test(NAME viewer_browser
           COMMAND sh -c "echo 'SKIP: this build has no viewer (SOFTPINCH_BUILD_VIEWER is off: npm or node was not found when it was configured)'; exit 77")
endif()
set_tests_properties(viewer_browser PROPERTIES SKIP_RETURN_CODE 77)
