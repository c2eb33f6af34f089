#include "form_io/decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>

#include "form/error.hpp"

namespace form::io {
namespace {

// Point clouds compress by a few x at most; 1000x plus slack is far beyond any
// real chunk but keeps a corrupt size from triggering a huge allocation.
constexpr std::size_t kMaxRatio = 1000;
constexpr std::size_t kMaxChunk = std::size_t{1} << 32;

void decompress_bz2(const std::uint8_t* data, std::size_t size, std::vector<std::uint8_t>& out,
                    const std::string& what) {
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) throw Error(what + ": bz2 init failed");
  s.next_in = const_cast<char*>(reinterpret_cast<const char*>(data));
  s.next_out = reinterpret_cast<char*>(out.data());
  std::size_t in_left = size, out_left = out.size();
  int rc = BZ_OK;
  // bz2 counts in unsigned int; feed in pieces so sizes > 4 GiB cannot wrap.
  while (rc == BZ_OK) {
    if (s.avail_in == 0 && in_left > 0) {
      s.avail_in = static_cast<unsigned>(std::min<std::size_t>(in_left, 1u << 30));
      in_left -= s.avail_in;
    }
    if (s.avail_out == 0 && out_left > 0) {
      s.avail_out = static_cast<unsigned>(std::min<std::size_t>(out_left, 1u << 30));
      out_left -= s.avail_out;
    }
    const unsigned before_in = s.avail_in, before_out = s.avail_out;
    rc = BZ2_bzDecompress(&s);
    if (rc == BZ_OK && s.avail_in == before_in && s.avail_out == before_out) break;  // no progress
  }
  const std::size_t produced = out.size() - out_left - s.avail_out;
  BZ2_bzDecompressEnd(&s);
  if (rc == BZ_OK) throw Error(what + ": bz2 stream incomplete or larger than header says");
  if (rc != BZ_STREAM_END) throw Error(what + ": corrupt bz2 data (code " + std::to_string(rc) + ")");
  if (produced != out.size()) {
    throw Error(what + ": bz2 data gives " + std::to_string(produced) + " bytes, header says " +
                std::to_string(out.size()));
  }
}

void decompress_lz4(const std::uint8_t* data, std::size_t size, std::vector<std::uint8_t>& out,
                    const std::string& what) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw Error(what + ": lz4 init failed");
  std::size_t in_pos = 0, out_pos = 0, hint = 1;
  while (in_pos < size && hint != 0) {
    std::size_t in_n = size - in_pos, out_n = out.size() - out_pos;
    hint = LZ4F_decompress(ctx, out.data() + out_pos, &out_n, data + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      const std::string msg = LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      throw Error(what + ": corrupt lz4 data (" + msg + ")");
    }
    in_pos += in_n;
    out_pos += out_n;
    if (in_n == 0 && out_n == 0) break;  // output full but frame not finished
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0) throw Error(what + ": lz4 frame incomplete or larger than header says");
  if (out_pos != out.size()) {
    throw Error(what + ": lz4 data gives " + std::to_string(out_pos) + " bytes, header says " +
                std::to_string(out.size()));
  }
}

void decompress_zstd(const std::uint8_t* data, std::size_t size, std::vector<std::uint8_t>& out,
                     const std::string& what) {
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(n)) throw Error(what + ": corrupt zstd data (" + ZSTD_getErrorName(n) + ")");
  if (n != out.size()) {
    throw Error(what + ": zstd data gives " + std::to_string(n) + " bytes, header says " + std::to_string(out.size()));
  }
}

}  // namespace

std::vector<std::uint8_t> decompress(Codec codec, const std::uint8_t* data, std::size_t size,
                                     std::size_t expected_size, const std::string& what) {
  if (codec == Codec::None) {
    if (size != expected_size) {
      throw Error(what + ": uncompressed chunk holds " + std::to_string(size) + " bytes, header says " +
                  std::to_string(expected_size));
    }
    return std::vector<std::uint8_t>(data, data + size);
  }
  if (expected_size > kMaxChunk || expected_size > size * kMaxRatio + (1u << 20)) {
    throw Error(what + ": implausible uncompressed size " + std::to_string(expected_size) + " for " +
                std::to_string(size) + " compressed bytes");
  }
  std::vector<std::uint8_t> out(expected_size);
  switch (codec) {
    case Codec::Bz2: decompress_bz2(data, size, out, what); break;
    case Codec::Lz4Frame: decompress_lz4(data, size, out, what); break;
    case Codec::Zstd: decompress_zstd(data, size, out, what); break;
    case Codec::None: break;
  }
  return out;
}

}  // namespace form::io
