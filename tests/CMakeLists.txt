# Cross-module integration tests. Unit tests live beside the code they test.
semap_test_executable(semap_integration_tests
  SOURCES stereo_accuracy_test.cc
  DEPS semap::stereo)
