# Cross-module integration tests. Unit tests live beside the code they test.
semap_test_executable(semap_integration_tests
  SOURCES odometry_synth_test.cc stereo_accuracy_test.cc
  DEPS semap::stereo semap::odometry semap::synth)
