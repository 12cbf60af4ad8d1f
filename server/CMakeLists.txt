# The command-line program `rollout` (the core's simulations without the service).
find_package(CLI11 REQUIRED)
add_executable(rollout cli/main.cc cli/study_command.cc)
target_link_libraries(rollout PRIVATE rollout_api CLI11::CLI11 Threads::Threads)
target_include_directories(rollout PRIVATE ${PROJECT_SOURCE_DIR})
rollout_target_defaults(rollout)

# -- SERVER TARGETS --
# rollout_server_lib: everything of the service but main() (store, jobs, stream, net, handlers,
# codec).
if(ROLLOUT_BUILD_SERVER)
  find_package(SQLiteCpp REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(ZLIB REQUIRED)  # crc32 of the stored sample chunks
  # The PostgreSQL store: libpqxx 6.4 and libpq from Debian (libpqxx-dev).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx libpq)
  file(GLOB_RECURSE ROLLOUT_SERVER_SOURCES CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/store/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/stream/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/net/*.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/handlers/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/*.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/codec/*.cc
       ${CMAKE_CURRENT_SOURCE_DIR}/studies/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cc)
  # Foxglove's published JSON Schema of foxglove.SceneUpdate, compiled in as a string.
  set(scene_schema ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/scene_update.schema.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${scene_schema})
  file(READ ${scene_schema} ROLLOUT_SCENE_UPDATE_SCHEMA)
  configure_file(foxglove/scene_update_schema.cc.in
                 ${PROJECT_BINARY_DIR}/generated/scene_update_schema.cc @ONLY)
  list(APPEND ROLLOUT_SERVER_SOURCES ${PROJECT_BINARY_DIR}/generated/scene_update_schema.cc)
  if(ROLLOUT_SERVER_SOURCES)
    add_library(rollout_server_lib STATIC ${ROLLOUT_SERVER_SOURCES})
    target_include_directories(rollout_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(rollout_server_lib PUBLIC rollout_api SQLiteCpp spdlog::spdlog
                          Boost::headers Threads::Threads ZLIB::ZLIB PkgConfig::PQXX)
    target_compile_definitions(rollout_server_lib PUBLIC BOOST_ASIO_NO_DEPRECATED)
    rollout_target_defaults(rollout_server_lib)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
      add_executable(rollout-server main.cc)
      target_link_libraries(rollout-server PRIVATE rollout_server_lib)
      rollout_target_defaults(rollout-server)
    endif()
  endif()
endif()
