# Benchmarks against named baselines (docs/ARCHITECTURE.md).
add_executable(semap_bench_synth synth_bench.cc)
target_link_libraries(semap_bench_synth PRIVATE semap::synth benchmark::benchmark_main)

add_executable(semap_bench_odometry odometry_bench.cc)
target_link_libraries(semap_bench_odometry PRIVATE semap::odometry semap::stereo semap::synth
                      benchmark::benchmark_main)

add_executable(semap_bench_odometry_accuracy odometry_accuracy.cc)
target_link_libraries(semap_bench_odometry_accuracy PRIVATE semap::odometry semap::synth
                      nlohmann_json::nlohmann_json)

# TSDF fusion: integration throughput and meshing; Open3D side by side when it is installed
# (Debian libopen3d-dev, not a project dependency).
add_executable(semap_bench_fusion fusion_bench.cc)
target_link_libraries(semap_bench_fusion PRIVATE semap::fusion semap::synth
                      benchmark::benchmark_main)
find_package(Open3D QUIET)
if(Open3D_FOUND)
  target_sources(semap_bench_fusion PRIVATE fusion_open3d_bench.cc)
  target_link_libraries(semap_bench_fusion PRIVATE Open3D::Open3D)
endif()

add_executable(semap_bench_fusion_memory fusion_memory.cc)
target_link_libraries(semap_bench_fusion_memory PRIVATE semap::fusion semap::synth
                      nlohmann_json::nlohmann_json)

# Image CRF: alpha-expansion with Potts and Robust P^N against one plain max-flow.
add_executable(semap_bench_crf crf_bench.cc)
target_link_libraries(semap_bench_crf PRIVATE semap::segmentation semap::synth PkgConfig::MAXFLOW
                      OpenMP::OpenMP_CXX benchmark::benchmark_main)

# Unary pixel classifier: features and forest per 1241x376 frame on one core; OpenCV RTrees
# per-sample prediction as the baseline.
add_executable(semap_bench_segmentation segmentation_bench.cc)
target_link_libraries(semap_bench_segmentation PRIVATE semap::segmentation semap::synth
                      opencv_ml OpenMP::OpenMP_CXX benchmark::benchmark_main)

# Semantic octree: insertion of the six KITTI scans of ../shared/data/kitti-mini against a plain
# octomap::OcTree (the baseline) at the same resolution and maximum range.
find_package(octomap REQUIRED)
add_executable(semap_bench_octree octree_bench.cc)
target_link_libraries(semap_bench_octree PRIVATE semap::octree ${OCTOMAP_LIBRARIES}
                      benchmark::benchmark_main)

# Labelled 3D model: reprojected and geometric label accuracy of face vote and mesh CRF against
# the image CRF, image CRF on every frame vs one mesh CRF (the baseline timing), 1M-face scale.
add_executable(semap_bench_semantic3d semantic3d_bench.cc)
target_link_libraries(semap_bench_semantic3d PRIVATE semap::semantic3d semap::segmentation
                      opencv_imgproc nlohmann_json::nlohmann_json)

# Ground map over 11 km (KITTI 00 poses, three laps) from generated flat-ground labels: votes
# per frame, the tiled CRF, peak memory.
add_executable(semap_bench_groundmap groundmap_bench.cc)
target_link_libraries(semap_bench_groundmap PRIVATE semap::groundmap opencv_imgproc
                      nlohmann_json::nlohmann_json)

# The viewer: open time and offscreen render time per frame of a 1M-face mesh (docs/viewer.md).
if(SEMAP_BUILD_UI)
  add_executable(semap_bench_view view_bench.cc)
  target_link_libraries(semap_bench_view PRIVATE semap_ui)
  # Hand labelling: tool to screen, fills, undo, save, history memory (docs/annotation.md).
  add_executable(semap_bench_annotation annotation_bench.cc)
  target_link_libraries(semap_bench_annotation PRIVATE semap_ui)
  # The simulated annotator on CamVid val: agreement against clicks (docs/annotation.md).
  add_executable(semap_bench_annotator annotator_bench.cc)
  target_link_libraries(semap_bench_annotator PRIVATE semap_workspace)
  # 3D labelling on the demo's 1.28 M-face fused mesh: tools' selections, session apply.
  add_executable(semap_bench_mesh_annotation mesh_annotation_bench.cc)
  target_link_libraries(semap_bench_mesh_annotation PRIVATE semap_workspace
                        benchmark::benchmark_main)
endif()

# Recursive labeller: per-stage time per 1241x376 frame on one core; ximgproc SLIC as baseline.
add_executable(semap_bench_recursive recursive_bench.cc)
target_link_libraries(semap_bench_recursive PRIVATE semap::recursive semap::synth opencv_ximgproc
                      benchmark::benchmark_main)
