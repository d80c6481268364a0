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
