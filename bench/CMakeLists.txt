# Benchmarks against named baselines (docs/ARCHITECTURE.md).
add_executable(semap_bench_synth synth_bench.cc)
target_link_libraries(semap_bench_synth PRIVATE semap::synth benchmark::benchmark_main)

add_executable(semap_bench_odometry odometry_bench.cc)
target_link_libraries(semap_bench_odometry PRIVATE semap::odometry semap::stereo semap::synth
                      benchmark::benchmark_main)

add_executable(semap_bench_odometry_accuracy odometry_accuracy.cc)
target_link_libraries(semap_bench_odometry_accuracy PRIVATE semap::odometry semap::synth
                      nlohmann_json::nlohmann_json)
