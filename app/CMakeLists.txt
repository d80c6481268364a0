find_package(CLI11 REQUIRED)

add_executable(semap main.cc terminal_progress.cc cmd_demo.cc cmd_depth.cc cmd_fusion.cc cmd_info.cc cmd_odometry.cc cmd_run.cc cmd_synth.cc
  cli_options.cc)
target_link_libraries(semap PRIVATE semap::engine CLI11::CLI11)
target_compile_options(semap PRIVATE ${SEMAP_WARNINGS})
target_compile_definitions(semap PRIVATE SEMAP_VERSION="${PROJECT_VERSION}")
