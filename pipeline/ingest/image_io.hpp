#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "env/voxel_grid.hpp"
#include "ingest/seg_nrrd_header.hpp"

namespace bullseye::pipeline {

// Image ingest and export. ITK does the file work inside image_io.cpp; no ITK type
// appears here. Every image a caller sees is in RAS millimetres: ITK's LPS geometry
// is converted in this file and nowhere else (origin_ras = F origin_lps,
// direction_ras = F direction_lps with F = diag(-1, -1, 1)).
//
// Formats: NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd), and a
// DICOM CT series given as a folder. Every failure throws bullseye::InputError with
// one line naming the file and the problem.

struct ImageReadOptions {
  std::size_t max_voxels = 400'000'000;  // larger images are refused before reading
  std::string dicom_series_uid;          // which series of a DICOM folder; "" = the only one
  bool require_nonzero = false;          // label maps: refuse one with no non-zero voxel
};

// A label map; values must lie in 0..255.
LabelVolume readLabelVolume(const std::filesystem::path& file,
                            const ImageReadOptions& options = {});
// A CT (or any scalar image) in its stored units (HU for CT); a folder is read as a
// DICOM series (rescale slope/intercept applied, slices ordered by position).
ScalarVolume readScalarVolume(const std::filesystem::path& file,
                              const ImageReadOptions& options = {});
// The grid of an image, from its header only.
GridGeometry readImageGrid(const std::filesystem::path& file);

// Series instance UIDs of the DICOM files in a folder (sorted).
std::vector<std::string> dicomSeriesUids(const std::filesystem::path& folder);

// 3D Slicer segmentation (.seg.nrrd): segments from the header's SegmentN_* keys
// (parseSegmentHeader).
std::vector<SegmentInfo> readSegmentInfo(const std::filesystem::path& seg_nrrd);
// The voxels of the named segment as a 0/1 label map. Single-layer (3D) files and
// multi-layer (4D, one layer per list axis entry) files are supported.
LabelVolume readSegment(const std::filesystem::path& seg_nrrd, const std::string& segment_name,
                        const ImageReadOptions& options = {});

// Writing picks the format from the extension (.nii, .nii.gz, .nrrd, .nhdr, .mha,
// .mhd). Files are written beside the destination and renamed into place.
void writeLabelVolume(const LabelVolume& volume, const std::filesystem::path& file);
enum class ScalarPixel { Float32, Int16 };
void writeScalarVolume(const ScalarVolume& volume, const std::filesystem::path& file,
                       ScalarPixel pixel = ScalarPixel::Float32);

// A CT as a DICOM series of int16 slices (values rounded and clamped) with synthetic
// patient/study tags; one file per slice, IM0001.dcm ... in `folder` (created).
struct DicomWriteOptions {
  std::string patient_name = "BULLSEYE^PHANTOM";
  std::string patient_id = "BULLSEYE-PHANTOM";
  std::string study_description = "bullseye synthetic phantom";
  std::string series_description = "synthetic chest CT";
};
void writeDicomSeries(const ScalarVolume& ct, const std::filesystem::path& folder,
                      const DicomWriteOptions& options = {});

}  // namespace bullseye::pipeline
