#pragma once

#include <Eigen/Core>

namespace bullseye {

// Every file a user reads or writes is in RAS (3D Slicer's patient frame); ITK's
// physical space is LPS. The two differ by a half turn about the superior axis, so
// the same map converts in both directions. Conversions happen only at ingest and
// export; the core works in RAS millimetres throughout.
Eigen::Vector3d rasFromLps(const Eigen::Vector3d& lps);
Eigen::Vector3d lpsFromRas(const Eigen::Vector3d& ras);

// The linear part of the RAS<->LPS map, for converting direction matrices.
Eigen::Matrix3d rasLpsFlip();

// A unit vector perpendicular to `v` (non-zero, need not be unit), the same for the
// same v: v x e_x, or v x e_y when v is within about 25 degrees of e_x. Every "some
// perpendicular" (tube rings, camera up vectors, phantom branches) is this one.
Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& v);

// A rotation whose third column (a needle's heading) is `heading` normalised, its
// first anyPerpendicular(heading): for tips whose roll does not matter, because every
// arc from them chooses its own twist.
Eigen::Matrix3d frameWithHeading(const Eigen::Vector3d& heading);

}  // namespace bullseye
