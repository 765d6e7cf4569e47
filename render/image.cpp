#include "image.hpp"

#include "errors.hpp"
#include "file_output.hpp"

#include <cstring>

#include <vtkErrorCode.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include "offscreen_context.hpp"

namespace bullseye::render {

void writePng(const RgbImage& image, const std::filesystem::path& file) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width * image.height * 3)) {
    throw RenderError("cannot write " + file.string() + ": image buffer has the wrong size");
  }
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* out = static_cast<std::uint8_t*>(data->GetScalarPointer());
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  // VTK images run bottom-up.
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(out + static_cast<std::size_t>(image.height - 1 - y) * row,
                image.pixels.data() + static_cast<std::size_t>(y) * row, row);
  }
  // Encoded in memory and written by bullseye: a failed write (a full disk) is then
  // one OutputError, where VTK and libpng would print their own lines about it.
  vtkNew<vtkPNGWriter> writer;
  writer->WriteToMemoryOn();
  writer->SetInputData(data);
  writer->Write();
  vtkUnsignedCharArray* encoded = writer->GetResult();
  if (writer->GetErrorCode() != 0 || encoded == nullptr || encoded->GetNumberOfTuples() == 0) {
    throw RenderError("cannot encode " + file.string() + " as PNG (" +
                      vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()) + ")");
  }
  writeFileAtomically(file, encoded->GetPointer(0),
                      static_cast<std::size_t>(encoded->GetNumberOfTuples()));
}

RgbImage readPng(const std::filesystem::path& file) {
  vtkNew<vtkPNGReader> reader;
  if (!std::filesystem::exists(file) || reader->CanReadFile(file.string().c_str()) == 0) {
    throw RenderError("cannot read " + file.string() + ": not a PNG file");
  }
  reader->SetFileName(file.string().c_str());
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  int dims[3];
  data->GetDimensions(dims);
  const int components = data->GetNumberOfScalarComponents();
  if (data->GetScalarType() != VTK_UNSIGNED_CHAR || components < 3) {
    throw RenderError("cannot read " + file.string() + ": expected an 8-bit RGB(A) PNG");
  }
  RgbImage image;
  image.width = dims[0];
  image.height = dims[1];
  image.pixels.resize(static_cast<std::size_t>(dims[0] * dims[1] * 3));
  const auto* in = static_cast<const std::uint8_t*>(data->GetScalarPointer());
  for (int y = 0; y < dims[1]; ++y) {
    for (int x = 0; x < dims[0]; ++x) {
      const std::size_t src =
          (static_cast<std::size_t>(dims[1] - 1 - y) * static_cast<std::size_t>(dims[0]) +
           static_cast<std::size_t>(x)) *
          static_cast<std::size_t>(components);
      const std::size_t dst = (static_cast<std::size_t>(y) * static_cast<std::size_t>(dims[0]) +
                               static_cast<std::size_t>(x)) *
                              3;
      image.pixels[dst] = in[src];
      image.pixels[dst + 1] = in[src + 1];
      image.pixels[dst + 2] = in[src + 2];
    }
  }
  return image;
}

}  // namespace bullseye::render
