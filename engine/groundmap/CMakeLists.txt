semap_module(groundmap
  SOURCES ground_map.cc ground_plane.cc groundmap_file.cc groundmap_sequence.cc top_down.cc
  PUBLIC_DEPS semap::io semap::crf
  PRIVATE_DEPS semap::eval semap::stereo
  TEST_DEPS semap::synth)
