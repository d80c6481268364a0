# Editing operations on the project's data (label images and mesh faces; scenes later). Each
# operation returns a compact patch of what it changed; the viewer's workspace applies patches
# as undoable commands, scripts apply them directly.
semap_module(edit
  SOURCES annotation_store.cc image_patch.cc label_ops.cc label_tools.cc mesh_ops.cc
  PUBLIC_DEPS semap::io semap::segmentation)
