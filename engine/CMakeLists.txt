# Engine modules in dependency order (docs/ARCHITECTURE.md): a module may only depend on the
# modules listed before it.
add_subdirectory(core)
add_subdirectory(io)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synth/CMakeLists.txt)
  add_subdirectory(synth)
endif()
