semap_module(eval
  SOURCES depth_metrics.cc histogram.cc label_folders.cc label_metrics.cc mesh_metrics.cc odometry_metrics.cc
  PUBLIC_DEPS semap::io
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
