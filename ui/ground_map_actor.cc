#include "ui/ground_map_actor.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPlaneSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>

namespace semap::ui {

namespace {

// The tile's pixels as an RGBA texture; VTK's image rows run from the bottom (south) up.
vtkSmartPointer<vtkTexture> TileTexture(const cv::Mat& bgra, const MapTile& tile) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(tile.cols, tile.rows, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 4);
  auto* out = static_cast<uint8_t*>(image->GetScalarPointer());
  for (int j = 0; j < tile.rows; ++j) {
    const auto* in = bgra.ptr<cv::Vec4b>(tile.row0 + tile.rows - 1 - j) + tile.col0;
    for (int i = 0; i < tile.cols; ++i, out += 4) {
      out[0] = in[i][2], out[1] = in[i][1], out[2] = in[i][0], out[3] = in[i][3];
    }
  }
  auto texture = vtkSmartPointer<vtkTexture>::New();
  texture->SetInputData(image);
  texture->InterpolateOff();  // cells are classes: no blending between neighbours
  texture->RepeatOff();
  texture->EdgeClampOn();
  return texture;
}

}  // namespace

std::vector<vtkSmartPointer<vtkActor>> GroundMapActors(const GroundMapLayer& layer) {
  std::vector<vtkSmartPointer<vtkActor>> actors;
  const MapGeoreference& grid = layer.color_grid();
  for (const MapTile& tile : TileRaster(grid.width, grid.height, kMapTileSide)) {
    const double west = grid.origin_x + tile.col0 * grid.pixel_m;
    const double east = west + tile.cols * grid.pixel_m;
    const double north = grid.origin_z - tile.row0 * grid.pixel_m;
    const double south = north - tile.rows * grid.pixel_m;
    // A vertex every ~5 m follows the road's height closely enough; texture coordinates run
    // from (0, 0) at the south-west corner to (1, 1) at the north-east one.
    vtkNew<vtkPlaneSource> plane;
    plane->SetOrigin(west, 0, south);
    plane->SetPoint1(east, 0, south);
    plane->SetPoint2(west, 0, north);
    plane->SetResolution(std::clamp(static_cast<int>(std::ceil((east - west) / 5)), 1, 200),
                         std::clamp(static_cast<int>(std::ceil((north - south) / 5)), 1, 200));
    plane->Update();
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->DeepCopy(plane->GetOutput());
    vtkPoints* points = poly->GetPoints();
    for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i) {
      double p[3];
      points->GetPoint(i, p);
      p[1] = layer.ground().GroundY(p[0], p[2]) + GroundMapLayer::kBelowGroundM;
      points->SetPoint(i, p);
    }
    poly->GetPointData()->SetNormals(nullptr);  // flat normals would be wrong once draped
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    mapper->ScalarVisibilityOff();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->SetTexture(TileTexture(layer.colors(), tile));
    // Unlit: the palette colours read true from any angle, like the legend's.
    actor->GetProperty()->LightingOff();
    actor->GetProperty()->BackfaceCullingOff();
    actors.push_back(actor);
  }
  return actors;
}

}  // namespace semap::ui
