#include "ingest/itk_bridge.hpp"

#include <zlib.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "errors.hpp"
#include "pipeline_test_support.hpp"

namespace bullseye::pipeline::itk_bridge {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// A NIfTI-1 file written byte by byte (so that every datatype, byte order and
// scaling can be made), gzip-compressed. An oblique sform with an LPS flip.
struct NiftiSpec {
  std::int16_t datatype = 2;  // NIFTI_TYPE_UINT8
  int bytes_per_voxel = 1;
  bool big_endian = false;
  float scl_slope = 0.0F;
  float scl_inter = 0.0F;
};

template <typename T>
void put(std::vector<unsigned char>& out, std::size_t at, T value, bool big_endian) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  for (std::size_t b = 0; b < sizeof(T); ++b)
    out[at + b] = bytes[big_endian ? sizeof(T) - 1 - b : b];
}

fs::path writeNifti(const fs::path& file, const NiftiSpec& spec,
                    const std::vector<double>& values) {
  const std::array<std::int16_t, 3> size = {5, 4, 3};
  std::vector<unsigned char> bytes(352, 0);
  const bool be = spec.big_endian;
  put<std::int32_t>(bytes, 0, 348, be);
  const std::int16_t dims[8] = {3, size[0], size[1], size[2], 1, 1, 1, 1};
  for (int d = 0; d < 8; ++d)
    put<std::int16_t>(bytes, 40 + 2 * static_cast<std::size_t>(d), dims[d], be);
  put<std::int16_t>(bytes, 70, spec.datatype, be);
  put<std::int16_t>(bytes, 72, static_cast<std::int16_t>(8 * spec.bytes_per_voxel), be);
  const float pixdim[4] = {1.0F, 0.5F, 0.75F, 1.25F};
  for (int d = 0; d < 4; ++d)
    put<float>(bytes, 76 + 4 * static_cast<std::size_t>(d), pixdim[d], be);
  put<float>(bytes, 108, 352.0F, be);  // vox_offset
  put<float>(bytes, 112, spec.scl_slope, be);
  put<float>(bytes, 116, spec.scl_inter, be);
  put<std::int16_t>(bytes, 254, 2, be);  // sform_code: aligned
  // srow: a rotation of 30 degrees about z, spacing as pixdim, an offset.
  const float c = 0.8660254F, s = 0.5F;
  const float srow[3][4] = {{-0.5F * c, 0.75F * s, 0.0F, 12.0F},
                            {-0.5F * s, -0.75F * c, 0.0F, -7.5F},
                            {0.0F, 0.0F, 1.25F, 30.0F}};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k)
      put<float>(bytes, 280 + 16 * static_cast<std::size_t>(r) + 4 * static_cast<std::size_t>(k),
                 srow[r][k], be);
  std::memcpy(bytes.data() + 344, "n+1\0", 4);
  for (double v : values) {
    const std::size_t at = bytes.size();
    bytes.resize(at + static_cast<std::size_t>(spec.bytes_per_voxel));
    switch (spec.datatype) {
      case 2:
        put<std::uint8_t>(bytes, at, static_cast<std::uint8_t>(v), be);
        break;
      case 4:
        put<std::int16_t>(bytes, at, static_cast<std::int16_t>(v), be);
        break;
      case 512:
        put<std::uint16_t>(bytes, at, static_cast<std::uint16_t>(v), be);
        break;
      case 8:
        put<std::int32_t>(bytes, at, static_cast<std::int32_t>(v), be);
        break;
      case 16:
        put<float>(bytes, at, static_cast<float>(v), be);
        break;
      case 64:
        put<double>(bytes, at, v, be);
        break;
      default:
        ADD_FAILURE() << "datatype " << spec.datatype;
    }
  }
  gzFile gz = gzopen(file.c_str(), "wb");
  EXPECT_NE(gz, nullptr);
  EXPECT_EQ(gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size())),
            static_cast<int>(bytes.size()));
  gzclose(gz);
  return file;
}

std::vector<double> labelValues() {
  std::vector<double> v(5 * 4 * 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = static_cast<double>((i * 7) % 5 == 0 ? 0 : (i % 4) + (i == 17 ? 250 : 0));
  return v;
}

void expectSameRead(const fs::path& file) {
  RawGrid fast_grid, itk_grid;
  std::vector<std::uint8_t> fast, itk;
  readLabels(file, 1000, fast_grid, fast, LabelDecoding::Fastest);
  readLabels(file, 1000, itk_grid, itk, LabelDecoding::ItkOnly);
  EXPECT_EQ(fast, itk);
  EXPECT_EQ(fast_grid.size, itk_grid.size);
  EXPECT_EQ(fast_grid.spacing, itk_grid.spacing);
  EXPECT_EQ(fast_grid.origin_lps, itk_grid.origin_lps);
  EXPECT_EQ(fast_grid.direction_lps, itk_grid.direction_lps);
}

// The decode-once path must read exactly what ITK reads: every voxel, the grid to
// the last bit, for every label datatype and both byte orders.
TEST(ItkBridge, GzipNiftiLabelsDecodedOnceAreWhatItkReads) {
  TempDir dir("itk-bridge-nifti");
  const std::vector<double> values = labelValues();
  const std::vector<std::pair<std::int16_t, int>> types = {{2, 1}, {4, 2},  {512, 2},
                                                           {8, 4}, {16, 4}, {64, 8}};
  for (const auto& [datatype, width] : types) {
    for (bool big_endian : {false, true}) {
      SCOPED_TRACE("datatype " + std::to_string(datatype) + (big_endian ? " BE" : " LE"));
      NiftiSpec spec;
      spec.datatype = datatype;
      spec.bytes_per_voxel = width;
      spec.big_endian = big_endian;
      spec.scl_slope = big_endian ? 1.0F : 0.0F;  // both mean "stored values as they are"
      const fs::path file = writeNifti(
          dir / ("t" + std::to_string(datatype) + (big_endian ? "be" : "le") + ".nii.gz"), spec,
          values);
      expectSameRead(file);
      RawGrid grid;
      std::vector<std::uint8_t> data;
      readLabels(file, 1000, grid, data);
      ASSERT_EQ(data.size(), values.size());
      for (std::size_t i = 0; i < values.size(); ++i)
        EXPECT_EQ(data[i], static_cast<std::uint8_t>(values[i])) << i;
    }
  }
}

TEST(ItkBridge, ScaledNiftiIsLeftToItkAndBadLabelsAreRefusedAlike) {
  TempDir dir("itk-bridge-scaled");
  NiftiSpec scaled;
  scaled.datatype = 4;
  scaled.bytes_per_voxel = 2;
  scaled.scl_slope = 2.0F;
  std::vector<double> halves = labelValues();
  for (double& v : halves)
    v = std::floor(v / 2.0);
  // ITK applies the slope: the values read are twice those stored, both ways.
  const fs::path file = writeNifti(dir / "scaled.nii.gz", scaled, halves);
  expectSameRead(file);
  RawGrid grid;
  std::vector<std::uint8_t> doubled;
  readLabels(file, 1000, grid, doubled);     // once refused as "truncated": ITK's floats
  ASSERT_EQ(doubled.size(), halves.size());  // are wider than the int16s the file stores
  for (std::size_t i = 0; i < halves.size(); ++i)
    EXPECT_EQ(doubled[i], static_cast<std::uint8_t>(2.0 * halves[i])) << i;

  NiftiSpec wide;
  wide.datatype = 4;
  wide.bytes_per_voxel = 2;
  std::vector<double> values = labelValues();
  values[9] = 300.0;
  const fs::path bad = writeNifti(dir / "wide.nii.gz", wide, values);
  for (LabelDecoding decoding : {LabelDecoding::Fastest, LabelDecoding::ItkOnly}) {
    RawGrid bad_grid;
    std::vector<std::uint8_t> data;
    testing::expectInputError([&] { readLabels(bad, 1000, bad_grid, data, decoding); },
                              {bad.string(), "label value 300 is not an integer in 0..255"});
  }
}

TEST(ItkBridge, TruncatedGzipNiftiIsRefusedOnTheDecodeOncePath) {
  TempDir dir("itk-bridge-truncated");
  NiftiSpec spec;
  spec.datatype = 4;
  spec.bytes_per_voxel = 2;
  const fs::path file = writeNifti(dir / "whole.nii.gz", spec, labelValues());
  std::string bytes = testing::readBytes(file);
  const fs::path cut = dir / "cut.nii.gz";
  testing::writeFile(cut, bytes.substr(0, bytes.size() - 12));
  RawGrid grid;
  std::vector<std::uint8_t> data;
  testing::expectInputError([&] { readLabels(cut, 1000, grid, data); },
                            {cut.string(), "truncated"});
}

// The one-piece decoder (libdeflate) takes a single gzip member; anything else goes
// to the streaming decoder, which must still read what ITK reads or name the damage:
// two members, zero padding after the member, and a length trailer that lies.
TEST(ItkBridge, GzipNiftiBeyondOneMemberIsReadOrRefusedAlike) {
  TempDir dir("itk-bridge-members");
  NiftiSpec spec;
  spec.datatype = 512;
  spec.bytes_per_voxel = 2;
  const fs::path whole = writeNifti(dir / "whole.nii.gz", spec, labelValues());
  const std::string one_member = testing::readBytes(whole);
  // The same image as two members: the header and the first voxels, then the rest.
  RawGrid grid;
  std::vector<std::uint8_t> expected;
  readLabels(whole, 1000, grid, expected, LabelDecoding::ItkOnly);
  std::string plain(static_cast<std::size_t>(352 + 2 * 60), '\0');
  {
    gzFile gz = gzopen(whole.c_str(), "rb");
    ASSERT_NE(gz, nullptr);
    ASSERT_EQ(gzread(gz, plain.data(), static_cast<unsigned>(plain.size())),
              static_cast<int>(plain.size()));
    gzclose(gz);
  }
  auto gzipOf = [&](const std::string& bytes, const fs::path& file) {
    gzFile gz = gzopen(file.c_str(), "wb");
    EXPECT_NE(gz, nullptr);
    EXPECT_EQ(gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size())),
              static_cast<int>(bytes.size()));
    gzclose(gz);
    return testing::readBytes(file);
  };
  const std::string first = gzipOf(plain.substr(0, 400), dir / "first.gz");
  const std::string second = gzipOf(plain.substr(400), dir / "second.gz");
  const fs::path two = dir / "two-members.nii.gz";
  testing::writeFile(two, first + second);
  const fs::path padded = dir / "padded.nii.gz";
  testing::writeFile(padded, one_member + std::string(8, '\0'));
  for (const fs::path& file : {two, padded}) {
    SCOPED_TRACE(file.filename().string());
    std::vector<std::uint8_t> data;
    readLabels(file, 1000, grid, data, LabelDecoding::Fastest);
    EXPECT_EQ(data, expected);
  }
  // The length trailer (the last 4 bytes) one larger: its CRC still holds, so only
  // a length check can catch it (ITK's header read or the decoder, whichever first).
  std::string lying = one_member;
  lying[lying.size() - 4] = static_cast<char>(lying[lying.size() - 4] + 1);
  const fs::path bad = dir / "lying-length.nii.gz";
  testing::writeFile(bad, lying);
  std::vector<std::uint8_t> data;
  testing::expectInputError([&] { readLabels(bad, 1000, grid, data); }, {bad.string(), "corrupt"});
}

// Real label maps (Med-RAD Patient 1, int16/uint8 NIfTI from another writer): the
// same voxels and grid either way. Skipped when the data are absent.
TEST(ItkBridge, MedRadLabelMapsDecodedOnceAreWhatItkReads) {
  const fs::path case_file = testing::medradCase(1);
  if (case_file.empty())
    GTEST_SKIP() << "Med-RAD data not found (set BULLSEYE_MEDRAD_DIR)";
  const fs::path dir = fs::path(std::getenv("BULLSEYE_MEDRAD_DIR")) / "Patient1";
  for (const char* name : {"bronchialTree.nii.gz", "nodule.nii.gz"}) {
    SCOPED_TRACE(name);
    RawGrid fast_grid, itk_grid;
    std::vector<std::uint8_t> fast, itk;
    readLabels(dir / name, 400'000'000, fast_grid, fast, LabelDecoding::Fastest);
    readLabels(dir / name, 400'000'000, itk_grid, itk, LabelDecoding::ItkOnly);
    EXPECT_TRUE(fast == itk);
    EXPECT_EQ(fast_grid.size, itk_grid.size);
    EXPECT_EQ(fast_grid.spacing, itk_grid.spacing);
    EXPECT_EQ(fast_grid.origin_lps, itk_grid.origin_lps);
    EXPECT_EQ(fast_grid.direction_lps, itk_grid.direction_lps);
  }
}

}  // namespace
}  // namespace bullseye::pipeline::itk_bridge
