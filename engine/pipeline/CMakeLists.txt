semap_module(pipeline
  SOURCES check_stage.cc default_pipeline.cc depth_stage.cc fusion_stage.cc odometry_stage.cc
          labels_stage.cc octree_stage.cc semantic3d_stage.cc export_stage.cc groundmap_stage.cc recursive_stage.cc
          pipeline.cc pipeline_config.cc segments.cc workflow.cc
  PUBLIC_DEPS semap::stereo semap::odometry semap::fusion semap::octree semap::semantic3d semap::groundmap semap::recursive semap::segmentation semap::edit
  PRIVATE_DEPS OpenMP::OpenMP_CXX
  TEST_DEPS semap::synth)
