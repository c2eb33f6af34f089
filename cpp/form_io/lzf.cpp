#include "form_io/lzf.hpp"

#include "form/error.hpp"

namespace form::io {

std::vector<std::uint8_t> lzf_decompress(const std::uint8_t* data, size_t size, size_t expected_size,
                                         const std::string& what) {
  std::vector<std::uint8_t> out(expected_size);
  size_t in = 0, pos = 0;
  auto corrupt = [&](const char* problem) {
    return form::Error(what + ": corrupt LZF data (" + problem + " at input byte " + std::to_string(in) + ")");
  };
  while (in < size) {
    const unsigned ctrl = data[in++];
    if (ctrl < 32) {
      const size_t run = ctrl + 1;
      if (in + run > size) throw corrupt("literal run past the input end");
      if (pos + run > expected_size) throw corrupt("literal run past the output end");
      for (size_t k = 0; k < run; ++k) out[pos++] = data[in++];
    } else {
      size_t length = ctrl >> 5;
      if (length == 7) {
        if (in >= size) throw corrupt("missing length byte");
        length += data[in++];
      }
      length += 2;
      if (in >= size) throw corrupt("missing distance byte");
      const size_t distance = ((ctrl & 0x1fu) << 8) + data[in++] + 1;
      if (distance > pos) throw corrupt("back reference before the start");
      if (pos + length > expected_size) throw corrupt("back reference past the output end");
      // Byte by byte: overlapping copies repeat the pattern, as the format intends.
      for (size_t k = 0; k < length; ++k, ++pos) out[pos] = out[pos - distance];
    }
  }
  if (pos != expected_size) {
    throw form::Error(what + ": LZF data decompresses to " + std::to_string(pos) + " bytes, header says " +
                      std::to_string(expected_size));
  }
  return out;
}

}  // namespace form::io
