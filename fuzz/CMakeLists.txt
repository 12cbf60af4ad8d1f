# libFuzzer targets (clang only; scripts/fuzz.sh builds and runs them). The whole project is
# compiled with -fsanitize=fuzzer-no-link (coverage feedback from the libraries, not only from
# these files) plus ROLLOUT_SANITIZE (address,undefined by default); the targets link libFuzzer's
# main with -fsanitize=fuzzer.
function(rollout_fuzz_target name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  rollout_target_defaults(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

rollout_fuzz_target(fuzz_run_request rollout_api rollout_core)
if(TARGET rollout_server_lib)
  rollout_fuzz_target(fuzz_query rollout_server_lib)
  rollout_fuzz_target(fuzz_ws_command rollout_server_lib)
  rollout_fuzz_target(fuzz_http_request rollout_server_lib)
endif()
