# libtorch 1.13's headers do not compile as C++20 with clang 14 and libstdc++ 12 (the sanitize
# preset), so the one file that includes them is a C++17 library of its own (fcn_torch.h).
add_library(semap_fcn_torch STATIC fcn_torch.cc)
target_include_directories(semap_fcn_torch PUBLIC ${PROJECT_SOURCE_DIR}/engine)
set_target_properties(semap_fcn_torch PROPERTIES CXX_STANDARD 17)
target_link_libraries(semap_fcn_torch PRIVATE torch OpenMP::OpenMP_CXX)
target_compile_options(semap_fcn_torch PRIVATE ${SEMAP_WARNINGS})

semap_module(segmentation
  SOURCES classify.cc features.cc forest.cc image_crf.cc image_folder.cc label_sequence.cc model_file.cc network.cc segmentation_model.cc superpixels.cc training_set.cc
  PUBLIC_DEPS semap::io semap::crf
  PRIVATE_DEPS semap::eval opencv_imgproc OpenMP::OpenMP_CXX semap_fcn_torch
  TEST_DEPS semap::eval semap::synth)
