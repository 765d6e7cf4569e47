#include "sha256.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bullseye {
namespace {

std::string sha256(const std::string& text) {
  Sha256 h;
  h.update(text);
  return h.hexDigest();
}

// The FIPS 180-2 / NIST example messages.
TEST(Sha256, MatchesTheStandardsExamples) {
  EXPECT_EQ(sha256(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, ChunkingDoesNotChangeTheDigest) {
  std::string text;
  for (int i = 0; i < 1000; ++i)
    text += static_cast<char>(i * 37 + 11);
  const std::string whole = sha256(text);
  for (std::size_t chunk : {1U, 3U, 63U, 64U, 65U, 200U}) {
    Sha256 h;
    for (std::size_t at = 0; at < text.size(); at += chunk)
      h.update(text.data() + at, std::min(chunk, text.size() - at));
    EXPECT_EQ(h.hexDigest(), whole) << chunk;
  }
  EXPECT_NE(sha256(text.substr(1)), whole);
}

}  // namespace
}  // namespace bullseye
