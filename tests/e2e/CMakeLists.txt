# The viewer's tests: node's test runner for the pure modules (tests/web), the browser
# end-to-end tests (tests/e2e/run.sh: the real rollout-server + headless Chromium) and the
# gallery's claims (tests/gallery/run.sh: the real rollout-server).
option(ROLLOUT_E2E "Register the viewer's node and browser tests with CTest" ON)

if(TARGET rollout-server AND ROLLOUT_E2E)
  find_program(ROLLOUT_NODE node REQUIRED)
  add_test(NAME "web: unit (node --test tests/web)"
           COMMAND ${ROLLOUT_NODE} --test ${PROJECT_SOURCE_DIR}/tests/web
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME "web: e2e (chromium)"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:rollout-server>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties("web: e2e (chromium)" PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  set_tests_properties("web: unit (node --test tests/web)" PROPERTIES TIMEOUT 120)
  # Every gallery entry (api/figures.json) from a clean database, its claim asserted; no browser.
  add_test(NAME "web: gallery (every figure's claim)"
           COMMAND ${PROJECT_SOURCE_DIR}/tests/gallery/run.sh $<TARGET_FILE:rollout-server>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties("web: gallery (every figure's claim)" PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
endif()
