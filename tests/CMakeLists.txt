# Cross-module integration tests. Unit tests live beside the code they test.
semap_test_executable(semap_integration_tests
  SOURCES fusion_synth_test.cc stereo_accuracy_test.cc
  DEPS semap::stereo semap::synth semap::fusion)

# One process: the fixture renders its 100 synthetic frames once for all test cases.
semap_test_executable(semap_odometry_synth_tests
  SOURCES odometry_synth_test.cc
  DEPS semap::odometry semap::synth
  ONE_PROCESS)

semap_test_executable(semap_cli_tests
  SOURCES cli_test.cc
  DEPS nlohmann_json::nlohmann_json opencv_imgcodecs)
target_compile_definitions(semap_cli_tests PRIVATE SEMAP_BINARY="$<TARGET_FILE:semap>")
add_dependencies(semap_cli_tests semap)

# Render tests of the viewer; they need an X server (xvfb-run, scripts/test.sh).
if(SEMAP_BUILD_UI)
  add_subdirectory(render)
endif()
