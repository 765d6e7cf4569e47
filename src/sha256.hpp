#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace bullseye {

// SHA-256 (FIPS 180-4), streaming: the content key of cached environments, where two
// different inputs must never share a key. Not for secrets (no constant-time claim).
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  void update(const std::string& text) { update(text.data(), text.size()); }
  // Ends the message; the object is then spent (a new one hashes the next message).
  std::array<std::uint8_t, 32> digest();
  std::string hexDigest();  // 64 lower-case hex digits

 private:
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_bytes_ = 0;
};

}  // namespace bullseye
