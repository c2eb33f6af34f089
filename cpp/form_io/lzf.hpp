#pragma once
// LZF decompression (the codec of PCD "binary_compressed"). The format is tiny: a control byte
// below 32 starts a run of ctrl + 1 literal bytes; otherwise its top 3 bits (+ an extra byte
// when they are all set) give a match length - 2 and the low 5 bits with the next byte a
// backward distance - 1.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace form::io {

// Decompresses into exactly `expected_size` bytes; throws form::Error prefixed with `what` on
// corrupt input (overruns, references before the start, wrong output size).
std::vector<std::uint8_t> lzf_decompress(const std::uint8_t* data, size_t size, size_t expected_size,
                                         const std::string& what);

}  // namespace form::io
