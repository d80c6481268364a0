semap_module(core
  SOURCES camera.cc error.cc label_set.cc logging.cc mesh.cc pose.cc progress.cc resources.cc
  PUBLIC_DEPS Eigen3::Eigen opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(semap_core PRIVATE
  SEMAP_SOURCE_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources")
