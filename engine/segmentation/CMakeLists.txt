semap_module(segmentation
  SOURCES classify.cc features.cc forest.cc image_crf.cc image_folder.cc label_sequence.cc model_file.cc network.cc segmentation_model.cc superpixels.cc training_set.cc
  PUBLIC_DEPS semap::io semap::crf
  PRIVATE_DEPS semap::eval opencv_imgproc OpenMP::OpenMP_CXX torch
  TEST_DEPS semap::eval semap::synth)
