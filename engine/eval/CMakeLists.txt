semap_module(eval
  SOURCES depth_metrics.cc histogram.cc
  PUBLIC_DEPS semap::io)
