# The viewer in two libraries:
#  - semap_workspace (ui/workspace/): the viewer's state, tools, commands and background work,
#    on Qt Core only (no widget, no VTK), tested without a display;
#  - semap_ui: the Qt 5 + VTK 9.1 widgets (`semap view`) and offscreen rendering
#    (`semap render`), drawing the workspace.
# The engine links neither; app's `semap` links semap_ui.

# Debian's VTK export names MPI::MPI_C for its MPI modules; the viewer uses none of them.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersSources RenderingCore RenderingFreeType RenderingOpenGL2
  InteractionStyle GUISupportQt ChartsCore ViewsContext2D RenderingContext2D RenderingContextOpenGL2)
find_package(Qt5 5.15 REQUIRED COMPONENTS Core Widgets Test)

file(GLOB workspace_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/workspace/*.cc)
list(FILTER workspace_sources EXCLUDE REGEX "_test\\.cc$")
add_library(semap_workspace STATIC ${workspace_sources})
set_target_properties(semap_workspace PROPERTIES AUTOMOC ON)
target_include_directories(semap_workspace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(semap_workspace PUBLIC semap::engine Qt5::Core)
target_compile_options(semap_workspace PRIVATE ${SEMAP_WARNINGS})

add_library(semap_ui STATIC
  # VTK scene and offscreen rendering
  ground_map_actor.cc scene_renderer.cc scene_setup.cc offscreen_window.cc render_command.cc
  bench_view.cc
  # the report's charts (VTK's charts module) and `semap report`
  chart_renderer.cc report_command.cc charts_panel.cc
  # Qt views and the window
  view3d.cc image_view.cc label_view.cc label_panel.cc map_view.cc legend.cc main_window.cc
  main_window_labelling.cc
  main_window_mesh_labelling.cc
  main_window_scene_edit.cc
  main_window_help.cc
  run_dialog.cc
  viewer.cc)
set_target_properties(semap_ui PROPERTIES AUTOMOC ON)
target_include_directories(semap_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(semap_ui PUBLIC semap_workspace Qt5::Widgets PRIVATE ${VTK_LIBRARIES})
target_compile_options(semap_ui PRIVATE ${SEMAP_WARNINGS})
vtk_module_autoinit(TARGETS semap_ui MODULES ${VTK_LIBRARIES})

if(SEMAP_BUILD_TESTS)
  file(GLOB workspace_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/workspace/*_test.cc)
  list(FILTER workspace_tests EXCLUDE REGEX "(workspace|report)_test\\.cc$")
  semap_test_executable(semap_workspace_tests SOURCES ${workspace_tests}
    DEPS semap_workspace Qt5::Test)
  # The workspace on a real project: one process, so that the project is made once.
  semap_test_executable(semap_workspace_project_tests
    SOURCES workspace/workspace_test.cc workspace/report_test.cc
    DEPS semap_workspace Qt5::Test ONE_PROCESS)
endif()
