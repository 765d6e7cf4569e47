#include "ingest/image_io.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "pipeline_test_support.hpp"

namespace bullseye::pipeline {
namespace {

namespace fs = std::filesystem;
using testing::expectInputError;
using testing::TempDir;
using testing::writeFile;

LabelVolume sampleLabels() {
  GridGeometry g;
  g.size = Eigen::Vector3i(7, 5, 4);
  g.spacing = Eigen::Vector3d(0.5, 0.75, 1.25);
  g.origin = Eigen::Vector3d(-10.0, 20.0, 30.0);
  // A permuted, flipped axis set: i -> -y, j -> +x, k -> -z (RAS).
  g.direction << 0, 1, 0, -1, 0, 0, 0, 0, -1;
  LabelVolume v(g, 0);
  for (std::size_t i = 0; i < v.data.size(); ++i)
    v.data[i] = static_cast<std::uint8_t>(i % 3);
  return v;
}

void expectSameGrid(const GridGeometry& a, const GridGeometry& b) {
  EXPECT_TRUE(a.matches(b, 1e-5)) << a.describe() << " vs " << b.describe();
}

TEST(ImageIo, LabelMapsRoundTripInRasThroughEveryFormat) {
  TempDir dir("image-io");
  const LabelVolume v = sampleLabels();
  for (const char* name : {"l.nii.gz", "l.nii", "l.nrrd", "l.nhdr", "l.mha", "l.mhd"}) {
    SCOPED_TRACE(name);
    writeLabelVolume(v, dir / name);
    const LabelVolume back = readLabelVolume(dir / name);
    expectSameGrid(back.grid, v.grid);
    EXPECT_EQ(back.data, v.data);
    EXPECT_EQ(readImageGrid(dir / name).size, v.grid.size);
  }
}

// A label map large enough that its compressed stream spans many blocks, with
// structure so the compression is not trivial.
LabelVolume stripedLabels() {
  GridGeometry g;
  g.size = Eigen::Vector3i(90, 80, 70);
  g.spacing = Eigen::Vector3d(0.6, 0.6, 0.8);
  LabelVolume v(g, 0);
  for (std::size_t i = 0; i < v.data.size(); ++i)
    v.data[i] = static_cast<std::uint8_t>((i * 2654435761U >> 13) % 7 == 0 ? 1 : 0);
  return v;
}

std::string readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Damaged compressed inputs are refused, naming the file, instead of being read as
// far as they decode: cut to half, 20 bytes overwritten in the middle (the gzip CRC
// fails), and garbage appended; for .nii.gz and for gzip-encoded .nrrd.
TEST(ImageIo, TruncatedOrCorruptCompressedImagesAreRefused) {
  TempDir dir("image-io-damage");
  const LabelVolume v = stripedLabels();
  for (const char* name : {"v.nii.gz", "v.nrrd"}) {
    SCOPED_TRACE(name);
    const fs::path whole = dir / name;
    writeLabelVolume(v, whole);
    EXPECT_EQ(readLabelVolume(whole).data, v.data);
    const std::string bytes = readBytes(whole);
    ASSERT_GT(bytes.size(), 2000U);
    const fs::path cut = dir / (std::string("cut-") + name);
    writeFile(cut, bytes.substr(0, bytes.size() / 2));
    expectInputError([&] { readLabelVolume(cut); }, {cut.string(), "compressed data is truncated"});
    std::string damaged = bytes;
    for (std::size_t i = 0; i < 20; ++i)
      damaged[damaged.size() / 2 + i] = static_cast<char>(damaged[damaged.size() / 2 + i] ^ 0x5a);
    const fs::path bad = dir / (std::string("bad-") + name);
    writeFile(bad, damaged);
    expectInputError([&] { readLabelVolume(bad); }, {bad.string(), "compressed data is corrupt"});
    const fs::path tail = dir / (std::string("tail-") + name);
    writeFile(tail, bytes + "trailing garbage");
    expectInputError([&] { readLabelVolume(tail); }, {tail.string(), "compressed data is"});
  }
}

// An uncompressed NIfTI must hold the voxel bytes its header promises.
TEST(ImageIo, TruncatedUncompressedNiftiIsRefused) {
  TempDir dir("image-io-short");
  const fs::path whole = dir / "v.nii";
  writeLabelVolume(stripedLabels(), whole);
  const std::string bytes = readBytes(whole);
  const fs::path cut = dir / "cut.nii";
  writeFile(cut, bytes.substr(0, bytes.size() - 1000));
  expectInputError([&] { readLabelVolume(cut); }, {cut.string(), "is truncated", "promises"});
}

// Uncompressed and detached data must hold the bytes their header promises, and a
// complete compressed stream must decode to them: NRRD (attached, detached .nhdr,
// gzip), MetaImage (.mha zlib, .mhd detached raw).
TEST(ImageIo, ShortVoxelDataIsRefusedInEveryFormat) {
  TempDir dir("image-io-short-data");
  const LabelVolume v = stripedLabels();
  const std::size_t bytes = v.data.size();

  // Attached raw NRRD, written by hand: bullseye's writer compresses.
  std::string header =
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 90 80 70\n"
      "space: left-posterior-superior\nspace directions: (0.6,0,0) (0,0.6,0) "
      "(0,0,0.8)\nspace origin: (0,0,0)\nencoding: raw\n\n";
  const std::string voxels(v.data.begin(), v.data.end());
  writeFile(dir / "raw.nrrd", header + voxels);
  EXPECT_EQ(readLabelVolume(dir / "raw.nrrd").data, v.data);
  writeFile(dir / "cut-raw.nrrd", header + voxels.substr(0, bytes - 100));
  expectInputError([&] { readLabelVolume(dir / "cut-raw.nrrd"); },
                   {"cut-raw.nrrd", "is truncated", std::to_string(bytes - 100),
                    "promises " + std::to_string(bytes)});

  // Detached raw NRRD: the .nhdr names a data file that is short.
  std::string detached = header;
  detached.replace(detached.find("encoding: raw\n"), 14, "encoding: raw\ndata file: d.raw\n");
  writeFile(dir / "h.nhdr", detached);
  writeFile(dir / "d.raw", voxels);
  EXPECT_EQ(readLabelVolume(dir / "h.nhdr").data, v.data);
  writeFile(dir / "d.raw", voxels.substr(0, bytes / 2));
  expectInputError([&] { readLabelVolume(dir / "h.nhdr"); }, {"h.nhdr", "is truncated", "d.raw"});
  fs::remove(dir / "d.raw");
  expectInputError([&] { readLabelVolume(dir / "h.nhdr"); }, {"h.nhdr", "d.raw", "not found"});

  // A whole gzip stream that holds less than the header promises.
  std::string gz_header = header;
  gz_header.replace(gz_header.find("encoding: raw"), 13, "encoding: gzip");
  {
    LabelVolume small = v;
    small.grid.size = Eigen::Vector3i(90, 80, 10);
    small.data.resize(static_cast<std::size_t>(90 * 80 * 10));
    writeLabelVolume(small, dir / "small.nii.gz");
  }
  const std::string small_gz = readBytes(dir / "small.nii.gz");
  writeFile(dir / "short-gz.nrrd", gz_header + small_gz);
  expectInputError([&] { readLabelVolume(dir / "short-gz.nrrd"); },
                   {"short-gz.nrrd", "decode to", "promises " + std::to_string(bytes)});

  // MetaImage: .mha holds a zlib stream (bullseye compresses), .mhd a detached file.
  writeLabelVolume(v, dir / "v.mha");
  const std::string mha = readBytes(dir / "v.mha");
  writeFile(dir / "cut.mha", mha.substr(0, mha.size() - mha.size() / 4));
  expectInputError([&] { readLabelVolume(dir / "cut.mha"); },
                   {"cut.mha", "compressed data is truncated", "zlib"});
  writeFile(dir / "plain.mhd",
            "ObjectType = Image\nNDims = 3\nDimSize = 90 80 70\nElementSpacing = 0.6 0.6 "
            "0.8\nElementType = MET_UCHAR\nElementDataFile = plain.raw\n");
  writeFile(dir / "plain.raw", voxels);
  EXPECT_EQ(readLabelVolume(dir / "plain.mhd").data, v.data);
  writeFile(dir / "plain.raw", voxels.substr(0, bytes - 1));
  expectInputError([&] { readLabelVolume(dir / "plain.mhd"); },
                   {"plain.mhd", "is truncated", "plain.raw"});
}

TEST(ImageIo, ItkLpsBecomesRasOnRead) {
  // A NRRD header written by hand in LPS: origin (1, 2, 3), axes identity in LPS.
  TempDir dir("image-io");
  std::string header =
      "NRRD0004\ntype: uint8\ndimension: 3\nspace: left-posterior-superior\nsizes: 2 2 2\n"
      "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (1,2,3)\nencoding: raw\n\n";
  header += std::string(8, '\1');
  writeFile(dir / "lps.nrrd", header);
  const LabelVolume v = readLabelVolume(dir / "lps.nrrd");
  EXPECT_TRUE(v.grid.origin.isApprox(Eigen::Vector3d(-1, -2, 3)));
  EXPECT_TRUE(v.grid.direction.isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()));
  // Voxel (1, 0, 0) is 1 mm to the patient's left: RAS x decreases.
  EXPECT_TRUE(v.grid.rasFromIndex(Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(-2, -2, 3)));
}

TEST(ImageIo, ScalarVolumesRoundTrip) {
  TempDir dir("image-io");
  GridGeometry g = sampleLabels().grid;
  ScalarVolume ct(g, 0.0f);
  for (std::size_t i = 0; i < ct.data.size(); ++i)
    ct.data[i] = -1000.0f + 13.0f * static_cast<float>(i);
  writeScalarVolume(ct, dir / "ct.nii.gz");
  writeScalarVolume(ct, dir / "ct16.nrrd", ScalarPixel::Int16);
  const ScalarVolume a = readScalarVolume(dir / "ct.nii.gz");
  const ScalarVolume b = readScalarVolume(dir / "ct16.nrrd");
  expectSameGrid(a.grid, g);
  expectSameGrid(b.grid, g);
  EXPECT_EQ(a.data, ct.data);
  EXPECT_EQ(b.data, ct.data);
}

TEST(ImageIo, DicomSeriesRoundTripsGeometryAndHu) {
  TempDir dir("image-io");
  GridGeometry g;
  g.size = Eigen::Vector3i(16, 12, 6);
  g.spacing = Eigen::Vector3d(0.8, 0.8, 1.5);
  g.origin = Eigen::Vector3d(-5.0, 7.0, -20.0);
  g.direction = Eigen::Matrix3d::Identity();  // LPS diag(-1,-1,1), like a scanner writes
  ScalarVolume ct(g, 0.0f);
  for (std::size_t i = 0; i < ct.data.size(); ++i)
    ct.data[i] = static_cast<float>(static_cast<int>(i % 2000) - 1000);
  writeDicomSeries(ct, dir / "dicom");
  EXPECT_EQ(dicomSeriesUids(dir / "dicom").size(), 1u);
  const ScalarVolume back = readScalarVolume(dir / "dicom");
  expectSameGrid(back.grid, g);
  EXPECT_EQ(back.data, ct.data);

  // Two series in one folder: ambiguous unless a UID is given.
  writeDicomSeries(ct, dir / "other");
  for (const auto& entry : fs::directory_iterator(dir / "other")) {
    fs::copy_file(entry.path(), dir / "dicom" / ("B" + entry.path().filename().string()));
  }
  const auto uids = dicomSeriesUids(dir / "dicom");
  ASSERT_EQ(uids.size(), 2u);
  expectInputError([&] { readScalarVolume(dir / "dicom"); }, {"2 DICOM series", uids[0], uids[1]});
  ImageReadOptions options;
  options.dicom_series_uid = uids[1];
  EXPECT_EQ(readScalarVolume(dir / "dicom", options).grid.size, g.size);
}

// A missing or duplicated slice would shift every slice after it: refused, naming the
// series and the two files on either side.
TEST(ImageIo, DicomSeriesWithAMissingOrDuplicatedSliceIsRefused) {
  TempDir dir("image-io-dicom-gap");
  GridGeometry g;
  g.size = Eigen::Vector3i(8, 8, 7);
  g.spacing = Eigen::Vector3d(0.8, 0.8, 1.5);
  ScalarVolume ct(g, 0.0f);
  for (std::size_t i = 0; i < ct.data.size(); ++i)
    ct.data[i] = static_cast<float>(i % 100);
  writeDicomSeries(ct, dir / "gap");
  writeDicomSeries(ct, dir / "twice");
  const auto files = [](const fs::path& folder) {
    std::vector<fs::path> out;
    for (const auto& entry : fs::directory_iterator(folder))
      out.push_back(entry.path());
    std::sort(out.begin(), out.end());
    return out;
  };
  ASSERT_EQ(files(dir / "gap").size(), 7u);
  const std::string uid = dicomSeriesUids(dir / "gap").front();
  EXPECT_EQ(readScalarVolume(dir / "gap").grid.size, g.size);
  fs::remove(files(dir / "gap")[3]);
  expectInputError([&] { readScalarVolume(dir / "gap"); },
                   {(dir / "gap").string(), uid, "3 mm apart", "1.5 mm", "a missing slice"});
  const fs::path copied = files(dir / "twice")[2];
  fs::copy_file(copied, dir / "twice" / ("copy-" + copied.filename().string()));
  expectInputError([&] { readScalarVolume(dir / "twice"); },
                   {"twice", "same position", "a duplicated slice"});
}

TEST(ImageIo, BadFilesGiveOneLineNamingTheFile) {
  TempDir dir("image-io");
  expectInputError([&] { readLabelVolume(dir / "absent.nii.gz"); },
                   {"absent.nii.gz", "file not found"});

  // A truncated .nii.gz.
  writeLabelVolume(sampleLabels(), dir / "full.nii.gz");
  {
    std::ifstream in(dir / "full.nii.gz", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    writeFile(dir / "cut.nii.gz", bytes.substr(0, bytes.size() / 2));
  }
  expectInputError([&] { readLabelVolume(dir / "cut.nii.gz"); }, {"cut.nii.gz"});
  writeFile(dir / "garbage.nii.gz", "not an image at all");
  expectInputError([&] { readLabelVolume(dir / "garbage.nii.gz"); }, {"garbage.nii.gz"});

  // 2D and 4D images.
  writeFile(
      dir / "flat.nrrd",
      "NRRD0004\ntype: uint8\ndimension: 2\nsizes: 4 4\nencoding: raw\n\n" + std::string(16, '\1'));
  expectInputError([&] { readLabelVolume(dir / "flat.nrrd"); },
                   {"flat.nrrd", "2D image", "3D image is needed"});
  writeFile(dir / "time.nrrd",
            "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 2 2 2 3\nencoding: raw\n\n" +
                std::string(24, '\1'));
  expectInputError([&] { readLabelVolume(dir / "time.nrrd"); }, {"time.nrrd", "4D image"});

  // Zero spacing, written by hand.
  writeFile(
      dir / "zero.nrrd",
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 0 1 1\nencoding: raw\n\n" +
          std::string(8, '\1'));
  expectInputError([&] { readLabelVolume(dir / "zero.nrrd"); }, {"zero.nrrd", "spacing"});

  // A skewed (not orthonormal) direction, and an origin that is not a number.
  writeFile(dir / "skew.nrrd",
            "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace: left-posterior-superior\n"
            "space directions: (1,0,0) (0.5,1,0) (0,0,1)\nencoding: raw\n\n" +
                std::string(8, '\1'));
  expectInputError([&] { readLabelVolume(dir / "skew.nrrd"); },
                   {"skew.nrrd", "direction is not orthonormal"});
  writeFile(
      dir / "nan.nrrd",
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace: left-posterior-superior\n"
      "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (nan,0,0)\nencoding: raw\n\n" +
          std::string(8, '\1'));
  expectInputError([&] { readLabelVolume(dir / "nan.nrrd"); }, {"nan.nrrd"});

  // An empty label map, and one over the voxel limit.
  LabelVolume empty = sampleLabels();
  std::fill(empty.data.begin(), empty.data.end(), 0);
  writeLabelVolume(empty, dir / "empty.nii.gz");
  ImageReadOptions nonzero;
  nonzero.require_nonzero = true;
  expectInputError([&] { readLabelVolume(dir / "empty.nii.gz", nonzero); },
                   {"empty.nii.gz", "empty"});
  ImageReadOptions small;
  small.max_voxels = 100;
  expectInputError([&] { readLabelVolume(dir / "full.nii.gz", small); },
                   {"full.nii.gz", "140 voxels", "limit of 100"});
  writeFile(
      dir / "big.nrrd",
      "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n" +
          std::string(16, '\x7f'));
  expectInputError([&] { readLabelVolume(dir / "big.nrrd"); }, {"big.nrrd", "0..255"});
}

TEST(ImageIo, SlicerSegmentationsByName) {
  TempDir dir("image-io");
  const std::string common =
      "NRRD0004\ntype: uint8\nspace: left-posterior-superior\nencoding: raw\n"
      "Segment0_ID:=Segment_1\nSegment0_Name:=Airways\nSegment0_LabelValue:=1\nSegment0_Layer:=0\n"
      "Segment1_ID:=Segment_2\nSegment1_Name:=Vessels\nSegment1_LabelValue:=2\nSegment1_Layer:=0\n";
  writeFile(dir / "single.seg.nrrd",
            common +
                "dimension: 3\nsizes: 2 2 2\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n"
                "space origin: (0,0,0)\n\n" +
                std::string("\1\2\0\1\2\2\0\0", 8));
  const auto info = readSegmentInfo(dir / "single.seg.nrrd");
  ASSERT_EQ(info.size(), 2u);
  EXPECT_EQ(info[1].name, "Vessels");
  EXPECT_EQ(info[1].label_value, 2);
  const LabelVolume vessels = readSegment(dir / "single.seg.nrrd", "Vessels");
  EXPECT_EQ(vessels.data, (std::vector<std::uint8_t>{0, 1, 0, 0, 1, 1, 0, 0}));
  expectInputError([&] { readSegment(dir / "single.seg.nrrd", "Heart"); },
                   {"no segment named 'Heart'", "'Airways'"});

  // Two layers (4D, first axis a list): Vessels on layer 1 with value 1.
  const std::string layered =
      "NRRD0004\ntype: uint8\nspace: left-posterior-superior\nencoding: raw\ndimension: 4\nsizes: "
      "2 2 1 1\n"
      "kinds: list domain domain domain\nspace directions: none (1,0,0) (0,1,0) (0,0,1)\nspace "
      "origin: (0,0,0)\n"
      "Segment0_Name:=Airways\nSegment0_LabelValue:=1\nSegment0_Layer:=0\n"
      "Segment1_Name:=Vessels\nSegment1_LabelValue:=1\nSegment1_Layer:=1\n\n";
  writeFile(dir / "layers.seg.nrrd", layered + std::string("\1\1\0\1", 4));
  const LabelVolume layer1 = readSegment(dir / "layers.seg.nrrd", "Vessels");
  EXPECT_EQ(layer1.grid.size, Eigen::Vector3i(2, 1, 1));
  EXPECT_EQ(layer1.data, (std::vector<std::uint8_t>{1, 1}));
  EXPECT_EQ(readSegment(dir / "layers.seg.nrrd", "Airways").data,
            (std::vector<std::uint8_t>{1, 0}));
}

}  // namespace
}  // namespace bullseye::pipeline
