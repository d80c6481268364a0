semap_module(stereo
  SOURCES depth_sequence.cc disparity.cc point_cloud.cc
  PUBLIC_DEPS semap::io
  PRIVATE_DEPS semap::eval opencv_calib3d)
