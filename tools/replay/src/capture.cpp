#include "mimic/replay/capture.hpp"

#include <cerrno>
#include <cstring>

namespace mimic::replay {

namespace {
void le(uint8_t* p, uint64_t v, size_t n) {
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint64_t le(const uint8_t* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
}  // namespace

Expected<CaptureWriter> CaptureWriter::create(const std::string& path, int64_t start_wall_ns) {
  CaptureWriter w;
  w.file_.reset(std::fopen(path.c_str(), "wb"));
  if (!w.file_) return fail("cannot create capture '" + path + "': " + std::strerror(errno));
  w.start_wall_ns_ = start_wall_ns;
  uint8_t h[kCaptureHeaderSize] = {};
  std::memcpy(h, kCaptureMagic, 8);
  le(h + 8, kCaptureVersion, 2);
  le(h + 10, kCaptureHeaderSize, 2);
  le(h + 12, kCaptureContentUdp, 4);
  le(h + 16, static_cast<uint64_t>(start_wall_ns), 8);
  if (std::fwrite(h, 1, sizeof h, w.file_.get()) != sizeof h)
    return fail("cannot write capture '" + path + "'");
  return w;
}

bool CaptureWriter::write(uint64_t t_ns, const uint8_t* data, size_t size) {
  if (!file_ || size > kCaptureMaxDatagram) return false;
  if (t_ns < last_t_ns_) t_ns = last_t_ns_;
  last_t_ns_ = t_ns;
  uint8_t h[kCaptureRecordHeaderSize] = {};
  le(h, t_ns, 8);
  le(h + 8, size, 4);
  if (std::fwrite(h, 1, sizeof h, file_.get()) != sizeof h) return false;
  if (size > 0 && std::fwrite(data, 1, size, file_.get()) != size) return false;
  ++records_;
  return true;
}

bool CaptureWriter::flush() { return file_ && std::fflush(file_.get()) == 0; }

Expected<CaptureReader> CaptureReader::open(const std::string& path) {
  CaptureReader r;
  r.path_ = path;
  r.file_.reset(std::fopen(path.c_str(), "rb"));
  if (!r.file_) return fail("cannot open capture '" + path + "': " + std::strerror(errno));
  uint8_t h[kCaptureHeaderSize];
  if (std::fread(h, 1, sizeof h, r.file_.get()) != sizeof h ||
      std::memcmp(h, kCaptureMagic, 8) != 0) {
    return fail("'" + path + "' is not a mimic capture (no MIMICCAP header)");
  }
  const auto version = static_cast<uint16_t>(le(h + 8, 2));
  const auto header_size = static_cast<uint16_t>(le(h + 10, 2));
  const auto content = static_cast<uint32_t>(le(h + 12, 4));
  if (version != kCaptureVersion) {
    return fail("'" + path + "': capture version " + std::to_string(version) +
                ", this reader knows 1");
  }
  if (header_size < kCaptureHeaderSize || content != kCaptureContentUdp) {
    return fail("'" + path + "': bad capture header");
  }
  r.start_wall_ns_ = static_cast<int64_t>(le(h + 16, 8));
  r.data_offset_ = header_size;
  if (std::fseek(r.file_.get(), r.data_offset_, SEEK_SET) != 0)
    return fail("'" + path + "': cannot seek");
  return r;
}

Expected<bool> CaptureReader::next(CaptureRecord& rec) {
  if (!file_ || truncated_) return false;
  uint8_t h[kCaptureRecordHeaderSize];
  const size_t got = std::fread(h, 1, sizeof h, file_.get());
  if (got == 0) return false;
  if (got != sizeof h) {
    truncated_ = true;
    return false;
  }
  const uint64_t t = le(h, 8);
  const uint64_t n = le(h + 8, 4);
  if (n > kCaptureMaxDatagram)
    return fail("'" + path_ + "': record of " + std::to_string(n) + " bytes");
  if (t < last_t_ns_) return fail("'" + path_ + "': record time goes backwards");
  rec.t_ns = last_t_ns_ = t;
  rec.bytes.resize(static_cast<size_t>(n));
  if (n > 0 && std::fread(rec.bytes.data(), 1, static_cast<size_t>(n), file_.get()) != n) {
    truncated_ = true;
    return false;
  }
  return true;
}

bool CaptureReader::rewind() {
  truncated_ = false;
  last_t_ns_ = 0;
  return file_ && std::fseek(file_.get(), data_offset_, SEEK_SET) == 0;
}

}  // namespace mimic::replay
