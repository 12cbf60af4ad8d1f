# The deployment files (deploy/compose.yaml, deploy/k8s/) parsed with npm's `yaml` and checked
# against the real rollout-server (its --help, and started with each container's options) and the
# Dockerfile: node's test runner over tests/deploy/*.test.mjs, one CTest entry per file.
if(TARGET rollout-server)
  find_program(ROLLOUT_NODE node REQUIRED)
  file(GLOB deploy_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.test.mjs)
  foreach(test_file IN LISTS deploy_tests)
    get_filename_component(stem ${test_file} NAME_WE)
    set(name "deploy: ${stem} (deploy/ against rollout-server and the Dockerfile)")
    add_test(NAME "${name}"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties("${name}" PROPERTIES TIMEOUT 120 ENVIRONMENT
      "ROLLOUT_SERVER=$<TARGET_FILE:rollout-server>;ROLLOUT_NODE=${ROLLOUT_NODE}")
  endforeach()
endif()
