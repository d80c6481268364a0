# OctoMap is private to the module: its headers appear only in engine/octree's .cc files and
# octree_internal.h, never in the public headers.
find_package(octomap REQUIRED)

semap_module(octree
  SOURCES octree_crf.cc octree_eval.cc octree_file.cc octree_sequence.cc semantic_octree.cc
  PUBLIC_DEPS semap::io semap::crf
  PRIVATE_DEPS semap::eval semap::stereo ${OCTOMAP_LIBRARIES}
  TEST_DEPS semap::synth semap::stereo ${OCTOMAP_LIBRARIES})
target_include_directories(semap_octree SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
