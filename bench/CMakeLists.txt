# Benchmarks against named baselines (docs/ARCHITECTURE.md).
add_executable(semap_bench_synth synth_bench.cc)
target_link_libraries(semap_bench_synth PRIVATE semap::synth benchmark::benchmark_main)
