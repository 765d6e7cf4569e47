// View 5: virtual bronchoscopy (issue 34, item 5): what the bronchoscope sees from
// inside the airway at each fork of its route and at the exit point.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkConeSource.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

#include "detail/vtk_offscreen_window.hpp"
#include "detail/vtk_scene_tools.hpp"
#include "palette.hpp"
#include "views.hpp"

namespace bullseye::render {

using namespace detail;

namespace {

// The route's centreline with its arc length at each point.
class Centreline {
 public:
  explicit Centreline(const std::vector<Eigen::Vector3d>& points) : points_(points) {
    along_.push_back(0.0);
    for (std::size_t k = 1; k < points_.size(); ++k)
      along_.push_back(along_.back() + (points_[k] - points_[k - 1]).norm());
  }
  double length() const { return along_.back(); }
  double at(std::size_t k) const { return along_[std::min(k, along_.size() - 1)]; }
  // The point at arc length s (clamped to the line), linear between points.
  Eigen::Vector3d point(double s) const {
    s = std::clamp(s, 0.0, length());
    const auto upper = std::lower_bound(along_.begin(), along_.end(), s);
    if (upper == along_.begin())
      return points_.front();
    const auto k = static_cast<std::size_t>(upper - along_.begin());
    const double gap = along_[k] - along_[k - 1];
    const double t = gap > 0.0 ? (s - along_[k - 1]) / gap : 0.0;
    return points_[k - 1] + t * (points_[k] - points_[k - 1]);
  }
  // The points from arc length s to the end.
  std::vector<Eigen::Vector3d> from(double s) const {
    std::vector<Eigen::Vector3d> out = {point(s)};
    for (std::size_t k = 0; k < points_.size(); ++k)
      if (along_[k] > s)
        out.push_back(points_[k]);
    return out;
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
  std::vector<double> along_;
};

// Where one panel's camera stands and what it looks at.
struct Stop {
  Eigen::Vector3d eye;
  Eigen::Vector3d focal;
  double along_mm = 0.0;  // of the fork (or the exit node) along the route
  std::string caption;
  bool exit = false;
};

std::vector<Stop> stopsOf(const TargetScene& target, const Centreline& line,
                          const BronchoscopyViewOptions& options) {
  std::vector<Stop> stops;
  const auto forks = target.route_forks.size();
  const std::size_t shown =
      std::min<std::size_t>(forks, static_cast<std::size_t>(std::max(0, options.max_panels - 1)));
  for (std::size_t f = forks - shown; f < forks; ++f) {
    const TargetScene::RouteFork& fork = target.route_forks[f];
    // The fork lies between the last point of the parent and the first of the child.
    const double s = 0.5 * (line.at(fork.index - 1) + line.at(fork.index));
    Stop stop;
    stop.eye = line.point(s - options.behind_fork_mm);
    stop.focal = line.point(s + options.ahead_mm);
    stop.along_mm = s;
    stop.caption =
        "fork to gen. " + std::to_string(fork.generation) + ", " + formatMm(s, 0) + " mm";
    stops.push_back(stop);
  }
  Stop exit;
  exit.eye = line.point(line.length() - options.behind_exit_mm);
  exit.focal = target.insertion_point;
  exit.along_mm = line.length();
  exit.caption = "exit, gen. " + std::to_string(target.route_generation) + ", " +
                 formatMm(line.length(), 0) + " mm";
  exit.exit = true;
  stops.push_back(exit);
  return stops;
}

vtkSmartPointer<vtkActor> coneActor(const Eigen::Vector3d& tip, const Eigen::Vector3d& direction,
                                    double height, double radius, const Rgb& colour) {
  vtkNew<vtkConeSource> cone;
  const Eigen::Vector3d centre = tip - 0.5 * height * direction;
  cone->SetCenter(centre.x(), centre.y(), centre.z());
  cone->SetDirection(direction.x(), direction.y(), direction.z());
  cone->SetHeight(height);
  cone->SetRadius(radius);
  cone->SetResolution(24);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(cone->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  return actor;
}

vtkSmartPointer<vtkRenderer> panelRenderer(const std::array<double, 4>& viewport,
                                           const BronchoscopyViewOptions& options) {
  auto panel = vtkSmartPointer<vtkRenderer>::New();
  panel->SetViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  panel->SetBackground(options.background[0], options.background[1], options.background[2]);
  panel->AutomaticLightCreationOff();
  vtkNew<vtkLight> light;  // the scope's own light, from the camera
  light->SetLightTypeToHeadlight();
  panel->AddLight(light);
  return panel;
}

}  // namespace

RgbImage renderBronchoscopy(const OffscreenContext& context, const AnatomyScene& anatomy,
                            const TargetScene& target, const BronchoscopyViewOptions& options) {
  const int height = context.height();
  auto window = makeRenderWindow(context);
  const Rgb light_text = palette::kTextOnDark;
  const Rgb quiet_text = palette::kQuietTextOnDark;
  const bool has_route = target.hasPlan() && target.route_centreline.size() >= 2;
  if (!has_route) {
    auto panel = panelRenderer({0.0, 0.0, 1.0, 1.0}, options);
    const std::string why =
        target.hasPlan() ? "no route along the airway tree to p1"
                         : "no plan found" +
                               (target.status.empty() ? std::string() : " (" + target.status + ")");
    panel->AddActor2D(textActor(target.name + "    virtual bronchoscopy", 0.03, 0.97,
                                fontPx(height, 0.036), light_text, Anchor::TopLeft, true));
    panel->AddActor2D(textActor(why, 0.5, 0.5, fontPx(height, 0.03), quiet_text, Anchor::Centre));
    window->AddRenderer(panel);
    return renderToImage(*window);
  }

  const Centreline line(target.route_centreline);
  const std::vector<Stop> stops = stopsOf(target, line, options);
  const int count = static_cast<int>(stops.size());
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  const int rows = (count + side - 1) / side;  // the strip keeps only the rows it fills
  const double max_distance = maxBoundaryDistance(target);
  vtkSmartPointer<vtkPolyData> wall;
  if (anatomy.airway_wall && !anatomy.airway_wall->triangles.empty()) {
    wall = toPolyData(*anatomy.airway_wall);
    setCellColours(*wall, wallColours(*anatomy.airway_wall, target, options.colours, max_distance,
                                      palette::kAirway));
  }
  const int panel_height = height / side;
  const int big = fontPx(panel_height, 0.06);
  const int small = fontPx(panel_height, 0.045);
  for (int p = 0; p < side * side; ++p) {
    const int row = p / side;
    const int column = p % side;
    const std::array<double, 4> viewport = {
        static_cast<double>(column) / side, 1.0 - static_cast<double>(row + 1) / side,
        static_cast<double>(column + 1) / side, 1.0 - static_cast<double>(row) / side};
    auto panel = panelRenderer(viewport, options);
    window->AddRenderer(panel);
    if (p >= count)
      continue;
    const Stop& stop = stops[static_cast<std::size_t>(p)];
    Eigen::Vector3d direction = stop.focal - stop.eye;
    if (!(direction.norm() > 1e-6))
      direction = line.point(stop.along_mm) - line.point(stop.along_mm - 1.0);
    if (!(direction.norm() > 1e-6))
      direction = -Eigen::Vector3d::UnitZ();
    direction.normalize();
    vtkCamera* camera = panel->GetActiveCamera();
    camera->SetViewAngle(options.view_angle_deg);
    camera->SetPosition(stop.eye.x(), stop.eye.y(), stop.eye.z());
    camera->SetFocalPoint(stop.focal.x(), stop.focal.y(), stop.focal.z());
    const Eigen::Vector3d up =
        viewUpFor(direction, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
    camera->SetViewUp(up.x(), up.y(), up.z());
    camera->SetClippingRange(0.05, 300.0);
    if (wall) {
      panel->AddActor(surfaceActor(wall, palette::kAirway, 1.0, 0.25, 0.75));
      if (auto pieces =
              validPiecesActor(target, options.colours, max_distance, 0.25, 0.75, *camera))
        panel->AddActor(pieces);
    }
    // The way on, to the exit point.
    const std::vector<Eigen::Vector3d> ahead =
        line.from(stop.exit ? line.length() : stop.along_mm + options.route_gap_mm);
    if (!stop.exit && ahead.size() >= 2)
      panel->AddActor(tubeActor(ahead, options.route_tube_radius_mm, palette::kPlan));
    if (stop.exit) {
      // p_1 and the needle's heading, an arrow in the lumen that ends at p_1.
      const Eigen::Vector3d heading = target.insertion_direction.normalized();
      const double cone = 0.35 * options.arrow_length_mm;
      const Eigen::Vector3d tail = target.insertion_point - options.arrow_length_mm * heading;
      panel->AddActor(tubeActor({tail, target.insertion_point - cone * heading},
                                options.arrow_radius_mm, palette::kPlan));
      panel->AddActor(coneActor(target.insertion_point, heading, cone,
                                2.5 * options.arrow_radius_mm, palette::kPlan));
      panel->AddActor(
          sphereActor(target.insertion_point, options.arrow_radius_mm * 1.6, palette::kTarget));
    }
    if (p == 0) {
      panel->AddActor2D(
          textActor(target.name, 0.04, 0.96, big, light_text, Anchor::TopLeft, true, true));
    }
    panel->AddActor2D(textActor(stop.caption, 0.04, p == 0 ? 0.96 - 1.4 * big / panel_height : 0.96,
                                small, light_text, Anchor::TopLeft, false, true));
    if (stop.exit) {
      const std::string legend = "U: bullseye colours\nneedle: green arrow";
      panel->AddActor2D(
          textActor(legend, 0.04, 0.04, small, quiet_text, Anchor::BottomLeft, false, true));
    }
  }
  RgbImage image = renderToImage(*window);
  image.height = std::min(image.height, rows * panel_height);
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  return image;
}

}  // namespace bullseye::render
