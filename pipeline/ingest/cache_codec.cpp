#include "ingest/cache_codec.hpp"

#include <array>

#include "large_buffer.hpp"

namespace bullseye::pipeline {

void putRuns(ByteWriter& w, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> values;
  std::vector<std::uint32_t> runs;
  for (std::size_t i = 0; i < data.size();) {
    std::size_t j = i;
    while (j < data.size() && data[j] == data[i] && j - i < 0xffffffffU)
      ++j;
    values.push_back(data[i]);
    runs.push_back(static_cast<std::uint32_t>(j - i));
    i = j;
  }
  w.array(values);
  w.array(runs);
}

std::vector<std::uint8_t> getRuns(ByteReader& r, std::size_t expected) {
  const auto values = r.array<std::uint8_t>();
  const auto runs = r.array<std::uint32_t>();
  if (values.size() != runs.size())
    throw std::runtime_error("label runs do not pair up");
  std::vector<std::uint8_t> data;
  data.reserve(expected);
  adviseHugePages(data.data(), expected);
  prefaultInParallel(data.data(), expected);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (data.size() + runs[i] > expected)
      throw std::runtime_error("label runs overflow their grid");
    data.insert(data.end(), runs[i], values[i]);
  }
  if (data.size() != expected)
    throw std::runtime_error("label runs do not fill their grid");
  return data;
}

void putLabels(ByteWriter& w, const LabelVolume& volume) {
  w.grid(volume.grid);
  putRuns(w, volume.data);
}

LabelVolume getLabels(ByteReader& r) {
  LabelVolume volume;
  volume.grid = r.grid();
  volume.data = getRuns(r, volume.grid.voxelCount());
  return volume;
}

void putMesh(ByteWriter& w, const TriangleMesh& mesh) {
  std::vector<double> coordinates;
  coordinates.reserve(3 * mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices)
    coordinates.insert(coordinates.end(), {v.x(), v.y(), v.z()});
  w.array(coordinates);
  w.array(mesh.triangles);
}

TriangleMesh getMesh(ByteReader& r) {
  TriangleMesh mesh;
  const auto coordinates = r.array<double>();
  if (coordinates.size() % 3 != 0)
    throw std::runtime_error("mesh coordinates do not come in threes");
  mesh.vertices.reserve(coordinates.size() / 3);
  for (std::size_t i = 0; i < coordinates.size(); i += 3)
    mesh.vertices.emplace_back(coordinates[i], coordinates[i + 1], coordinates[i + 2]);
  mesh.triangles = r.array<std::array<int, 3>>();
  for (const auto& t : mesh.triangles) {
    for (int v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size())
        throw std::runtime_error("a mesh triangle names a vertex that is not there");
    }
  }
  return mesh;
}

}  // namespace bullseye::pipeline
