semap_module(eval
  SOURCES depth_metrics.cc histogram.cc odometry_metrics.cc
  PUBLIC_DEPS semap::io)
