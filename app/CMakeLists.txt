find_package(CLI11 REQUIRED)

# One cmd_<topic>.cc per group of subcommands, each registered in main.cc.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
# cmd_view.cc holds the viewer's commands (view, render), built with ui/.
if(NOT SEMAP_BUILD_UI)
  list(FILTER command_sources EXCLUDE REGEX "cmd_view\\.cc$")
endif()
add_executable(semap main.cc terminal_progress.cc cli_options.cc demo_area.cc ${command_sources})
# Argument parsing and printing only: every loop over frames or images is in the engine.
target_link_libraries(semap PRIVATE semap::engine CLI11::CLI11)
if(SEMAP_BUILD_UI)
  target_link_libraries(semap PRIVATE semap_ui)
  target_compile_definitions(semap PRIVATE SEMAP_WITH_UI)
endif()
target_compile_options(semap PRIVATE ${SEMAP_WARNINGS})
target_compile_definitions(semap PRIVATE SEMAP_VERSION="${PROJECT_VERSION}")
