#pragma once
// Chunk decompression shared by the ROS 1 bag and MCAP readers.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace form::io {

enum class Codec { None, Bz2, Lz4Frame, Zstd };

// Decompresses `size` bytes into exactly `expected_size` bytes. Throws form::Error
// (prefixed with `what`) on corrupt data, a size mismatch, or an implausible
// expected size (guards against allocating gigabytes for a flipped length byte).
std::vector<std::uint8_t> decompress(Codec codec, const std::uint8_t* data, std::size_t size,
                                     std::size_t expected_size, const std::string& what);

}  // namespace form::io
