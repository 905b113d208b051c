#pragma once
// SHA-256 digests (OpenSSL EVP) of files and buffers, as lowercase hex.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace dgkit {

std::string sha256_hex(std::span<const std::uint8_t> bytes);
// Throws DataError naming the file if it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

}  // namespace dgkit
