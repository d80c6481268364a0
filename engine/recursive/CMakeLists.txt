# The online recursive labeller (objects vs non-objects, METHODS.md section 9). nanoflann is a
# header-only kd-tree used only in knn_model.cc.
semap_module(recursive
  SOURCES features.cc knn_model.cc recursive_labeller.cc recursive_sequence.cc spanning_tree.cc
  PUBLIC_DEPS semap::io semap::eval semap::crf semap::segmentation
  PRIVATE_DEPS semap::stereo opencv_imgproc
  TEST_DEPS semap::synth)
