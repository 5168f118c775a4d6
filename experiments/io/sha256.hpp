#pragma once

// SHA-256 digests (OpenSSL's EVP) of the files and identities the datasets and models record.

#include <cstddef>
#include <memory>
#include <string>

namespace posetriage::experiments::io {

/// SHA-256, fed in pieces; the digests match `sha256sum`.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, std::size_t size);
  /// The digest as 64 lowercase hex digits; the object is spent afterwards.
  std::string hex_digest();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

/// Digest of a string.
std::string sha256_hex(const std::string& data);
/// Digest of a file's bytes; throws core::InputError if it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace posetriage::experiments::io
