# rollout's exports read back by the ecosystem's own readers from npm (@mcap/core, apache-arrow),
# the Foxglove endpoint driven by Foxglove's own client (@foxglove/ws-protocol over ws, the
# SceneUpdate schema from @foxglove/schemas) and the OpenAPI document checked by an independent
# validator
# (@seriousme/openapi-schema-validator): node's test runner over tests/interop/*.test.mjs, one
# CTest entry per file. The files get the fixture writer, the rollout CLI and rollout-server.
option(ROLLOUT_INTEROP "Register the interop tests (node readers of MCAP, Arrow, OpenAPI)" ON)

add_executable(rollout_interop_fixture write_fixture.cc)
target_link_libraries(rollout_interop_fixture PRIVATE rollout_api)
rollout_target_defaults(rollout_interop_fixture)

if(ROLLOUT_INTEROP AND TARGET rollout-server AND TARGET rollout)
  find_program(ROLLOUT_NODE node REQUIRED)
  file(GLOB interop_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.test.mjs)
  foreach(test_file IN LISTS interop_tests)
    get_filename_component(stem ${test_file} NAME_WE)
    set(name "interop: ${stem} (node readers)")
    add_test(NAME "${name}"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties("${name}" PROPERTIES TIMEOUT 300 ENVIRONMENT
      "ROLLOUT_INTEROP_FIXTURE=$<TARGET_FILE:rollout_interop_fixture>;ROLLOUT_CLI=$<TARGET_FILE:rollout>;ROLLOUT_SERVER=$<TARGET_FILE:rollout-server>;ROLLOUT_NODE=${ROLLOUT_NODE}")
  endforeach()
endif()
