#pragma once
// Raw datagram captures ("*.mvncap"): every datagram received on a UDP port, bit-exact, with its
// receive time, so a session with a real MVN Studio can be replayed later with its own timing.
//
// File format, version 1 (all integers little-endian):
//   file header, 32 bytes
//     0  8  magic "MIMICCAP"
//     8  2  version = 1
//    10  2  header size = 32 (a reader skips to this offset: later versions may add fields)
//    12  4  content: 1 = UDP payloads (an MVN network stream)
//    16  8  capture start, wall clock (CLOCK_REALTIME) ns since the Unix epoch, int64
//    24  8  reserved, 0
//   then records until the end of the file, each
//     0  8  receive time, ns since the capture start, uint64, non-decreasing
//     8  4  length N of the datagram, uint32, 0..65535
//    12  4  reserved, 0
//    16  N  the datagram, exactly as received
// A record cut short by the end of the file (a recorder killed mid-write) ends the capture; the
// reader reports it as truncated and keeps everything before it.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::replay {

constexpr char kCaptureMagic[8] = {'M', 'I', 'M', 'I', 'C', 'C', 'A', 'P'};
constexpr uint16_t kCaptureVersion = 1;
constexpr uint16_t kCaptureHeaderSize = 32;
constexpr uint32_t kCaptureContentUdp = 1;
constexpr size_t kCaptureRecordHeaderSize = 16;
constexpr uint32_t kCaptureMaxDatagram = 65535;

struct CaptureRecord {
  uint64_t t_ns = 0;  // since the capture start
  std::vector<uint8_t> bytes;
};

class CaptureWriter {
 public:
  static Expected<CaptureWriter> create(const std::string& path, int64_t start_wall_ns);
  // Appends one datagram; t_ns is clamped to be non-decreasing. False on an I/O error.
  bool write(uint64_t t_ns, const uint8_t* data, size_t size);
  bool flush();
  uint64_t records() const { return records_; }
  int64_t start_wall_ns() const { return start_wall_ns_; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  int64_t start_wall_ns_ = 0;
  uint64_t last_t_ns_ = 0;
  uint64_t records_ = 0;
};

class CaptureReader {
 public:
  static Expected<CaptureReader> open(const std::string& path);
  // Reads the next record into r: true, false at the end of the capture, or an error for a
  // corrupt file (bad length, time going backwards). A truncated last record ends the capture
  // (truncated() becomes true).
  Expected<bool> next(CaptureRecord& r);
  // Back to the first record.
  bool rewind();
  int64_t start_wall_ns() const { return start_wall_ns_; }
  bool truncated() const { return truncated_; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  std::string path_;
  long data_offset_ = kCaptureHeaderSize;
  int64_t start_wall_ns_ = 0;
  uint64_t last_t_ns_ = 0;
  bool truncated_ = false;
};

}  // namespace mimic::replay
