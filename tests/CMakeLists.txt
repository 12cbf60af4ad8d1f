# Catch2 2.13 (Debian, single header). One binary per layer; catch_discover_tests registers each
# TEST_CASE with CTest so `ctest -j` runs them in parallel.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(rollout_catch_main STATIC support/catch_main.cc)
target_link_libraries(rollout_catch_main PUBLIC Catch2::Catch2)
target_include_directories(rollout_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_include_directories(rollout_catch_main PUBLIC ${PROJECT_BINARY_DIR}/generated)

# CI (scripts/test.sh) compiles these binaries as unity builds: several test files become one
# translation unit, so two test files must not define helpers with the same name and signature
# (anonymous namespaces do not separate them). Name helpers after what they build
# (SyntheticRun, StoredBatch) or share them from tests/support.
function(rollout_test_binary name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc)
  if(NOT sources)
    return()
  endif()
  # catch_discover_tests keeps test names in CMake lists: a ';' or a bracket in a TEST_CASE name
  # silently merges or splits entries (one such entry once ran no test at all), so refuse them.
  foreach(source IN LISTS sources)
    file(STRINGS ${source} bad_names REGEX "TEST_CASE\\(\"[^\"]*[][;][^\"]*\"")
    if(bad_names)
      message(FATAL_ERROR "${source}: a TEST_CASE name contains ';', '[' or ']' (CTest lists cannot hold it)")
    endif()
  endforeach()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE rollout_catch_main ${ARGN})
  rollout_target_defaults(${name})
  # -w NoAssertions: a test case (or leaf SECTION) that executes no assertion fails, so a test
  # whose checks are all skipped by an early return or an empty loop cannot pass silently.
  # ${name}_PROPERTIES: more CTest properties of every test case of the binary.
  catch_discover_tests(${name} TEST_PREFIX "${dir}: " EXTRA_ARGS -w NoAssertions
                       PROPERTIES TIMEOUT 600 ${${name}_PROPERTIES})
endfunction()

# The server tests' PostgreSQL (tests/support/postgres_server.h, pg_temp.sh): ONE throwaway server
# for a whole CTest run, started and stopped by the two fixture tests below (the stop runs also
# when tests failed); every test case gets its URI in ROLLOUT_TEST_PG and makes its own database.
# The folder is short and under /tmp: a Unix socket path holds at most 107 bytes.
string(MD5 rollout_pg_hash "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${rollout_pg_hash}" 0 12 rollout_pg_hash)
set(ROLLOUT_TEST_PG_DIR "/tmp/rollout-pg-${rollout_pg_hash}")
add_test(NAME "postgres: start the tests' PostgreSQL server"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/pg_temp.sh start ${ROLLOUT_TEST_PG_DIR})
add_test(NAME "postgres: stop the tests' PostgreSQL server"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/pg_temp.sh stop ${ROLLOUT_TEST_PG_DIR})
set_tests_properties("postgres: start the tests' PostgreSQL server" PROPERTIES
                     FIXTURES_SETUP rollout_pg TIMEOUT 60)
set_tests_properties("postgres: stop the tests' PostgreSQL server" PROPERTIES
                     FIXTURES_CLEANUP rollout_pg TIMEOUT 60)
set(ROLLOUT_TEST_PG_URI "postgresql://rollout@/rollout_test?host=${ROLLOUT_TEST_PG_DIR}")
set(rollout_server_tests_PROPERTIES ENVIRONMENT "ROLLOUT_TEST_PG=${ROLLOUT_TEST_PG_URI}"
    FIXTURES_REQUIRED rollout_pg)

rollout_test_binary(rollout_core_tests core rollout_core)
# tests/core/core_allocation_test.cc counts heap blocks: the core's own malloc calls (Eigen's
# dynamic storage) reach its counting wrappers through the linker.
target_link_options(rollout_core_tests PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
rollout_test_binary(rollout_api_tests api rollout_api rollout_core)
if(ROLLOUT_BUILD_SERVER AND TARGET rollout_server_lib)
  rollout_test_binary(rollout_server_tests server rollout_server_lib)
  # The integration tests start the real rollout-server binary.
  if(TARGET rollout_server_tests AND TARGET rollout-server)
    add_dependencies(rollout_server_tests rollout-server)
  endif()
  # tests/server/studies_cli_test.cc runs the rollout CLI.
  if(TARGET rollout_server_tests)
    add_dependencies(rollout_server_tests rollout)
  endif()
  # The README's tour, executed against the real server (curl, python3-websockets).
  if(TARGET rollout-server)
    add_test(NAME "tour: the README tour runs against a real server"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tour/readme_tour.sh $<TARGET_FILE:rollout-server>)
    set_tests_properties("tour: the README tour runs against a real server" PROPERTIES TIMEOUT 120)
    add_test(NAME "tour: the README tour runs against a real server on PostgreSQL"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tour/readme_tour.sh $<TARGET_FILE:rollout-server> --postgres)
    set_tests_properties("tour: the README tour runs against a real server on PostgreSQL" PROPERTIES
                         TIMEOUT 120 FIXTURES_REQUIRED rollout_pg
                         ENVIRONMENT "ROLLOUT_TEST_PG=${ROLLOUT_TEST_PG_URI}")
  endif()
endif()
set(rollout_shipped_binaries $<TARGET_FILE:rollout>)
if(TARGET rollout-server)
  list(APPEND rollout_shipped_binaries $<TARGET_FILE:rollout-server>)
endif()
add_test(NAME "packaging: the Dockerfile's stages install setup.sh's build packages and what the binaries link"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/docker_packages.sh ${rollout_shipped_binaries})
add_subdirectory(interop)
add_subdirectory(deploy)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/CMakeLists.txt)
  add_subdirectory(e2e)
endif()
