#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace posetriage::experiments {

/// SHA-256 (FIPS 180-4), fed in pieces; the digests match `sha256sum`.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  /// The digest as 64 lowercase hex digits; the object is spent afterwards.
  std::string hex_digest();

 private:
  void block(const std::uint8_t* p);

  std::uint32_t state_[8];
  std::uint8_t buffer_[64];
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;
};

/// Digest of a string.
std::string sha256_hex(const std::string& data);
/// Digest of a file's bytes; throws core::InputError if it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace posetriage::experiments
