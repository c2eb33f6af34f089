#pragma once
// UDP datagrams from a packet capture (libpcap: classic pcap and pcapng). Handles Ethernet
// (with VLAN tags), Linux cooked (SLL, SLL2), raw IP and BSD loopback links, IPv4 (with
// fragment reassembly) and IPv6. Everything that is not UDP is skipped.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

struct pcap;

namespace form::io {

struct UdpPacket {
  double time = 0.0;  // capture time [s]
  std::uint16_t src_port = 0;
  std::uint16_t dst_port = 0;
  std::vector<std::uint8_t> payload;
  bool truncated = false;  // the capture kept fewer bytes than the datagram had
  size_t number = 0;       // 1-based packet number in the capture, for messages
};

class PcapFile {
 public:
  // Throws form::Error naming the file when it cannot be opened as a capture.
  explicit PcapFile(const std::string& path);
  ~PcapFile();
  PcapFile(const PcapFile&) = delete;
  PcapFile& operator=(const PcapFile&) = delete;

  // The next UDP datagram; false at the end. Throws form::Error on a corrupt or cut capture.
  bool next(UdpPacket& packet);
  const std::string& path() const { return path_; }

 private:
  bool decode(const std::uint8_t* data, size_t caplen, size_t len, UdpPacket& packet);
  bool decode_ip(const std::uint8_t* data, size_t size, bool cut, UdpPacket& packet);

  struct Fragments {
    std::vector<std::uint8_t> data;
    std::vector<std::pair<size_t, size_t>> pieces;  // (offset, length) received
    size_t total = 0;                                // known once the last fragment arrived
  };
  std::string path_;
  pcap* handle_ = nullptr;
  int link_ = 0;
  size_t count_ = 0;
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint16_t>, Fragments> fragments_;
  std::vector<std::uint8_t> reassembled_;
};

// "velodyne" or "ouster" from the first datagrams of a capture (Velodyne: 1206-byte data
// packets; Ouster: lidar port 7502 or its packet sizes). Throws form::Error when neither.
std::string pcap_sensor_kind(const std::string& path);

}  // namespace form::io
