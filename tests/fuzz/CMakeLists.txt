# libFuzzer targets, one per reader (docs/reliability.md), and the generator of their seed
# corpora. Built by the sanitize preset: clang with ASan, UBSan and fuzzer coverage.
add_custom_target(fuzz_targets)

# semap_fuzz_target(NAME DEPS ... [SOURCES ...]): fuzz_NAME from fuzz_NAME.cc.
function(semap_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "DEPS;SOURCES" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cc ${ARG_SOURCES})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
  target_compile_options(fuzz_${name} PRIVATE ${SEMAP_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets fuzz_${name})
endfunction()

foreach(name ply pfm kitti_calib kitti_poses kitti_times velodyne middlebury_calib npy npz label_png
             label_set manifest dataset_json scene_edits)
  semap_fuzz_target(${name} DEPS semap::io)
endforeach()
semap_fuzz_target(synth_json DEPS semap::synth)
semap_fuzz_target(camera DEPS semap::io
                  SOURCES ${PROJECT_SOURCE_DIR}/ui/workspace/view_camera.cc)
semap_fuzz_target(edit_ops DEPS semap::edit)
semap_fuzz_target(semapseg DEPS semap::segmentation)
semap_fuzz_target(recursive_model DEPS semap::recursive)
semap_fuzz_target(sot DEPS semap::octree)

add_executable(make_seeds make_seeds.cc ${PROJECT_SOURCE_DIR}/ui/workspace/view_camera.cc)
target_include_directories(make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(make_seeds PRIVATE semap::synth semap::edit semap::recursive semap::octree)
target_compile_options(make_seeds PRIVATE ${SEMAP_WARNINGS})
