find_package(Ceres REQUIRED)

semap_module(odometry
  SOURCES bundle_adjustment.cc features.cc odometry_sequence.cc visual_odometry.cc
  PUBLIC_DEPS semap::eval
  PRIVATE_DEPS Ceres::ceres opencv_calib3d opencv_features2d opencv_imgproc)
