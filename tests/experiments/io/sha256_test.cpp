#include "experiments/io/sha256.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"

namespace posetriage::experiments::io {
namespace {

// The FIPS 180-4 example messages.
TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// A million 'a' fed in pieces of uneven size digest as the whole message does.
TEST(Sha256, PiecesDigestAsTheWhole) {
  const std::string million(1'000'000, 'a');
  Sha256 h;
  std::size_t at = 0;
  for (std::size_t piece = 1; at < million.size(); piece = piece * 3 + 1) {
    const std::size_t n = std::min(piece % 9973, million.size() - at);
    h.update(million.data() + at, n);
    at += n;
  }
  const std::string expected = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
  EXPECT_EQ(h.hex_digest(), expected);
  EXPECT_EQ(sha256_hex(million), expected);
}

TEST(Sha256, FileDigestAndMissingFile) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("sha256_test_" + std::to_string(::getpid()));
  {
    std::ofstream out(file, std::ios::binary);
    out << "abc";
  }
  EXPECT_EQ(sha256_file(file.string()),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::filesystem::remove(file);
  try {
    sha256_file(file.string());
    FAIL() << "a missing file was digested";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace posetriage::experiments::io
