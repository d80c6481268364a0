# Engine modules in dependency order (docs/ARCHITECTURE.md): a module may only depend on the
# modules listed before it.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(stereo)
add_subdirectory(crf)
add_subdirectory(odometry)
add_subdirectory(fusion)
add_subdirectory(segmentation)
add_subdirectory(octree)
add_subdirectory(synth)
add_subdirectory(pipeline)

add_library(semap_engine INTERFACE)
add_library(semap::engine ALIAS semap_engine)
target_link_libraries(semap_engine INTERFACE semap::pipeline semap::synth)
