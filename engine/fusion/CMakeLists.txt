semap_module(fusion
  SOURCES fusion_sequence.cc mesh_extraction.cc rolling_tsdf.cc tile_file.cc tsdf_volume.cc
  PUBLIC_DEPS semap::eval
  PRIVATE_DEPS semap::stereo OpenMP::OpenMP_CXX
  TEST_DEPS semap::synth semap::stereo)
