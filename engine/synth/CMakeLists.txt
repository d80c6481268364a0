semap_module(synth
  SOURCES drive.cc model.cc noise.cc objects.cc placement.cc random.cc raster.cc renderer.cc
          scene_edit.cc sequence.cc shading.cc street.cc world.cc zoning.cc
  PUBLIC_DEPS semap::io
  PRIVATE_DEPS OpenMP::OpenMP_CXX opencv_imgproc nlohmann_json::nlohmann_json)
