// The only translation unit that includes ITK, and it includes no Eigen header (see
// itk_bridge.hpp). Every ITK type stays in this file.
#include "itk_bridge.hpp"

#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileReader.h>

#include "compressed_stream.hpp"

#include <itkImageFileWriter.h>
#include <itkImageSeriesReader.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <itkNumericSeriesFileNames.h>
#include <itkVectorImage.h>
#include <cstring>
#include <fstream>

#include "errors.hpp"

namespace bullseye::pipeline::itk_bridge {

namespace fs = std::filesystem;

namespace {

constexpr unsigned int kDim = 3;

[[noreturn]] void fail(const fs::path& file, const std::string& problem) {
  throw InputError(file.string() + ": " + problem);
}

// ITK's descriptions run over several lines; the CLI prints one.
std::string oneLine(const std::string& text) {
  std::string s;
  for (char c : text)
    s += (c == '\n' || c == '\r') ? ' ' : c;
  while (!s.empty() && s.back() == ' ')
    s.pop_back();
  return s;
}

std::string lowerName(const fs::path& file) {
  std::string name = file.filename().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

enum class Format { Nifti, Nrrd, Meta, Unknown };

Format formatOf(const fs::path& file) {
  const std::string name = lowerName(file);
  if (endsWith(name, ".nii") || endsWith(name, ".nii.gz"))
    return Format::Nifti;
  if (endsWith(name, ".nrrd") || endsWith(name, ".nhdr"))
    return Format::Nrrd;
  if (endsWith(name, ".mha") || endsWith(name, ".mhd"))
    return Format::Meta;
  return Format::Unknown;
}

itk::ImageIOBase::Pointer makeIo(Format format) {
  switch (format) {
    case Format::Nifti:
      return itk::NiftiImageIO::New().GetPointer();
    case Format::Nrrd:
      return itk::NrrdImageIO::New().GetPointer();
    case Format::Meta:
      return itk::MetaImageIO::New().GetPointer();
    case Format::Unknown:
      break;
  }
  return nullptr;
}

const char* formatName(Format format) {
  switch (format) {
    case Format::Nifti:
      return "NIfTI";
    case Format::Nrrd:
      return "NRRD";
    case Format::Meta:
      return "MetaImage";
    case Format::Unknown:
      break;
  }
  return "image";
}

// vox_offset of a single-file NIfTI-1 or NIfTI-2 header: where the voxel data start.
std::uint64_t niftiDataOffset(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char header[540] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const auto size = static_cast<std::size_t>(in.gcount());
  const auto little32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(header[at]) |
           (static_cast<std::uint32_t>(header[at + 1]) << 8) |
           (static_cast<std::uint32_t>(header[at + 2]) << 16) |
           (static_cast<std::uint32_t>(header[at + 3]) << 24);
  };
  const auto swap32 = [](std::uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0xff00U) | ((v << 8) & 0xff0000U) | (v << 24);
  };
  if (size < 352)
    return 352;
  std::uint32_t sizeof_hdr = little32(0);
  const bool swapped = sizeof_hdr != 348 && sizeof_hdr != 540;
  if (swapped)
    sizeof_hdr = swap32(sizeof_hdr);
  if (sizeof_hdr == 348) {  // NIfTI-1: float vox_offset at byte 108
    std::uint32_t bits = little32(108);
    if (swapped)
      bits = swap32(bits);
    float offset = 0.0F;
    std::memcpy(&offset, &bits, sizeof offset);
    return offset >= 352.0F && offset < 1e12F ? static_cast<std::uint64_t>(offset) : 352;
  }
  if (sizeof_hdr == 540 && size >= 176) {  // NIfTI-2: int64 vox_offset at byte 168
    std::uint64_t offset = 0;
    for (int b = 7; b >= 0; --b)
      offset = (offset << 8) | header[168 + (swapped ? 7 - b : b)];
    return offset >= 544 ? offset : 544;
  }
  return 352;
}

// The IO of a file to read, with its header read and checked.
itk::ImageIOBase::Pointer openChecked(const fs::path& file, bool allow_components,
                                      std::size_t max_voxels) {
  std::error_code ec;
  if (!fs::exists(file, ec))
    fail(file, "file not found");
  if (fs::is_directory(file, ec))
    fail(file, "is a folder, not an image file");
  Format format = formatOf(file);
  itk::ImageIOBase::Pointer io = makeIo(format);
  if (!io) {
    for (Format f : {Format::Nifti, Format::Nrrd, Format::Meta}) {
      auto candidate = makeIo(f);
      if (candidate->CanReadFile(file.c_str())) {
        io = candidate;
        format = f;
        break;
      }
    }
    if (!io)
      fail(file, "unknown image format (use .nii, .nii.gz, .nrrd, .nhdr, .mha or .mhd)");
  }
  if (!io->CanReadFile(file.c_str())) {
    fail(file,
         std::string("not a readable ") + formatName(format) + " file (corrupt or truncated?)");
  }
  // ITK decodes a damaged gzip stream as far as it goes without a word.
  verifyCompressedImage(file);
  io->SetFileName(file.string());
  try {
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    fail(file, std::string("cannot read the ") + formatName(format) +
                   " header: " + oneLine(e.GetDescription()));
  }
  // An uncompressed single-file image must hold the bytes its header promises.
  if (format == Format::Nifti && !startsWithGzip(file)) {
    const std::uint64_t expected = niftiDataOffset(file) + io->GetImageSizeInBytes();
    const std::uint64_t actual = fs::file_size(file, ec);
    if (!ec && actual < expected) {
      fail(file, "is truncated: " + std::to_string(actual) + " bytes, but its header promises " +
                     std::to_string(expected) + " (voxel data from byte " +
                     std::to_string(niftiDataOffset(file)) + ")");
    }
  }
  const unsigned int dims = io->GetNumberOfDimensions();
  // Trailing axes of size one (a "4D" file holding one volume) are harmless.
  unsigned int effective = dims;
  while (effective > kDim && io->GetDimensions(effective - 1) == 1)
    --effective;
  if (effective != kDim) {
    std::ostringstream s;
    s << "is a " << dims << "D image (";
    for (unsigned int d = 0; d < dims; ++d)
      s << (d ? "x" : "") << io->GetDimensions(d);
    s << " voxels); a 3D image is needed";
    fail(file, s.str());
  }
  if (!allow_components && io->GetNumberOfComponents() != 1) {
    fail(file, "has " + std::to_string(io->GetNumberOfComponents()) +
                   " components per voxel; a scalar image is needed");
  }
  std::size_t voxels = 1;
  for (unsigned int d = 0; d < kDim; ++d) {
    const double sp = io->GetSpacing(d);
    if (!std::isfinite(sp) || sp <= 0.0) {
      std::ostringstream s;
      s << "voxel spacing along axis " << d << " is " << sp << " mm; it must be positive";
      fail(file, s.str());
    }
    voxels *= io->GetDimensions(d);
  }
  if (voxels > max_voxels) {
    fail(file, "has " + std::to_string(voxels) + " voxels, above the limit of " +
                   std::to_string(max_voxels) + " (limits.max_voxels)");
  }
  return io;
}

template <typename ImageT>
RawGrid gridOf(const ImageT* image) {
  RawGrid g;
  const auto size = image->GetLargestPossibleRegion().GetSize();
  for (unsigned int r = 0; r < kDim; ++r) {
    g.size[r] = static_cast<int>(size[r]);
    g.spacing[r] = image->GetSpacing()[r];
    g.origin_lps[r] = image->GetOrigin()[r];
    for (unsigned int c = 0; c < kDim; ++c)
      g.direction_lps[3 * r + c] = image->GetDirection()[r][c];
  }
  return g;
}

template <typename ImageT>
typename ImageT::Pointer makeImage(const RawGrid& g) {
  auto image = ImageT::New();
  typename ImageT::SizeType size;
  typename ImageT::SpacingType spacing;
  typename ImageT::PointType origin;
  typename ImageT::DirectionType direction;
  for (unsigned int r = 0; r < kDim; ++r) {
    size[r] = static_cast<itk::SizeValueType>(g.size[r]);
    spacing[r] = g.spacing[r];
    origin[r] = g.origin_lps[r];
    for (unsigned int c = 0; c < kDim; ++c)
      direction[r][c] = g.direction_lps[3 * r + c];
  }
  typename ImageT::RegionType region;
  region.SetSize(size);
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  return image;
}

template <typename T>
void readAs(const fs::path& file, const itk::ImageIOBase::Pointer& io, RawGrid& grid,
            std::vector<T>& data) {
  using ImageT = itk::Image<T, kDim>;
  auto reader = itk::ImageFileReader<ImageT>::New();
  reader->SetImageIO(io);
  reader->SetFileName(file.string());
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(file,
         "cannot read the voxel data (corrupt or truncated?): " + oneLine(e.GetDescription()));
  }
  const ImageT* image = reader->GetOutput();
  grid = gridOf(image);
  data.assign(image->GetBufferPointer(), image->GetBufferPointer() + grid.voxelCount());
}

// Reads in the stored pixel type (no conversion buffer) and narrows to 0..255.
template <typename T>
void readLabelsAs(const fs::path& file, const itk::ImageIOBase::Pointer& io, RawGrid& grid,
                  std::vector<std::uint8_t>& data) {
  using ImageT = itk::Image<T, kDim>;
  auto reader = itk::ImageFileReader<ImageT>::New();
  reader->SetImageIO(io);
  reader->SetFileName(file.string());
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(file,
         "cannot read the voxel data (corrupt or truncated?): " + oneLine(e.GetDescription()));
  }
  const ImageT* image = reader->GetOutput();
  grid = gridOf(image);
  const std::size_t n = grid.voxelCount();
  const T* in = image->GetBufferPointer();
  data.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const T v = in[i];
    if (!(v >= T(0) && v <= T(255)) || v != static_cast<T>(static_cast<int>(v))) {
      std::ostringstream s;
      s << "label value " << +v << " is not an integer in 0..255";
      fail(file, s.str());
    }
    data[i] = static_cast<std::uint8_t>(v);
  }
}

// Written beside the destination and renamed, so no reader sees half a file.
// Detached-header formats (.nhdr, .mhd) are written in place: their header names
// the data file.
fs::path partialName(const fs::path& file) {
  const std::string name = file.filename().string();
  const std::string lower = lowerName(file);
  for (const char* e : {".nii.gz", ".nii", ".nrrd", ".mha"}) {
    if (endsWith(lower, e)) {
      const std::size_t n = std::strlen(e);
      return file.parent_path() / ("." + name.substr(0, name.size() - n) + ".partial-" +
                                   std::to_string(::getpid()) + name.substr(name.size() - n));
    }
  }
  return file;
}

template <typename T>
void writeAs(const RawGrid& grid, const std::vector<T>& data, const fs::path& file) {
  using ImageT = itk::Image<T, kDim>;
  const Format format = formatOf(file);
  if (format == Format::Unknown) {
    fail(file, "unknown output image format (use .nii, .nii.gz, .nrrd, .nhdr, .mha or .mhd)");
  }
  auto image = makeImage<ImageT>(grid);
  std::copy(data.begin(), data.end(), image->GetBufferPointer());
  if (file.has_parent_path())
    fs::create_directories(file.parent_path());
  const fs::path partial = partialName(file);
  auto writer = itk::ImageFileWriter<ImageT>::New();
  writer->SetImageIO(makeIo(format));
  writer->SetFileName(partial.string());
  writer->SetInput(image);
  writer->SetUseCompression(true);
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    std::error_code ec;
    if (partial != file)
      fs::remove(partial, ec);
    fail(file, "cannot write: " + oneLine(e.GetDescription()));
  }
  if (partial != file)
    fs::rename(partial, file);
}

std::vector<std::string> scanSeries(const fs::path& folder,
                                    itk::GDCMSeriesFileNames::Pointer& names) {
  std::error_code ec;
  if (!fs::exists(folder, ec))
    fail(folder, "folder not found");
  if (!fs::is_directory(folder, ec))
    fail(folder, "not a folder");
  names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(false);
  names->SetGlobalWarningDisplay(false);
  try {
    names->SetDirectory(folder.string());
    const auto& uids = names->GetSeriesUIDs();
    std::vector<std::string> out(uids.begin(), uids.end());
    std::sort(out.begin(), out.end());
    return out;
  } catch (const itk::ExceptionObject& e) {
    fail(folder, "cannot scan the DICOM folder: " + oneLine(e.GetDescription()));
  }
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items)
    s += (s.empty() ? "" : ", ") + i;
  return s;
}

}  // namespace

void readLabels(const fs::path& file, std::size_t max_voxels, RawGrid& grid,
                std::vector<std::uint8_t>& data) {
  const auto io = openChecked(file, false, max_voxels);
  switch (io->GetComponentType()) {
    case itk::IOComponentEnum::UCHAR:
      readAs(file, io, grid, data);
      return;
    case itk::IOComponentEnum::CHAR:
      readLabelsAs<signed char>(file, io, grid, data);
      return;
    case itk::IOComponentEnum::SHORT:
      readLabelsAs<std::int16_t>(file, io, grid, data);
      return;
    case itk::IOComponentEnum::USHORT:
      readLabelsAs<std::uint16_t>(file, io, grid, data);
      return;
    case itk::IOComponentEnum::FLOAT:
      readLabelsAs<float>(file, io, grid, data);
      return;
    case itk::IOComponentEnum::DOUBLE:
      readLabelsAs<double>(file, io, grid, data);
      return;
    default:
      readLabelsAs<std::int64_t>(file, io, grid, data);
      return;
  }
}

void readScalars(const fs::path& file, std::size_t max_voxels, RawGrid& grid,
                 std::vector<float>& data) {
  const auto io = openChecked(file, false, max_voxels);
  readAs(file, io, grid, data);
}

RawGrid readGrid(const fs::path& file) {
  const auto io = openChecked(file, true, static_cast<std::size_t>(-1));
  RawGrid g;
  for (unsigned int c = 0; c < kDim; ++c) {
    g.size[c] = static_cast<int>(io->GetDimensions(c));
    g.spacing[c] = io->GetSpacing(c);
    g.origin_lps[c] = io->GetOrigin(c);
    const auto column = io->GetDirection(c);
    for (unsigned int r = 0; r < kDim; ++r)
      g.direction_lps[3 * r + c] = column[r];
  }
  return g;
}

void readLayers(const fs::path& file, std::size_t max_voxels, RawGrid& grid,
                std::vector<std::int32_t>& data, unsigned& components) {
  const auto io = openChecked(file, true, max_voxels);
  components = io->GetNumberOfComponents();
  if (components <= 1) {
    components = 1;
    readAs(file, io, grid, data);
    return;
  }
  using ImageT = itk::VectorImage<std::int32_t, kDim>;
  auto reader = itk::ImageFileReader<ImageT>::New();
  reader->SetImageIO(io);
  reader->SetFileName(file.string());
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(file, "cannot read the voxel data: " + oneLine(e.GetDescription()));
  }
  const ImageT* image = reader->GetOutput();
  grid = gridOf(image);
  const std::size_t n = grid.voxelCount() * components;
  data.assign(image->GetBufferPointer(), image->GetBufferPointer() + n);
}

std::vector<std::string> dicomSeriesUids(const fs::path& folder) {
  itk::GDCMSeriesFileNames::Pointer names;
  return scanSeries(folder, names);
}

void readDicom(const fs::path& folder, const std::string& series_uid, std::size_t max_voxels,
               RawGrid& grid, std::vector<float>& data) {
  itk::GDCMSeriesFileNames::Pointer names;
  const std::vector<std::string> uids = scanSeries(folder, names);
  if (uids.empty())
    fail(folder, "no DICOM series found in the folder");
  std::string uid = series_uid;
  if (uid.empty()) {
    if (uids.size() > 1) {
      fail(folder, "holds " + std::to_string(uids.size()) +
                       " DICOM series; choose one with ct_series_uid: " + joined(uids));
    }
    uid = uids.front();
  } else if (std::find(uids.begin(), uids.end(), uid) == uids.end()) {
    fail(folder, "no DICOM series with UID " + uid + " (found: " + joined(uids) + ")");
  }
  // Ordered by image position along the slice normal.
  const std::vector<std::string> files = names->GetFileNames(uid);
  if (files.size() < 2) {
    fail(folder, "DICOM series " + uid + " has " + std::to_string(files.size()) +
                     " slice(s); a 3D series needs at least 2");
  }
  auto io = itk::GDCMImageIO::New();
  try {
    io->SetFileName(files.front());
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    fail(files.front(), "cannot read the DICOM header: " + oneLine(e.GetDescription()));
  }
  const std::size_t voxels =
      static_cast<std::size_t>(io->GetDimensions(0)) * io->GetDimensions(1) * files.size();
  if (voxels > max_voxels) {
    fail(folder, "DICOM series has " + std::to_string(voxels) + " voxels, above the limit of " +
                     std::to_string(max_voxels) + " (limits.max_voxels)");
  }
  using ImageT = itk::Image<float, kDim>;
  auto reader = itk::ImageSeriesReader<ImageT>::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(folder, "cannot read DICOM series " + uid + ": " + oneLine(e.GetDescription()));
  }
  const ImageT* image = reader->GetOutput();
  grid = gridOf(image);
  for (unsigned int d = 0; d < kDim; ++d) {
    if (!(grid.spacing[d] > 0.0) || !std::isfinite(grid.spacing[d])) {
      fail(folder, "DICOM series " + uid + " has a non-positive spacing along axis " +
                       std::to_string(d) + " (duplicate slice positions?)");
    }
  }
  data.assign(image->GetBufferPointer(), image->GetBufferPointer() + grid.voxelCount());
}

void writeLabels(const RawGrid& grid, const std::vector<std::uint8_t>& data, const fs::path& file) {
  writeAs(grid, data, file);
}
void writeInt16(const RawGrid& grid, const std::vector<std::int16_t>& data, const fs::path& file) {
  writeAs(grid, data, file);
}
void writeFloat(const RawGrid& grid, const std::vector<float>& data, const fs::path& file) {
  writeAs(grid, data, file);
}

void writeDicom(const RawGrid& grid, const std::vector<std::int16_t>& data, const fs::path& folder,
                const std::map<std::string, std::string>& tags) {
  using ImageT = itk::Image<std::int16_t, kDim>;
  using SliceT = itk::Image<std::int16_t, 2>;
  auto image = makeImage<ImageT>(grid);
  std::copy(data.begin(), data.end(), image->GetBufferPointer());
  fs::create_directories(folder);
  // One IO for all slices: it generates the study, series and frame-of-reference
  // UIDs once and a new SOP instance UID per slice. The series writer passes each
  // slice's 3D origin and the direction to it.
  auto io = itk::GDCMImageIO::New();
  itk::MetaDataDictionary& dict = io->GetMetaDataDictionary();
  for (const auto& [tag, value] : tags)
    itk::EncapsulateMetaData<std::string>(dict, tag, value);

  auto names = itk::NumericSeriesFileNames::New();
  names->SetStartIndex(1);
  names->SetEndIndex(static_cast<itk::SizeValueType>(grid.size[2]));
  names->SetIncrementIndex(1);
  names->SetSeriesFormat((folder / "IM%04d.dcm").string());

  auto writer = itk::ImageSeriesWriter<ImageT, SliceT>::New();
  writer->SetInput(image);
  writer->SetImageIO(io);
  writer->SetFileNames(names->GetFileNames());
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(folder, "cannot write the DICOM series: " + oneLine(e.GetDescription()));
  }
}

}  // namespace bullseye::pipeline::itk_bridge
