#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "env/voxel_grid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace bullseye::pipeline {

// The byte layout of environment cache entries (environment_cache.hpp): native byte
// order (an entry's header records it), sizes before arrays, label maps run-length
// coded. Readers check every bound and throw std::runtime_error on damage.

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&value);
    bytes_.append(p, sizeof(T));
  }
  void text(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes_ += s;
  }
  template <typename T>
  void array(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    if (!values.empty())  // an empty vector's data() may be null
      bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  void grid(const GridGeometry& g) {
    for (int a = 0; a < 3; ++a)
      put<std::int32_t>(g.size[a]);
    for (int a = 0; a < 3; ++a)
      put(g.spacing[a]);
    for (int a = 0; a < 3; ++a)
      put(g.origin[a]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        put(g.direction(r, c));
  }
  void vector3(const Eigen::Vector3d& v) {
    for (int a = 0; a < 3; ++a)
      put(v[a]);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

// Every read is bounds-checked: a damaged payload throws, it never reads past its end.
class ByteReader {
 public:
  ByteReader(const char* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_ + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::string text() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(data_ + at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  template <typename T>
  std::vector<T> array() {
    const auto n = get<std::uint64_t>();
    if (n > (size_ - at_) / sizeof(T))
      throw std::runtime_error("an array runs past the end of the entry");
    std::vector<T> values(static_cast<std::size_t>(n));
    if (!values.empty())  // memcpy to an empty vector's data(), maybe null, is undefined
      std::memcpy(values.data(), data_ + at_, values.size() * sizeof(T));
    at_ += values.size() * sizeof(T);
    return values;
  }
  GridGeometry grid() {
    GridGeometry g;
    for (int a = 0; a < 3; ++a)
      g.size[a] = get<std::int32_t>();
    for (int a = 0; a < 3; ++a)
      g.spacing[a] = get<double>();
    for (int a = 0; a < 3; ++a)
      g.origin[a] = get<double>();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        g.direction(r, c) = get<double>();
    g.validate();
    return g;
  }
  Eigen::Vector3d vector3() {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a)
      v[a] = get<double>();
    return v;
  }
  bool atEnd() const { return at_ == size_; }

 private:
  void need(std::uint64_t n) const {
    if (n > size_ - at_)
      throw std::runtime_error("the entry ends early");
  }
  const char* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// A label map as (value, run) pairs: a lung mask shrinks a thousandfold.
void putRuns(ByteWriter& w, const std::vector<std::uint8_t>& data);
std::vector<std::uint8_t> getRuns(ByteReader& r, std::size_t expected);

// A label volume: its grid, then its runs.
void putLabels(ByteWriter& w, const LabelVolume& volume);
LabelVolume getLabels(ByteReader& r);

// A triangle mesh: coordinates, then vertex indices (each checked on reading).
void putMesh(ByteWriter& w, const TriangleMesh& mesh);
TriangleMesh getMesh(ByteReader& r);

}  // namespace bullseye::pipeline
