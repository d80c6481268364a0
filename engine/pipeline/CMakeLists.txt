semap_module(pipeline
  SOURCES check_stage.cc default_pipeline.cc depth_stage.cc fusion_stage.cc odometry_stage.cc
          pipeline.cc
  PUBLIC_DEPS semap::stereo semap::odometry semap::fusion
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
