#pragma once
// The ground map as VTK actors (internal to ui/'s VTK code): one textured grid per raster tile
// of at most kMapTileSide pixels (every OpenGL supports 2048 x 2048 textures), draped on the
// ground under the trajectory.

#include <vtkActor.h>
#include <vtkSmartPointer.h>

#include <vector>

#include "ui/workspace/ground_map_layer.h"

namespace semap::ui {

inline constexpr int kMapTileSide = 2048;

std::vector<vtkSmartPointer<vtkActor>> GroundMapActors(const GroundMapLayer& layer);

}  // namespace semap::ui
