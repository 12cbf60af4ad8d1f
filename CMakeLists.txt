cmake_minimum_required(VERSION 3.25)
project(rollout VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(ROLLOUT_WERROR "Treat warnings as errors (CI)" OFF)
set(ROLLOUT_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(ROLLOUT_BUILD_SERVER "Build the HTTP/WebSocket service" ON)
option(ROLLOUT_BUILD_TESTS "Build the tests" ON)
option(ROLLOUT_BUILD_BENCH "Build the benchmarks" ON)
# libFuzzer targets in fuzz/ (scripts/fuzz.sh): clang only. Everything is compiled with
# -fsanitize=fuzzer-no-link so that libFuzzer gets coverage from the libraries it drives, and with
# ROLLOUT_SANITIZE (address,undefined unless set).
option(ROLLOUT_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(ROLLOUT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROLLOUT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT ROLLOUT_SANITIZE)
    set(ROLLOUT_SANITIZE "address,undefined")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# One place for every target's warnings and sanitizer flags (STYLE.md, Build).
function(rollout_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wold-style-cast
                         -Wnon-virtual-dtor -Woverloaded-virtual)
  if(ROLLOUT_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O2/-O3
  # (GCC PR 105329, fixed in 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(ROLLOUT_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${ROLLOUT_SANITIZE} -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=${ROLLOUT_SANITIZE})
    # Asio's std::atomic_thread_fence cannot be instrumented by TSan; GCC says so once per use
    # (-Wtsan), which -Werror would turn into a failed build. The races TSan does see are reported.
    if(ROLLOUT_SANITIZE MATCHES "thread")
      target_compile_options(${target} PRIVATE -Wno-tsan)
    endif()
  endif()
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.81 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_compile_definitions(ROLLOUT_VERSION="${PROJECT_VERSION}")

# The source and build folders, for the server's default OpenAPI path and the tests' fixtures.
configure_file(cmake/build_paths.h.in ${PROJECT_BINARY_DIR}/generated/rollout_build_paths.h @ONLY)
add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
if(ROLLOUT_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ROLLOUT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROLLOUT_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
