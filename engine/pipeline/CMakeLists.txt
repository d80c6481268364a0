semap_module(pipeline
  SOURCES check_stage.cc default_pipeline.cc depth_stage.cc pipeline.cc
  PUBLIC_DEPS semap::stereo
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
