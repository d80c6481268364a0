semap_module(semantic3d
  SOURCES face_buffer.cc gt_export.cc hole_fill.cc labelled_mesh_io.cc mesh_labelling.cc
          mesh_scene_edit.cc propagation.cc semantic3d_sequence.cc simplify.cc
  PUBLIC_DEPS semap::io semap::crf semap::eval
  PRIVATE_DEPS OpenMP::OpenMP_CXX CGAL::CGAL
  TEST_DEPS semap::synth)
