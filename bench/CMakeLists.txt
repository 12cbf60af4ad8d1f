add_executable(rollout_bench core_bench.cc)
target_link_libraries(rollout_bench PRIVATE rollout_core benchmark::benchmark)
rollout_target_defaults(rollout_bench)
# Fixed run count per scenario, for instruction counts (callgrind) and quick CPU-time checks.
add_executable(rollout_core_profile core_profile.cc)
target_link_libraries(rollout_core_profile PRIVATE rollout_core)
rollout_target_defaults(rollout_core_profile)

# Server load drivers (bench/minimal_http_server.cc is the wrk baseline; see its header).
if(TARGET rollout_server_lib)
  add_executable(minimal_http_server minimal_http_server.cc)
  target_link_libraries(minimal_http_server PRIVATE Boost::headers Threads::Threads)
  rollout_target_defaults(minimal_http_server)
  add_executable(server_load server_load.cc)
  target_link_libraries(server_load PRIVATE rollout_server_lib)
  target_include_directories(server_load PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  rollout_target_defaults(server_load)
endif()

# Server domain: store ingest, reads, stream message building (bench/server_bench.cc).
if(TARGET rollout_server_lib)
  add_executable(rollout_server_bench server_bench.cc)
  target_link_libraries(rollout_server_bench PRIVATE rollout_server_lib benchmark::benchmark)
  rollout_target_defaults(rollout_server_bench)
endif()
