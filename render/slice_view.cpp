// View 3: axial, coronal and sagittal slices through the target.
//
// The slices are resampled here, in RAS, into one RGB picture (CT in a window, label
// outlines, plan and target drawn into the pixels); VTK only shows that picture
// pixel for pixel and puts the text on top.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <vtkActor2D.h>
#include <vtkImageData.h>
#include <vtkImageMapper.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include "detail/vtk_offscreen_window.hpp"
#include "detail/vtk_scene_tools.hpp"
#include "geometry/angles.hpp"
#include "palette.hpp"
#include "views.hpp"

namespace bullseye::render {

using namespace detail;

namespace {

using Pixel = std::array<std::uint8_t, 3>;

const Pixel kLungOutline = {80, 200, 255};
const Pixel kAirwayOutline = {255, 215, 40};
const Pixel kVesselOutline = {255, 50, 50};
const Pixel kPlanColour = {40, 230, 70};
const Pixel kTargetColour = {255, 105, 185};
const Pixel kBackground = {12, 12, 16};

struct Canvas {
  int width = 0;
  int height = 0;
  std::vector<Pixel> pixels;  // rows from the top
  Canvas(int w, int h)
      : width(w), height(h), pixels(static_cast<std::size_t>(w * h), kBackground) {}
  void set(int x, int y, const Pixel& p) {
    if (x >= 0 && y >= 0 && x < width && y < height)
      pixels[static_cast<std::size_t>(y * width + x)] = p;
  }
};

// One slice plane: a pixel (u, v) of the panel, counted from its top-left corner,
// is at centre + (u - s/2 + 0.5) * mm * right - (v - s/2 + 0.5) * mm * down_is_minus_up.
struct SlicePlane {
  const char* title;
  Eigen::Vector3d right;  // RAS direction of increasing image column
  Eigen::Vector3d up;     // RAS direction toward the image top
};

double sampleScalar(const ScalarVolume& volume, const Eigen::Vector3d& ras, double outside) {
  const Eigen::Vector3d ijk = volume.grid.indexFromRas(ras);
  const Eigen::Vector3i size = volume.grid.size;
  const int i0 = static_cast<int>(std::floor(ijk.x()));
  const int j0 = static_cast<int>(std::floor(ijk.y()));
  const int k0 = static_cast<int>(std::floor(ijk.z()));
  if (i0 < 0 || j0 < 0 || k0 < 0 || i0 + 1 >= size.x() || j0 + 1 >= size.y() || k0 + 1 >= size.z())
    return outside;
  const double fx = ijk.x() - i0;
  const double fy = ijk.y() - j0;
  const double fz = ijk.z() - k0;
  double value = 0.0;
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dx ? fx : 1.0 - fx) * (dy ? fy : 1.0 - fy) * (dz ? fz : 1.0 - fz);
        value += w * volume.at(i0 + dx, j0 + dy, k0 + dz);
      }
    }
  }
  return value;
}

std::uint8_t sampleLabel(const LabelVolume* volume, const Eigen::Vector3d& ras) {
  if (volume == nullptr)
    return 0;
  const Eigen::Vector3d ijk = volume->grid.indexFromRas(ras);
  const int i = static_cast<int>(std::lround(ijk.x()));
  const int j = static_cast<int>(std::lround(ijk.y()));
  const int k = static_cast<int>(std::lround(ijk.z()));
  return volume->grid.inBounds(i, j, k) ? volume->at(i, j, k) : 0;
}

void drawLine(Canvas& canvas, Eigen::Vector2d a, Eigen::Vector2d b, const Pixel& colour,
              int thickness, int x0, int y0, int side) {
  const double length = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length * 2.0)));
  const int lo = -(thickness - 1) / 2;
  const int hi = thickness / 2;
  for (int s = 0; s <= steps; ++s) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
    const int px = static_cast<int>(std::floor(p.x()));
    const int py = static_cast<int>(std::floor(p.y()));
    for (int dy = lo; dy <= hi; ++dy) {
      for (int dx = lo; dx <= hi; ++dx) {
        const int x = px + dx;
        const int y = py + dy;
        if (x >= 0 && y >= 0 && x < side && y < side)
          canvas.set(x0 + x, y0 + y, colour);
      }
    }
  }
}

void drawRing(Canvas& canvas, const Eigen::Vector2d& c, double radius, const Pixel& colour,
              int thickness, int x0, int y0, int side) {
  constexpr int kSegments = 48;
  for (int k = 0; k < kSegments; ++k) {
    const double a0 = 2.0 * kPi * k / kSegments;
    const double a1 = 2.0 * kPi * (k + 1) / kSegments;
    drawLine(canvas, c + radius * Eigen::Vector2d(std::cos(a0), std::sin(a0)),
             c + radius * Eigen::Vector2d(std::cos(a1), std::sin(a1)), colour, thickness, x0, y0,
             side);
  }
}

// Draws one panel of side `side` pixels with its top-left corner at (x0, y0).
void drawPanel(Canvas& canvas, int x0, int y0, int side, double fov_mm, const SlicePlane& plane,
               const AnatomyScene& anatomy, const TargetScene& target,
               const SliceViewOptions& options) {
  const double mm = fov_mm / side;
  const Eigen::Vector3d& centre = target.target;
  auto ras = [&](int u, int v) {
    return Eigen::Vector3d(centre + (u - side / 2.0 + 0.5) * mm * plane.right -
                           (v - side / 2.0 + 0.5) * mm * plane.up);
  };
  const std::size_t n = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
  std::vector<std::uint8_t> lung(n), airway(n), vessel(n);
  const bool has_ct = anatomy.ct != nullptr;
  const double lo = options.level_hu - 0.5 * options.window_hu;
  for (int v = 0; v < side; ++v) {
    for (int u = 0; u < side; ++u) {
      const Eigen::Vector3d p = ras(u, v);
      const std::size_t i = static_cast<std::size_t>(v * side + u);
      const std::uint8_t labels = sampleLabel(anatomy.slice_labels.get(), p);
      lung[i] = (labels & slice_label::kLung) != 0;
      airway[i] = (labels & slice_label::kAirway) != 0;
      vessel[i] = (labels & slice_label::kVessel) != 0;
      Pixel pixel;
      if (has_ct) {
        const double hu = sampleScalar(*anatomy.ct, p, -1000.0);
        const double g = std::clamp((hu - lo) / options.window_hu, 0.0, 1.0) * 255.0;
        const auto grey = static_cast<std::uint8_t>(std::lround(g));
        pixel = {grey, grey, grey};
      } else {
        // Label-map slices: filled labels instead of a CT.
        pixel = {30, 30, 34};
        if (lung[i])
          pixel = {95, 100, 110};
        if (vessel[i])
          pixel = {150, 25, 30};
        if (airway[i])
          pixel = {200, 170, 40};
      }
      canvas.set(x0 + u, y0 + v, pixel);
    }
  }
  // Outlines: labelled pixels with an unlabelled 4-neighbour, thickened on large panels.
  const int outline_px = std::max(1, side / 300);
  auto outline = [&](const std::vector<std::uint8_t>& mask, const Pixel& colour) {
    for (int v = 0; v < side; ++v) {
      for (int u = 0; u < side; ++u) {
        if (!mask[static_cast<std::size_t>(v * side + u)])
          continue;
        bool edge = false;
        for (auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int uu = u + du;
          const int vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= side || vv >= side)
            continue;
          edge = edge || !mask[static_cast<std::size_t>(vv * side + uu)];
        }
        if (edge) {
          for (int dv = 0; dv < outline_px; ++dv)
            for (int du = 0; du < outline_px; ++du)
              if (u + du < side && v + dv < side)
                canvas.set(x0 + u + du, y0 + v + dv, colour);
        }
      }
    }
  };
  outline(lung, kLungOutline);
  outline(vessel, kVesselOutline);
  outline(airway, kAirwayOutline);

  auto pixelOf = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - centre;
    return Eigen::Vector2d(d.dot(plane.right) / mm + side / 2.0,
                           -d.dot(plane.up) / mm + side / 2.0);
  };
  const int thickness = std::max(1, side / 170);
  if (target.hasPlan()) {
    const std::vector<Eigen::Vector3d> line = planPolyline(*target.plan, 0.5);
    for (std::size_t k = 0; k + 1 < line.size(); ++k)
      drawLine(canvas, pixelOf(line[k]), pixelOf(line[k + 1]), kPlanColour, thickness, x0, y0,
               side);
  }
  drawRing(canvas, pixelOf(target.target), std::max(4.0, side * 0.022), kTargetColour, thickness,
           x0, y0, side);
}

}  // namespace

RgbImage renderSlices(const OffscreenContext& context, const AnatomyScene& anatomy,
                      const TargetScene& target, const SliceViewOptions& options) {
  const int width = context.width();
  const int height = context.height();
  // A wide picture puts the three panels in a row; otherwise a 2x2 grid whose
  // fourth cell holds the legend.
  const bool row = width >= 2 * height;
  const int columns = row ? 3 : 2;
  const int rows = row ? 1 : 2;
  const int title_px = fontPx(height, row ? 0.06 : 0.03);
  const int cell_w = width / columns;
  const int cell_h = (height - title_px) / rows;
  const int side = std::max(8, std::min(cell_w, cell_h) - 4);

  double extent = 0.0;
  if (target.hasPlan()) {
    for (const Eigen::Vector3d& p : planPolyline(*target.plan, 2.0))
      extent = std::max(extent, 2.0 * (p - target.target).cwiseAbs().maxCoeff());
  }
  const double fov = std::max(options.min_field_of_view_mm, options.plan_margin_factor * extent);

  // Radiological convention: patient right on the image left; anterior on the
  // left of the sagittal slice.
  const SlicePlane planes[3] = {
      {"Axial", -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
      {"Coronal", -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()},
      {"Sagittal", -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()},
  };
  Canvas canvas(width, height);
  struct PanelPlace {
    int x0, y0;
  };
  std::vector<PanelPlace> places;
  for (int p = 0; p < 3; ++p) {
    const int c = p % columns;
    const int r = p / columns;
    const int x0 = c * cell_w + (cell_w - side) / 2;
    const int y0 = title_px + r * cell_h + (cell_h - side) / 2;
    places.push_back({x0, y0});
    drawPanel(canvas, x0, y0, side, fov, planes[p], anatomy, target, options);
  }

  // The picture, bottom row first for VTK.
  vtkNew<vtkImageData> image;
  image->SetDimensions(width, height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* out = static_cast<std::uint8_t*>(image->GetScalarPointer());
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Pixel& p = canvas.pixels[static_cast<std::size_t>((height - 1 - y) * width + x)];
      std::copy(p.begin(), p.end(), out + static_cast<std::size_t>(y * width + x) * 3);
    }
  }
  vtkNew<vtkImageMapper> mapper;
  mapper->SetInputData(image);
  mapper->SetColorWindow(255.0);
  mapper->SetColorLevel(127.5);
  vtkNew<vtkActor2D> picture;
  picture->SetMapper(mapper);
  picture->SetPosition(0.0, 0.0);

  vtkNew<vtkRenderer> base;
  base->SetLayer(0);
  base->SetBackground(kBackground[0] / 255.0, kBackground[1] / 255.0, kBackground[2] / 255.0);
  base->AddActor2D(picture);
  // Text on a layer above the picture.
  vtkNew<vtkRenderer> renderer;
  renderer->SetLayer(1);
  const Rgb white = palette::kTextOnDark;
  const Rgb light = palette::kSecondaryTextOnDark;
  const Rgb yellow = palette::kHighlightTextOnDark;
  const int small = fontPx(height, row ? 0.04 : 0.02);
  const int letters = fontPx(height, row ? 0.045 : 0.024);
  std::string caption = target.name + "  slices through the target";
  if (!target.hasPlan())
    caption += "  -  no plan found";
  renderer->AddActor2D(textActor(caption, 0.01, 0.995, fontPx(height, row ? 0.05 : 0.026), white,
                                 Anchor::TopLeft, true));
  auto nx = [&](double x) { return x / width; };
  auto ny = [&](double y) { return 1.0 - y / height; };  // from top-down pixels
  for (int p = 0; p < 3; ++p) {
    const double x0 = places[static_cast<std::size_t>(p)].x0;
    const double y0 = places[static_cast<std::size_t>(p)].y0;
    const double pad = 4.0;
    renderer->AddActor2D(textActor(planes[p].title, nx(x0 + pad), ny(y0 + pad), small, yellow,
                                   Anchor::TopLeft, true, true));
    const Eigen::Vector3d& r = planes[p].right;
    const Eigen::Vector3d& u = planes[p].up;
    renderer->AddActor2D(textActor(directionLetters(u), nx(x0 + side / 2.0), ny(y0 + pad), letters,
                                   white, Anchor::TopCentre, true, true));
    renderer->AddActor2D(textActor(directionLetters(-u), nx(x0 + side / 2.0), ny(y0 + side - pad),
                                   letters, white, Anchor::BottomCentre, true, true));
    renderer->AddActor2D(textActor(directionLetters(-r), nx(x0 + pad), ny(y0 + side / 2.0), letters,
                                   white, Anchor::BottomLeft, true, true));
    renderer->AddActor2D(textActor(directionLetters(r), nx(x0 + side - pad), ny(y0 + side / 2.0),
                                   letters, white, Anchor::BottomRight, true, true));
  }
  const std::string source = anatomy.ct ? "CT, lung window W " + formatMm(options.window_hu, 0) +
                                              " / L " + formatMm(options.level_hu, 0) + " HU"
                                        : "label maps (no CT in the case)";
  const std::string legend = source + "\nradiological convention:\n  patient right on image left" +
                             "\nfield of view " + formatMm(fov, 0) + " mm" +
                             "\noutlines: lung (cyan),\n  airways (yellow), vessels (red)" +
                             "\nplan projection (green)\ntarget (pink ring)";
  if (row) {
    renderer->AddActor2D(
        textActor(legend, 0.99, 0.995, fontPx(height, 0.028), light, Anchor::TopRight));
  } else {
    renderer->AddActor2D(textActor(legend, nx(cell_w + 0.06 * cell_w),
                                   ny(title_px + cell_h + 0.1 * cell_h), fontPx(height, 0.022),
                                   light, Anchor::TopLeft));
  }

  auto window = makeRenderWindow(context);
  window->SetNumberOfLayers(2);
  window->AddRenderer(base);
  window->AddRenderer(renderer);
  return renderToImage(*window);
}

}  // namespace bullseye::render
