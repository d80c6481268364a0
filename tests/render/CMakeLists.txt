# Render tests of the viewer (ui/): offscreen renders compared with baseline/*.png.
semap_test_executable(semap_render_tests
  SOURCES render_test.cc chart_render_test.cc image_compare.cc
  DEPS semap_ui Qt5::Test)
target_compile_definitions(semap_render_tests PRIVATE
  SEMAP_RENDER_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/baseline")

# The labelling GUI driven with QTest events (needs an X server too).
semap_test_executable(semap_gui_tests
  SOURCES label_gui_test.cc image_compare.cc
  DEPS semap_ui Qt5::Test)
target_compile_definitions(semap_gui_tests PRIVATE
  SEMAP_RENDER_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/baseline")

# The viewer's windows and dialogs driven with QTest events (issue 23's bugs), on a project
# made with the semap command.
# One process: the suite makes its project once.
semap_test_executable(semap_viewer_gui_tests
  SOURCES viewer_gui_test.cc viewer_editing_gui_test.cc
  DEPS semap_ui Qt5::Test
  ONE_PROCESS)
target_compile_definitions(semap_viewer_gui_tests PRIVATE SEMAP_BINARY="$<TARGET_FILE:semap>")
add_dependencies(semap_viewer_gui_tests semap)
