# semap_ui: the Qt 5 + VTK 9.1 desktop viewer (`semap view`) and offscreen rendering
# (`semap render`). The engine links neither; app's `semap` links this library.

# Debian's VTK export names MPI::MPI_C for its MPI modules; the viewer uses none of them.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersSources RenderingCore RenderingOpenGL2 InteractionStyle
  GUISupportQt)
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)

add_library(semap_ui STATIC
  # models and logic without a GUI
  scene_model.cc view_camera.cc image_compose.cc mesh_coloring.cc view_settings.cc
  ground_map_layer.cc mesh_lod.cc
  # VTK scene and offscreen rendering
  voxel_layer.cc ground_map_actor.cc scene_renderer.cc scene_setup.cc offscreen_window.cc
  render_command.cc bench_view.cc
  # Qt views and tools
  view3d.cc image_view.cc map_view.cc legend.cc stage_runner.cc main_window.cc viewer.cc)
set_target_properties(semap_ui PROPERTIES AUTOMOC ON)
target_include_directories(semap_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(semap_ui PUBLIC semap::engine Qt5::Widgets PRIVATE ${VTK_LIBRARIES})
target_compile_options(semap_ui PRIVATE ${SEMAP_WARNINGS})
vtk_module_autoinit(TARGETS semap_ui MODULES ${VTK_LIBRARIES})

if(SEMAP_BUILD_TESTS)
  file(GLOB ui_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  if(ui_tests)
    semap_test_executable(semap_ui_tests SOURCES ${ui_tests} DEPS semap_ui)
  endif()
endif()
