# rollout_api: the wire contract's C++ side (JSON codec of scenarios, params, summaries, runs;
# the MCAP and Arrow IPC encoders of samples, which use zlib's crc32).
find_package(ZLIB REQUIRED)
file(GLOB ROLLOUT_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(rollout_api STATIC ${ROLLOUT_API_SOURCES})
target_include_directories(rollout_api PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rollout_api PUBLIC rollout_core nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_include_directories(rollout_api PUBLIC ${PROJECT_BINARY_DIR}/generated)
rollout_target_defaults(rollout_api)
