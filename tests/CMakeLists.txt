# Cross-module integration tests. Unit tests live beside the code they test.
semap_test_executable(semap_integration_tests
  SOURCES fusion_synth_test.cc stereo_accuracy_test.cc
  DEPS semap::stereo semap::synth semap::fusion)

# One process: the fixture renders its 100 synthetic frames once for all test cases.
semap_test_executable(semap_odometry_synth_tests
  SOURCES odometry_synth_test.cc
  DEPS semap::odometry semap::synth
  ONE_PROCESS)

# Scene edits re-rendered: against an independent z-buffer, and byte for byte.
semap_test_executable(semap_scene_edit_tests
  SOURCES scene_edit_synth_test.cc
  DEPS semap::synth semap::semantic3d
  ONE_PROCESS)

# A drive run as segments and merged, against one run over it (docs/scale.md). One process: the
# runs are made once.
semap_test_executable(semap_segments_tests
  SOURCES segments_test.cc
  DEPS semap::pipeline semap::synth
  ONE_PROCESS)

# Two drives of one map area, merged, against one run over the area (docs/scale.md). One
# process: the runs are made once.
semap_test_executable(semap_area_tests
  SOURCES area_test.cc
  DEPS semap::pipeline semap::synth semap::odometry
  ONE_PROCESS)

# One project layout (io/project.h): a stage output path spelled out elsewhere fails.
semap_test_executable(semap_layout_tests SOURCES layout_test.cc DEPS)
target_compile_definitions(semap_layout_tests PRIVATE SEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# SIGKILL at any moment of `semap run`, then a resume (docs/reliability.md). One process: the
# reference run is made once.
semap_test_executable(semap_kill_tests
  SOURCES kill_test.cc
  DEPS semap::io nlohmann_json::nlohmann_json
  ONE_PROCESS)
target_compile_definitions(semap_kill_tests PRIVATE SEMAP_BINARY="$<TARGET_FILE:semap>")
add_dependencies(semap_kill_tests semap)

semap_test_executable(semap_cli_tests
  SOURCES cli_test.cc
  DEPS nlohmann_json::nlohmann_json opencv_imgcodecs)
target_compile_definitions(semap_cli_tests PRIVATE SEMAP_BINARY="$<TARGET_FILE:semap>")
add_dependencies(semap_cli_tests semap)

# Every dataset and project command on one small street, made once: one process.
semap_test_executable(semap_cli_commands_tests
  SOURCES cli_commands_test.cc
  DEPS nlohmann_json::nlohmann_json opencv_imgcodecs
  ONE_PROCESS)
target_compile_definitions(semap_cli_commands_tests PRIVATE SEMAP_BINARY="$<TARGET_FILE:semap>")
add_dependencies(semap_cli_commands_tests semap)

if(SEMAP_BUILD_UI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  # The viewer's stage runner re-runs a demo project made on the command line: nothing runs.
  semap_test_executable(semap_viewer_rerun_tests
    SOURCES viewer_rerun_test.cc
    DEPS semap_workspace Qt5::Test)
  target_compile_definitions(semap_viewer_rerun_tests PRIVATE SEMAP_BINARY="$<TARGET_FILE:semap>")
  add_dependencies(semap_viewer_rerun_tests semap)

  # Render tests of the viewer; they need an X server (xvfb-run, scripts/test.sh).
  add_subdirectory(render)
endif()

# `semap workflow` through Snakemake, locally and on a one-node Slurm cluster on localhost
# (docs/scale.md); skipped (77) without snakemake.
add_test(NAME workflow COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/workflow/workflow_test.sh
         $<TARGET_FILE:semap>)
set_tests_properties(workflow PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200 RUN_SERIAL TRUE)
