#include "form_io/pcap_file.hpp"

#include <pcap/pcap.h>

#include <algorithm>
#include <cstring>

#include "form/error.hpp"

namespace form::io {
namespace {

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}

constexpr int kLinkNull = 0, kLinkEthernet = 1, kLinkRaw = 12, kLinkRaw2 = 101, kLinkLoop = 108,
              kLinkSll = 113, kLinkIpv4 = 228, kLinkSll2 = 276;

}  // namespace

PcapFile::PcapFile(const std::string& path) : path_(path) {
  char errbuf[PCAP_ERRBUF_SIZE] = {0};
  handle_ = pcap_open_offline(path.c_str(), errbuf);
  if (handle_ == nullptr) throw form::Error(path + ": not a readable packet capture (" + errbuf + ")");
  link_ = pcap_datalink(handle_);
  const int known[] = {kLinkNull, kLinkEthernet, kLinkRaw, kLinkRaw2, kLinkLoop, kLinkSll, kLinkIpv4, kLinkSll2};
  if (std::find(std::begin(known), std::end(known), link_) == std::end(known)) {
    pcap_close(handle_);
    handle_ = nullptr;
    throw form::Error(path + ": unsupported capture link type " + std::to_string(link_));
  }
}

PcapFile::~PcapFile() {
  if (handle_ != nullptr) pcap_close(handle_);
}

bool PcapFile::next(UdpPacket& packet) {
  while (true) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(handle_, &header, &data);
    if (rc == PCAP_ERROR_BREAK) return false;  // end of file
    if (rc != 1) {
      throw form::Error(path_ + ": corrupt or truncated capture after packet " + std::to_string(count_) + " (" +
                        pcap_geterr(handle_) + ")");
    }
    ++count_;
    packet.number = count_;
    packet.time = static_cast<double>(header->ts.tv_sec) + 1e-6 * static_cast<double>(header->ts.tv_usec);
    if (decode(data, header->caplen, header->len, packet)) return true;
  }
}

bool PcapFile::decode(const std::uint8_t* p, size_t caplen, size_t len, UdpPacket& packet) {
  const bool cut = caplen < len;
  size_t offset = 0;
  std::uint16_t type = 0x0800;
  switch (link_) {
    case kLinkEthernet:
      if (caplen < 14) return false;
      type = be16(p + 12);
      offset = 14;
      while ((type == 0x8100 || type == 0x88a8) && caplen >= offset + 4) {  // VLAN tags
        type = be16(p + offset + 2);
        offset += 4;
      }
      break;
    case kLinkSll:
      if (caplen < 16) return false;
      type = be16(p + 14);
      offset = 16;
      break;
    case kLinkSll2:
      if (caplen < 20) return false;
      type = be16(p);
      offset = 20;
      break;
    case kLinkNull:
    case kLinkLoop: {
      if (caplen < 4) return false;
      std::uint32_t family = 0;
      std::memcpy(&family, p, 4);
      const bool v4 = family == 2 || be32(p) == 2;
      type = v4 ? 0x0800 : 0x86dd;
      offset = 4;
      break;
    }
    default:  // raw IP
      if (caplen < 1) return false;
      type = (p[0] >> 4) == 6 ? 0x86dd : 0x0800;
      break;
  }
  if (type != 0x0800 && type != 0x86dd) return false;
  return decode_ip(p + offset, caplen - offset, cut, packet);
}

bool PcapFile::decode_ip(const std::uint8_t* p, size_t size, bool cut, UdpPacket& packet) {
  if (size < 1) return false;
  const int version = p[0] >> 4;
  const std::uint8_t* udp = nullptr;
  size_t udp_size = 0;
  if (version == 4) {
    if (size < 20) return false;
    const size_t ihl = static_cast<size_t>(p[0] & 0x0f) * 4;
    const size_t total = be16(p + 2);
    if (ihl < 20 || size < ihl || p[9] != 17) return false;
    const size_t end = std::min(size, std::max(total, ihl));
    const std::uint16_t frag = be16(p + 6);
    const bool more = (frag & 0x2000) != 0;
    const size_t frag_offset = static_cast<size_t>(frag & 0x1fff) * 8;
    if (more || frag_offset != 0) {
      // Reassemble: collect pieces until the datagram is complete.
      const auto key = std::make_tuple(be32(p + 12), be32(p + 16), be16(p + 4));
      if (fragments_.size() > 256) fragments_.clear();  // stale pieces of lost datagrams
      Fragments& f = fragments_[key];
      const size_t piece = end - ihl;
      if (frag_offset + piece > 65535) return false;
      if (f.data.size() < frag_offset + piece) f.data.resize(frag_offset + piece);
      std::memcpy(f.data.data() + frag_offset, p + ihl, piece);
      f.pieces.emplace_back(frag_offset, piece);
      if (!more) f.total = frag_offset + piece;
      size_t have = 0;
      for (const auto& pc : f.pieces) have += pc.second;
      if (f.total == 0 || have < f.total) return false;
      reassembled_ = std::move(f.data);
      reassembled_.resize(f.total);
      fragments_.erase(key);
      udp = reassembled_.data();
      udp_size = reassembled_.size();
    } else {
      udp = p + ihl;
      udp_size = end - ihl;
    }
  } else if (version == 6) {
    if (size < 40 || p[6] != 17) return false;  // UDP right after the fixed header only
    udp = p + 40;
    udp_size = std::min(size - 40, static_cast<size_t>(be16(p + 4)));
  } else {
    return false;
  }
  if (udp_size < 8) return false;
  packet.src_port = be16(udp);
  packet.dst_port = be16(udp + 2);
  const size_t length = be16(udp + 4);
  const size_t wanted = length >= 8 ? length - 8 : 0;
  const size_t have = udp_size - 8;
  packet.truncated = cut || have < wanted;
  packet.payload.assign(udp + 8, udp + 8 + std::min(have, wanted));
  return true;
}

std::string pcap_sensor_kind(const std::string& path) {
  PcapFile file(path);
  UdpPacket packet;
  int seen = 0;
  while (seen < 500 && file.next(packet)) {
    ++seen;
    const size_t n = packet.payload.size();
    if (n == 1206 && packet.payload[0] == 0xff && (packet.payload[1] == 0xee || packet.payload[1] == 0xdd)) {
      return "velodyne";
    }
    if (packet.dst_port == 7502 || n == 12608 || n == 6464 || n == 3392 || n == 24896 || n == 8448 || n == 24832 ||
        n == 33024 || n == 16640) {
      return "ouster";
    }
  }
  throw form::Error(path + ": capture holds neither Velodyne (1206-byte UDP) nor Ouster (port 7502) lidar packets");
}

}  // namespace form::io
