# The command-line program `rollout` (the core's simulations without the service).
find_package(CLI11 REQUIRED)
add_executable(rollout cli/main.cc)
target_link_libraries(rollout PRIVATE rollout_api CLI11::CLI11)
rollout_target_defaults(rollout)

# -- SERVER TARGETS --
