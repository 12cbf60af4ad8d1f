# rollout_core: the numerical core. Eigen and header-only Boost (Odeint, Math) only: no I/O, JSON,
# threads or logging (STYLE.md 2; tests/core/core_purity_test.cc checks the includes).
file(GLOB_RECURSE ROLLOUT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(rollout_core STATIC ${ROLLOUT_CORE_SOURCES})
target_include_directories(rollout_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rollout_core PUBLIC Eigen3::Eigen Boost::headers)
# EIGEN_NO_IO: Eigen's operator<< is unavailable, so no stream output can creep into the core.
target_compile_definitions(rollout_core PUBLIC EIGEN_NO_IO)
rollout_target_defaults(rollout_core)
# The noise's polar scales (sqrt of a positive value) vectorise only without errno; nothing in the
# core reads errno.
set_source_files_properties(src/measurement.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
