find_package(ZLIB REQUIRED)  # .npz class scores (class_scores.cc)

semap_module(io
  SOURCES area.cc atomic_file.cc class_scores.cc dataset.cc frame_labels.cc image_io.cc kitti.cc label_image.cc
          middlebury.cc pfm.cc ply.cc project.cc scene_edits.cc text_parse.cc
  PUBLIC_DEPS semap::core nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc ZLIB::ZLIB
  TEST_DEPS ZLIB::ZLIB semap::synth)
