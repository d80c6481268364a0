find_package(CLI11 REQUIRED)

# One cmd_<topic>.cc per group of subcommands, each registered in main.cc.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(semap main.cc terminal_progress.cc cli_options.cc ${command_sources})
target_link_libraries(semap PRIVATE semap::engine CLI11::CLI11)
target_compile_options(semap PRIVATE ${SEMAP_WARNINGS})
target_compile_definitions(semap PRIVATE SEMAP_VERSION="${PROJECT_VERSION}")
