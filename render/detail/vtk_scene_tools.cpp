#include "detail/vtk_scene_tools.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkPolyLine.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>

#include "geometry/frames.hpp"
#include "geometry/tube_mesh.hpp"
#include "palette.hpp"

namespace bullseye::render {

std::array<double, 3> BullseyeColourMap::colour(double distance_mm, double max_mm) const {
  return palette::ramp(max_mm > 0.0 ? distance_mm / max_mm : 1.0, low, mid, high);
}

namespace detail {

vtkSmartPointer<vtkPolyData> toPolyData(const TriangleMesh& mesh,
                                        const std::vector<int>* triangles) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    points->SetPoint(static_cast<vtkIdType>(i), v.x(), v.y(), v.z());
  }
  vtkNew<vtkCellArray> polys;
  auto add = [&](std::size_t t) {
    const auto& tri = mesh.triangles[t];
    const vtkIdType ids[3] = {tri[0], tri[1], tri[2]};
    polys->InsertNextCell(3, ids);
  };
  if (triangles == nullptr) {
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      add(t);
  } else {
    for (int t : *triangles) {
      if (t >= 0 && static_cast<std::size_t>(t) < mesh.triangles.size())
        add(static_cast<std::size_t>(t));
    }
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  return poly;
}

void setCellColours(vtkPolyData& poly, const std::vector<Rgb>& colours) {
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetName("colours");
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(static_cast<vtkIdType>(colours.size()));
  for (std::size_t i = 0; i < colours.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double v = std::clamp(colours[i][static_cast<std::size_t>(c)], 0.0, 1.0);
      rgb->SetComponent(static_cast<vtkIdType>(i), c, std::round(v * 255.0));
    }
  }
  poly.GetCellData()->SetScalars(rgb);
}

vtkSmartPointer<vtkLookupTable> bullseyeLookupTable(const BullseyeColourMap& map, double max_mm) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  constexpr int kEntries = 256;
  lut->SetNumberOfTableValues(kEntries);
  const double top = max_mm > 0.0 ? max_mm : 1.0;
  lut->SetTableRange(0.0, top);
  for (int i = 0; i < kEntries; ++i) {
    const Rgb c = map.colour(top * i / (kEntries - 1), top);
    lut->SetTableValue(i, c[0], c[1], c[2], 1.0);
  }
  return lut;
}

double maxBoundaryDistance(const TargetScene& target) {
  double m = 0.0;
  for (double d : target.boundary_distance_mm)
    m = std::max(m, d);
  for (const TargetScene::ValidPiece& piece : target.valid_pieces)
    m = std::max(m, piece.boundary_distance_mm);
  return m;
}

vtkSmartPointer<vtkActor> liftedTrianglesActor(
    const std::vector<std::array<Eigen::Vector3d, 3>>& triangles, const std::vector<Rgb>& colours,
    double ambient, double diffuse, vtkCamera& camera) {
  if (triangles.empty())
    return nullptr;
  double eye_xyz[3];
  double projection[3];
  camera.GetPosition(eye_xyz);
  camera.GetDirectionOfProjection(projection);
  const Eigen::Vector3d eye(eye_xyz[0], eye_xyz[1], eye_xyz[2]);
  const Eigen::Vector3d toward_camera =
      -Eigen::Vector3d(projection[0], projection[1], projection[2]);
  const bool parallel = camera.GetParallelProjection() != 0;
  const double lift = 1e-3 * camera.GetDistance();
  const auto lifted = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const Eigen::Vector3d ray = parallel ? toward_camera : (eye - p).normalized();
    return p + lift * ray;
  };
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  for (const std::array<Eigen::Vector3d, 3>& corners : triangles) {
    vtkIdType ids[3];
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d c = lifted(corners[k]);
      ids[k] = points->InsertNextPoint(c.x(), c.y(), c.z());
    }
    polys->InsertNextCell(3, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  setCellColours(*poly, colours);
  return surfaceActor(poly, colours.front(), 1.0, ambient, diffuse);
}

vtkSmartPointer<vtkActor> validPiecesActor(const TargetScene& target, const BullseyeColourMap& map,
                                           double max_mm, double ambient, double diffuse,
                                           vtkCamera& camera) {
  std::vector<std::array<Eigen::Vector3d, 3>> triangles;
  std::vector<Rgb> colours;
  triangles.reserve(target.valid_pieces.size());
  colours.reserve(target.valid_pieces.size());
  for (const TargetScene::ValidPiece& piece : target.valid_pieces) {
    triangles.push_back(piece.corners);
    colours.push_back(map.colour(piece.boundary_distance_mm, max_mm));
  }
  return liftedTrianglesActor(triangles, colours, ambient, diffuse, camera);
}

std::vector<Rgb> wallColours(const TriangleMesh& mesh, const TargetScene& target,
                             const BullseyeColourMap& map, double max_mm, const Rgb& base) {
  std::vector<Rgb> colours(mesh.triangles.size(), base);
  const std::size_t n = std::min(target.valid_triangles.size(), target.boundary_distance_mm.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int t = target.valid_triangles[i];
    if (t >= 0 && static_cast<std::size_t>(t) < colours.size())
      colours[static_cast<std::size_t>(t)] = map.colour(target.boundary_distance_mm[i], max_mm);
  }
  return colours;
}

vtkSmartPointer<vtkActor> surfaceActor(vtkPolyData* poly, const Rgb& colour, double opacity,
                                       double ambient, double diffuse) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarVisibility(poly->GetCellData()->GetScalars() != nullptr);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  vtkProperty* p = actor->GetProperty();
  p->SetColor(colour[0], colour[1], colour[2]);
  p->SetOpacity(opacity);
  p->SetAmbient(ambient);
  p->SetDiffuse(diffuse);
  p->SetSpecular(0.0);
  return actor;
}

vtkSmartPointer<vtkActor> tubeActor(const std::vector<Eigen::Vector3d>& points, double radius,
                                    const Rgb& colour, bool closed, bool flat) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (const Eigen::Vector3d& p : points)
    pts->InsertNextPoint(p.x(), p.y(), p.z());
  vtkNew<vtkCellArray> lines;
  const auto n = static_cast<vtkIdType>(points.size());
  lines->InsertNextCell(closed ? n + 1 : n);
  for (vtkIdType i = 0; i < n; ++i)
    lines->InsertCellPoint(i);
  if (closed)
    lines->InsertCellPoint(0);
  vtkNew<vtkPolyData> line;
  line->SetPoints(pts);
  line->SetLines(lines);
  vtkNew<vtkTubeFilter> tube;
  tube->SetInputData(line);
  tube->SetRadius(radius);
  tube->SetNumberOfSides(16);
  tube->CappingOn();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(tube->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  actor->GetProperty()->SetAmbient(flat ? 1.0 : 0.3);
  actor->GetProperty()->SetDiffuse(flat ? 0.0 : 0.7);
  actor->GetProperty()->SetSpecular(flat ? 0.0 : 0.2);
  return actor;
}

vtkSmartPointer<vtkActor> sphereActor(const Eigen::Vector3d& centre, double radius,
                                      const Rgb& colour) {
  vtkNew<vtkSphereSource> sphere;
  sphere->SetCenter(centre.x(), centre.y(), centre.z());
  sphere->SetRadius(radius);
  sphere->SetThetaResolution(32);
  sphere->SetPhiResolution(24);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  actor->GetProperty()->SetAmbient(0.3);
  actor->GetProperty()->SetDiffuse(0.7);
  actor->GetProperty()->SetSpecular(0.2);
  return actor;
}

std::vector<Eigen::Vector3d> planPolyline(const Plan& plan, double step_mm) {
  std::vector<Eigen::Vector3d> points;
  if (plan.empty())
    return points;
  for (const PlanSample& s : plan.sample(step_mm))
    points.push_back(s.pose.position);
  return points;
}

Eigen::Vector3d viewUpFor(const Eigen::Vector3d& axis, const Eigen::Vector3d& preferred,
                          const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d a = axis.normalized();
  Eigen::Vector3d up = preferred - preferred.dot(a) * a;
  if (up.norm() < 0.3)
    up = fallback - fallback.dot(a) * a;
  if (up.norm() < 1e-6)
    up = anyPerpendicular(a);
  return up.normalized();
}

vtkSmartPointer<vtkPolyData> funnelSurface(const std::vector<FunnelDisc>& discs, int sides) {
  if (discs.size() < 2)
    return toPolyData(TriangleMesh{});
  std::vector<TubeRing> rings;
  rings.reserve(discs.size());
  for (const FunnelDisc& disc : discs)
    rings.push_back({disc.centre, disc.tangent, disc.radius_mm});
  return toPolyData(tubeMesh(rings, sides, TubeEnds::Open));
}

vtkSmartPointer<vtkTextActor> textActor(const std::string& text, double x, double y, int size_px,
                                        const Rgb& colour, Anchor anchor, bool bold, bool shadow) {
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  actor->GetPositionCoordinate()->SetValue(x, y);
  vtkTextProperty* p = actor->GetTextProperty();
  p->SetFontFamilyToArial();
  p->SetFontSize(size_px);
  p->SetColor(colour[0], colour[1], colour[2]);
  p->SetBold(bold);
  p->SetShadow(shadow);
  switch (anchor) {
    case Anchor::TopLeft:
      p->SetJustificationToLeft();
      p->SetVerticalJustificationToTop();
      break;
    case Anchor::TopRight:
      p->SetJustificationToRight();
      p->SetVerticalJustificationToTop();
      break;
    case Anchor::BottomLeft:
      p->SetJustificationToLeft();
      p->SetVerticalJustificationToBottom();
      break;
    case Anchor::BottomRight:
      p->SetJustificationToRight();
      p->SetVerticalJustificationToBottom();
      break;
    case Anchor::Centre:
      p->SetJustificationToCentered();
      p->SetVerticalJustificationToCentered();
      break;
    case Anchor::TopCentre:
      p->SetJustificationToCentered();
      p->SetVerticalJustificationToTop();
      break;
    case Anchor::BottomCentre:
      p->SetJustificationToCentered();
      p->SetVerticalJustificationToBottom();
      break;
  }
  return actor;
}

vtkSmartPointer<vtkScalarBarActor> bullseyeScalarBar(vtkLookupTable* lut, int image_height,
                                                     const Rgb& text_colour) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetOrientationToVertical();
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.1f mm");
  bar->SetTitle("");
  bar->SetUnconstrainedFontSize(true);
  bar->DrawTickLabelsOn();
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.86, 0.22);
  bar->SetWidth(0.12);
  bar->SetHeight(0.56);
  bar->SetBarRatio(0.3);
  bar->SetTextPositionToSucceedScalarBar();
  vtkTextProperty* labels = bar->GetLabelTextProperty();
  labels->SetFontFamilyToArial();
  labels->SetFontSize(fontPx(image_height, 0.022));
  labels->SetColor(text_colour[0], text_colour[1], text_colour[2]);
  labels->SetBold(false);
  labels->SetItalic(false);
  labels->SetShadow(false);
  return bar;
}

vtkSmartPointer<vtkActor2D> rectangle2D(double x0, double y0, double x1, double y1,
                                        const Rgb& colour) {
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(x0, y0, 0.0);
  points->InsertNextPoint(x1, y0, 0.0);
  points->InsertNextPoint(x1, y1, 0.0);
  points->InsertNextPoint(x0, y1, 0.0);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  polys->InsertNextCell(4, ids);
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  return actor;
}

vtkSmartPointer<vtkActor2D> polyline2D(const std::vector<Eigen::Vector2d>& points,
                                       const Rgb& colour, double width) {
  vtkNew<vtkPoints> pts;
  for (const Eigen::Vector2d& p : points)
    pts->InsertNextPoint(p.x(), p.y(), 0.0);
  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(static_cast<vtkIdType>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i)
    lines->InsertCellPoint(static_cast<vtkIdType>(i));
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(pts);
  poly->SetLines(lines);
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  return actor;
}

Eigen::Vector3d closestVertex(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d out = p;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const double d = (v - p).squaredNorm();
    if (d < best) {
      best = d;
      out = v;
    }
  }
  return out;
}

std::string directionLetters(const Eigen::Vector3d& v) {
  const char positive[3] = {'R', 'A', 'S'};
  const char negative[3] = {'L', 'P', 'I'};
  std::array<int, 3> order = {0, 1, 2};
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return std::abs(v[a]) > std::abs(v[b]); });
  std::string out;
  const double top = std::abs(v[order[0]]);
  for (int k = 0; k < 2; ++k) {
    const int axis = order[static_cast<std::size_t>(k)];
    if (k == 0 || std::abs(v[axis]) >= 0.5 * top)
      out += v[axis] >= 0.0 ? positive[axis] : negative[axis];
  }
  return out;
}

std::string formatMm(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

int fontPx(int image_height, double fraction, int minimum) {
  return std::max(minimum, static_cast<int>(std::lround(image_height * fraction)));
}

}  // namespace detail
}  // namespace bullseye::render
