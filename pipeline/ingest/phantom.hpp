#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"

namespace bullseye::pipeline {

// A synthetic chest CT with matching label maps, generated deterministically from a
// seed (pure C++; ITK only writes the files). Geometry in RAS mm, axis-aligned:
// direction = identity in RAS, which ITK writes as the LPS direction diag(-1,-1,1)
// (the convention of the Med-RAD label maps). Anatomy:
//   body       elliptic cylinder of soft tissue (40 HU), air (-1000 HU) outside;
//   ribs       elliptic bone rings (+700 HU) inside the body wall;
//   lungs      two ellipsoids of parenchyma (-850 HU, seeded noise) = label `lung`,
//              which contains the airways and vessels inside it;
//   airways    a tree grown by recursive bifurcation from the trachea: >= 6
//              generations, lumen diameter x0.8 per generation, branching angles
//              30-60 degrees; lumen -1000 HU = label `airways`, wall 40 HU;
//   vessels    contrast-filled trees (+200 HU) from each hilum, kept clear of the
//              airways = label `vessels`;
//   nodules    2-3 spheres (30 HU) in the parenchyma, 20-60 mm from an airway wall
//              and >= 3 mm from vessels = label `nodules`;
//   lobes      the right lung cut by an oblique and a horizontal fissure, the left by
//              an oblique one (planes, phantomLobeOf), each lobe mask leaving out a
//              seam of 0.8 mm either side of its fissures, the airway lumen and wall
//              and the vessels, as lobe segmentations do; label k = kPhantomLobes[k-1].
enum class PhantomSize {
  Small,  // 1.6 mm voxels, 163 x 125 x 138: fast, for tests
  Full,   // 0.7 mm voxels, 372 x 286 x 315: like a clinical CT
};

struct PhantomOptions {
  std::uint64_t seed = 1;
  PhantomSize size = PhantomSize::Small;
  bool write_nrrd = true;   // the CT also as NRRD
  bool write_dicom = true;  // the CT also as a DICOM series (dicom/)
};

struct PhantomBranch {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d end = Eigen::Vector3d::Zero();
  double radius_mm = 0.0;  // lumen
  int generation = 0;
};

struct PhantomNodule {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_mm = 0.0;
  double airway_wall_distance_mm = 0.0;  // centre to the nearest airway wall inside the lung
  double vessel_distance_mm = 0.0;       // surface to the nearest vessel surface
};

// The lobes' names, as TotalSegmentator names its lobe masks (the files' stems).
constexpr const char* kPhantomLobes[5] = {"lung_upper_lobe_right", "lung_middle_lobe_right",
                                          "lung_lower_lobe_right", "lung_upper_lobe_left",
                                          "lung_lower_lobe_left"};

// The lobe (1..5, kPhantomLobes) of a point of the phantom's lungs by the fissure
// planes alone, 0 outside the lungs.
int phantomLobeOf(const Eigen::Vector3d& ras);

struct Phantom {
  ScalarVolume ct;  // HU
  LabelVolume airways, vessels, lung, nodules;
  LabelVolume lobes;  // 0 outside every lobe mask, k in kPhantomLobes[k - 1]
  std::vector<PhantomBranch> airway_branches;
  std::vector<PhantomBranch> vessel_branches;
  std::vector<PhantomNodule> nodule_list;
  std::uint64_t seed = 0;
  PhantomSize size = PhantomSize::Small;
};

Phantom generatePhantom(const PhantomOptions& options = {});

// Writes ct.nii.gz, ct.nrrd, dicom/, airways.nii.gz, vessels.nii.gz, lung.nii.gz,
// nodules.nii.gz, lobes/<kPhantomLobes>.nii.gz (a mask each), phantom.json, a ready
// case.yaml and case-lobes.yaml (the lobes instead of the lung map) into `folder`: first into a
// temporary sibling folder, then renamed into place. An existing `folder` is
// replaced only when it holds a phantom.json (an earlier phantom); otherwise
// InputError.
void writePhantom(const Phantom& phantom, const std::filesystem::path& folder,
                  const PhantomOptions& options = {});

const char* phantomSizeName(PhantomSize size);
PhantomSize parsePhantomSize(const std::string& text);  // "small" | "full", else InputError

}  // namespace bullseye::pipeline
