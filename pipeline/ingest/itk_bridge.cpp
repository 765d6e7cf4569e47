// The only translation unit that includes ITK, and it includes no Eigen header (see
// itk_bridge.hpp). Every ITK type stays in this file.
#include "ingest/itk_bridge.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>

#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesReader.h>
#include <itkImageSeriesWriter.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <itkNumericSeriesFileNames.h>
#include <itkVectorImage.h>

#include "errors.hpp"
#include "ingest/compressed_stream.hpp"
#include "ingest/image_completeness.hpp"
#include "large_buffer.hpp"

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

// The reason for a failed write: the system's, when the last call left one that
// explains it (ITK's own text does not say "disk full"), else what ITK said.
std::string writeFailure(const std::string& itk_said) {
  const int error = errno;
  if (error == ENOSPC || error == EDQUOT || error == EROFS || error == EACCES || error == EIO)
    return std::strerror(error);
  return itk_said;
}

// Holds back what the image libraries print on stderr while a file is written
// (niftilib's "** ERROR: NWAD: wrote only ..."): it is dropped, and a failure is
// reported once, as an exception. The pipe does not block: a write never waits on it.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    if (::pipe2(pipe_, O_NONBLOCK | O_CLOEXEC) != 0)
      return;
    saved_ = ::dup(STDERR_FILENO);
    if (saved_ < 0 || ::dup2(pipe_[1], STDERR_FILENO) < 0) {
      restore();
      return;
    }
  }
  ~StderrCapture() { restore(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;

 private:
  void restore() {
    const int error = errno;
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
      saved_ = -1;
    }
    for (int& fd : pipe_) {
      if (fd >= 0)
        ::close(fd);
      fd = -1;
    }
    errno = error;
  }
  int pipe_[2] = {-1, -1};
  int saved_ = -1;
};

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

// The IO of a file to read, with its header read and checked.
// The voxel bytes the file holds. A NIfTI file that ITK rescales reads as floats,
// more bytes than it stores: its own header says how many it stores.
std::uint64_t storedVoxelBytes(const fs::path& file, Format format, itk::ImageIOBase& io) {
  if (format == Format::Nifti) {
    const std::optional<NiftiHeaderFacts> facts = niftiHeaderFacts(file);
    if (facts && facts->stored_bytes > 0)
      return facts->stored_bytes;
  }
  return io.GetImageSizeInBytes();
}

// verify_data = false: the caller decodes and checks the data itself.
itk::ImageIOBase::Pointer openChecked(const fs::path& file, bool allow_components,
                                      std::size_t max_voxels, bool verify_data = true) {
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
  io->SetFileName(file.string());
  requireImageDataFile(file);  // before ITK, whose message for it runs to many lines
  try {
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    fail(file, std::string("cannot read the ") + formatName(format) +
                   " header: " + oneLine(e.GetDescription()));
  }
  // ITK decodes a damaged gzip stream as far as it goes, and reads a file cut short,
  // without a word: the data must be whole and as long as the header promises.
  if (verify_data)
    verifyImageData(file, storedVoxelBytes(file, format, *io));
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

// The voxel data in the stored pixel type T (no conversion buffer).
template <typename T>
typename itk::Image<T, kDim>::Pointer readImage(const fs::path& file,
                                                const itk::ImageIOBase::Pointer& io) {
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
  return reader->GetOutput();
}

template <typename T>
void readAs(const fs::path& file, const itk::ImageIOBase::Pointer& io, RawGrid& grid,
            std::vector<T>& data) {
  const auto image = readImage<T>(file, io);
  grid = gridOf(image.GetPointer());
  data.assign(image->GetBufferPointer(), image->GetBufferPointer() + grid.voxelCount());
}

// Label values value(0) .. value(n - 1) narrowed to 0..255; anything else (negative,
// fractional, larger) is refused naming the file. Every label reading path uses it.
template <typename T, typename Value>
void narrowLabels(const fs::path& file, std::size_t n, const Value& value,
                  std::vector<std::uint8_t>& data) {
  data = largeVector<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const T v = value(i);
    if (!(v >= T(0) && v <= T(255)) || v != static_cast<T>(static_cast<int>(v))) {
      std::ostringstream s;
      s << "label value " << +v << " is not an integer in 0..255";
      fail(file, s.str());
    }
    data[i] = static_cast<std::uint8_t>(v);
  }
}

// Reads in the stored pixel type and narrows to 0..255.
template <typename T>
void readLabelsAs(const fs::path& file, const itk::ImageIOBase::Pointer& io, RawGrid& grid,
                  std::vector<std::uint8_t>& data) {
  const auto image = readImage<T>(file, io);
  grid = gridOf(image.GetPointer());
  const T* in = image->GetBufferPointer();
  narrowLabels<T>(
      file, grid.voxelCount(), [in](std::size_t i) { return in[i]; }, data);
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
  std::string failure;
  {
    const StderrCapture quiet;  // niftilib prints its own line about a failed write
    try {
      writer->Update();
      // niftilib does not always report a short write: read the file's data back.
      verifyImageData(partial, image->GetPixelContainer()->Size() * sizeof(T));
    } catch (const itk::ExceptionObject& e) {
      failure = writeFailure(oneLine(e.GetDescription()));
    } catch (const InputError& e) {
      failure = writeFailure(e.what());
    }
  }
  if (!failure.empty()) {
    std::error_code ec;
    fs::remove(partial, ec);
    // Not the input's fault (a full disk, a folder gone): exit 1, not 2.
    throw OutputError("cannot write " + file.string() + ": " + failure);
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

// Reads the numbers of a DICOM multi-valued string ("a\\b\\c").
bool dicomNumbers(const itk::MetaDataDictionary& dictionary, const std::string& tag,
                  std::size_t count, double* out) {
  std::string value;
  if (!itk::ExposeMetaData<std::string>(dictionary, tag, value))
    return false;
  std::replace(value.begin(), value.end(), '\\', ' ');
  std::istringstream in(value);
  for (std::size_t i = 0; i < count; ++i) {
    if (!(in >> out[i]) || !std::isfinite(out[i]))
      return false;
  }
  return true;
}

// A series read as one volume must have its slices evenly spaced along the slice
// normal: ITK takes the spacing from the first two and reads past a missing or
// duplicated slice with no more than a warning, which would misplace every slice
// after it.
void requireEvenSlices(const fs::path& folder, const std::string& uid,
                       const std::vector<std::string>& files,
                       const std::vector<itk::MetaDataDictionary*>& dictionaries) {
  if (dictionaries.size() != files.size() || files.size() < 3)
    return;
  double orientation[6];
  if (!dicomNumbers(*dictionaries.front(), "0020|0037", 6, orientation))
    return;  // no ImageOrientationPatient: ITK's own geometry stands
  // The slice normal: row x column (no Eigen in this file).
  const double* row = orientation;
  const double* column = orientation + 3;
  double normal[3] = {row[1] * column[2] - row[2] * column[1],
                      row[2] * column[0] - row[0] * column[2],
                      row[0] * column[1] - row[1] * column[0]};
  const double length =
      std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
  if (!(length > 0.5))
    return;  // a degenerate orientation is left to ITK
  std::vector<double> along;
  for (const auto* dictionary : dictionaries) {
    double position[3];
    if (!dicomNumbers(*dictionary, "0020|0032", 3, position))
      return;  // no ImagePositionPatient on some slice: nothing to compare
    along.push_back((normal[0] * position[0] + normal[1] * position[1] + normal[2] * position[2]) /
                    length);
  }
  const auto name = [&](std::size_t i) { return fs::path(files[i]).filename().string(); };
  // Duplicates first, in position order: a sorter may give up on them and leave the
  // files in name order.
  std::vector<std::size_t> order(along.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return along[a] < along[b] || (along[a] == along[b] && a < b);
  });
  std::vector<double> sorted_gaps;
  for (std::size_t i = 1; i < order.size(); ++i)
    sorted_gaps.push_back(along[order[i]] - along[order[i - 1]]);
  std::vector<double> middle = sorted_gaps;
  std::nth_element(middle.begin(), middle.begin() + middle.size() / 2, middle.end());
  const double spacing = middle[middle.size() / 2];
  const double tolerance = std::max(0.005, 0.01 * spacing);
  for (std::size_t i = 0; i < sorted_gaps.size(); ++i) {
    if (sorted_gaps[i] <= tolerance) {
      fail(folder, "DICOM series " + uid + ": " + name(order[i]) + " and " + name(order[i + 1]) +
                       " lie at the same position: a duplicated slice");
    }
  }
  for (std::size_t i = 2; i < along.size(); ++i) {
    if ((along[i] - along[i - 1]) * (along[1] - along[0]) <= 0.0) {
      fail(folder, "DICOM series " + uid + ": " + name(i) +
                       " is out of position order (the slices could not be sorted)");
    }
  }
  for (std::size_t i = 1; i < along.size(); ++i) {
    const double gap = std::abs(along[i] - along[i - 1]);
    if (std::abs(gap - spacing) > tolerance) {
      std::ostringstream problem;
      problem << "DICOM series " << uid << ": slices " << i << " and " << i + 1 << " of "
              << files.size() << " (" << name(i - 1) << ", " << name(i) << ") are " << gap
              << " mm apart where the others are " << spacing
              << " mm: " << (gap > spacing ? "a missing slice" : "uneven slice spacing");
      fail(folder, problem.str());
    }
  }
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items)
    s += (s.empty() ? "" : ", ") + i;
  return s;
}

// Whether `file` is a gzip NIfTI file whose stored values are the labels (no
// scaling), so that decodeNiftiLabels may read it.
bool decodableNiftiLabels(const fs::path& file) {
  if (formatOf(file) != Format::Nifti || !startsWithGzip(file))
    return false;
  const std::optional<NiftiHeaderFacts> facts = niftiHeaderFacts(file);
  return facts && (facts->scl_slope == 0.0 || (facts->scl_slope == 1.0 && facts->scl_inter == 0.0));
}

template <typename T>
T storedValue(const unsigned char* bytes, bool swap) {
  unsigned char v[sizeof(T)];
  for (std::size_t b = 0; b < sizeof(T); ++b)
    v[b] = bytes[swap ? sizeof(T) - 1 - b : b];
  T out;
  std::memcpy(&out, v, sizeof(T));
  return out;
}

// The same narrowing and refusal as readLabelsAs, from the stored bytes.
template <typename T>
void narrowStoredLabels(const fs::path& file, const unsigned char* stored, std::size_t bytes,
                        bool swap, std::vector<std::uint8_t>& data) {
  narrowLabels<T>(
      file, bytes / sizeof(T),
      [stored, swap](std::size_t i) { return storedValue<T>(stored + i * sizeof(T), swap); }, data);
}

// One decode of a gzip NIfTI label map that checks the whole stream (as
// verifyImageData) and keeps the voxels; the grid is ITK's reading of the header.
void decodeNiftiLabels(const fs::path& file, const itk::ImageIOBase::Pointer& io, RawGrid& grid,
                       std::vector<std::uint8_t>& data) {
  const ImageDataLayout layout = imageDataLayout(file);
  const std::uint64_t bytes = io->GetImageSizeInBytes();
  const bool swap = niftiHeaderFacts(file)->big_endian;
  // The whole stream, header included: decoded in one piece (compressed_stream.hpp).
  std::vector<unsigned char> stream =
      largeVector<unsigned char>(static_cast<std::size_t>(layout.skip + bytes));
  const std::uint64_t decoded = decodeGzipData(file, 0, 0, stream.size(), stream.data());
  if (decoded < layout.skip + bytes) {
    fail(file, "is truncated: its compressed data decode to " + std::to_string(decoded) +
                   " bytes, but its header promises " + std::to_string(layout.skip + bytes));
  }
  for (unsigned int r = 0; r < kDim; ++r) {
    grid.size[r] = static_cast<int>(io->GetDimensions(r));
    grid.spacing[r] = io->GetSpacing(r);
    grid.origin_lps[r] = io->GetOrigin(r);
    for (unsigned int c = 0; c < kDim; ++c)
      grid.direction_lps[3 * r + c] = io->GetDirection(c)[r];
  }
  if (io->GetComponentType() == itk::IOComponentEnum::UCHAR) {
    stream.erase(stream.begin(), stream.begin() + static_cast<std::ptrdiff_t>(layout.skip));
    data = std::move(stream);
    return;
  }
  const unsigned char* stored = stream.data() + layout.skip;
  switch (io->GetComponentType()) {
    case itk::IOComponentEnum::CHAR:
      return narrowStoredLabels<signed char>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::SHORT:
      return narrowStoredLabels<std::int16_t>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::USHORT:
      return narrowStoredLabels<std::uint16_t>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::INT:
      return narrowStoredLabels<std::int32_t>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::UINT:
      return narrowStoredLabels<std::uint32_t>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::LONG:
    case itk::IOComponentEnum::LONGLONG:
      return narrowStoredLabels<std::int64_t>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::ULONG:
    case itk::IOComponentEnum::ULONGLONG:
      return narrowStoredLabels<std::uint64_t>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::FLOAT:
      return narrowStoredLabels<float>(file, stored, bytes, swap, data);
    case itk::IOComponentEnum::DOUBLE:
      return narrowStoredLabels<double>(file, stored, bytes, swap, data);
    default:
      fail(file, "unsupported voxel type for a label map");
  }
}

}  // namespace

void readLabels(const fs::path& file, std::size_t max_voxels, RawGrid& grid,
                std::vector<std::uint8_t>& data, LabelDecoding decoding) {
  if (decoding == LabelDecoding::Fastest && decodableNiftiLabels(file)) {
    const auto io = openChecked(file, false, max_voxels, false);
    decodeNiftiLabels(file, io, grid, data);
    return;
  }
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
  requireEvenSlices(folder, uid, files, *reader->GetMetaDataDictionaryArray());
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
  std::string failure;
  {
    const StderrCapture quiet;
    try {
      writer->Update();
    } catch (const itk::ExceptionObject& e) {
      failure = writeFailure(oneLine(e.GetDescription()));
    }
  }
  if (!failure.empty())
    throw OutputError("cannot write the DICOM series " + folder.string() + ": " + failure);
}

}  // namespace bullseye::pipeline::itk_bridge
