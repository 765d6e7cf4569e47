#pragma once

// Internal to render/: small VTK building blocks shared by the views. VTK types
// never leave render/.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkLookupTable.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include "geometry/plan.hpp"
#include "geometry/triangle_mesh.hpp"
#include "scene.hpp"
#include "views.hpp"

namespace bullseye::render::detail {

using Rgb = std::array<double, 3>;

// The mesh, or the listed triangles of it, as VTK polygons (all vertices kept).
vtkSmartPointer<vtkPolyData> toPolyData(const TriangleMesh& mesh,
                                        const std::vector<int>* triangles = nullptr);

// Per-cell RGB colours (unsigned char) attached as the polydata's cell scalars.
void setCellColours(vtkPolyData& poly, const std::vector<Rgb>& colours);

// A 256-entry table sampling the colour map over [0, max_mm].
vtkSmartPointer<vtkLookupTable> bullseyeLookupTable(const BullseyeColourMap& map, double max_mm);

// Colours of the airway wall's triangles: `base` everywhere, the bullseye colour on U.
std::vector<Rgb> wallColours(const TriangleMesh& mesh, const TargetScene& target,
                             const BullseyeColourMap& map, double max_mm, const Rgb& base);
// Over U's whole triangles and its valid pieces.
double maxBoundaryDistance(const TargetScene& target);
// U's valid pieces (of triangles valid only in part) in the bullseye colour, drawn
// over the grey triangles they lie in: coplanar with them, so each is moved toward
// `camera` (placed already) along its line of sight, by a thousandth of the camera's
// distance: in front in the depth buffer, and the same in the picture. Null without
// pieces.
vtkSmartPointer<vtkActor> validPiecesActor(const TargetScene& target, const BullseyeColourMap& map,
                                           double max_mm, double ambient, double diffuse,
                                           vtkCamera& camera);
// Triangles (each its corners) in their own colours over the wall they lie on, moved
// toward `camera` as validPiecesActor moves U's pieces. Null without triangles.
vtkSmartPointer<vtkActor> liftedTrianglesActor(
    const std::vector<std::array<Eigen::Vector3d, 3>>& triangles, const std::vector<Rgb>& colours,
    double ambient, double diffuse, vtkCamera& camera);

// A surface actor with flat colour and the given opacity.
vtkSmartPointer<vtkActor> surfaceActor(vtkPolyData* poly, const Rgb& colour, double opacity = 1.0,
                                       double ambient = 0.3, double diffuse = 0.7);
// A tube along a polyline, flat shaded (ambient only) when `flat`.
vtkSmartPointer<vtkActor> tubeActor(const std::vector<Eigen::Vector3d>& points, double radius,
                                    const Rgb& colour, bool closed = false, bool flat = false);
vtkSmartPointer<vtkActor> sphereActor(const Eigen::Vector3d& centre, double radius,
                                      const Rgb& colour);

// Points along the plan every `step` mm (and at the end).
std::vector<Eigen::Vector3d> planPolyline(const Plan& plan, double step_mm);

// The funnel as a tube of varying radius, one ring per disc: the same lofting
// (tubeMesh, open ends) as the exported funnel mesh.
vtkSmartPointer<vtkPolyData> funnelSurface(const std::vector<FunnelDisc>& discs, int sides = 48);

// `preferred` made perpendicular to `axis`; falls back to `fallback` when nearly parallel.
Eigen::Vector3d viewUpFor(const Eigen::Vector3d& axis, const Eigen::Vector3d& preferred,
                          const Eigen::Vector3d& fallback);

// Text in normalised viewport coordinates (0..1), size in pixels.
enum class Anchor { TopLeft, TopRight, BottomLeft, BottomRight, Centre, TopCentre, BottomCentre };
vtkSmartPointer<vtkTextActor> textActor(const std::string& text, double x, double y, int size_px,
                                        const Rgb& colour, Anchor anchor = Anchor::TopLeft,
                                        bool bold = false, bool shadow = false);

// A vertical colour legend for the bullseye distances, at the right edge.
vtkSmartPointer<vtkScalarBarActor> bullseyeScalarBar(vtkLookupTable* lut, int image_height,
                                                     const Rgb& text_colour);

// A filled axis-aligned rectangle in display pixels (origin bottom-left).
vtkSmartPointer<vtkActor2D> rectangle2D(double x0, double y0, double x1, double y1,
                                        const Rgb& colour);
// A polyline in display pixels.
vtkSmartPointer<vtkActor2D> polyline2D(const std::vector<Eigen::Vector2d>& points,
                                       const Rgb& colour, double width = 1.0);

// The closest vertex of a mesh to p (brute force), or p when the mesh is empty.
Eigen::Vector3d closestVertex(const TriangleMesh& mesh, const Eigen::Vector3d& p);

// The patient direction(s) a RAS vector points to: "S", "RA" (dominant first; a second
// letter when its component is at least half the largest).
std::string directionLetters(const Eigen::Vector3d& v);

// "3.25"
std::string formatMm(double value, int decimals = 2);

// Font size in pixels for a fraction of the image height, at least `minimum`.
int fontPx(int image_height, double fraction, int minimum = 9);

}  // namespace bullseye::render::detail
