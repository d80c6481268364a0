semap_module(stereo
  SOURCES consistency.cc depth_evaluation.cc depth_sequence.cc disparity.cc point_cloud.cc refine.cc
  PUBLIC_DEPS semap::eval
  PRIVATE_DEPS opencv_calib3d opencv_imgproc
  TEST_DEPS semap::synth)
