// MCAP writer and reader (see include/mimic/record/mcap.hpp for the layout written).
#include "mimic/record/mcap.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace mimic::record {
namespace {

void put_u8(std::string& s, uint8_t v) { s.push_back(static_cast<char>(v)); }
template <class U>
void put_le(std::string& s, U v) {
  for (size_t i = 0; i < sizeof(U); ++i)
    s.push_back(static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xff));
}
void put_str(std::string& s, const std::string& v) {
  put_le<uint32_t>(s, static_cast<uint32_t>(v.size()));
  s += v;
}

std::string hex_offset(uint64_t off) { return "offset " + std::to_string(off); }

// Bounds-checked little-endian reads from one record body.
class Cursor {
 public:
  Cursor(const std::string& body, uint64_t file_offset, const char* what)
      : b_(body), off_(file_offset), what_(what) {}
  template <class U>
  U le() {
    need(sizeof(U));
    uint64_t v = 0;
    for (size_t i = 0; i < sizeof(U); ++i)
      v |= static_cast<uint64_t>(static_cast<uint8_t>(b_[pos_ + i])) << (8 * i);
    pos_ += sizeof(U);
    return static_cast<U>(v);
  }
  std::string str() {
    const uint32_t n = le<uint32_t>();
    need(n);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> str_map() {
    const uint32_t n = le<uint32_t>();
    need(n);
    const size_t end = pos_ + n;
    std::map<std::string, std::string> m;
    while (pos_ < end) {
      std::string k = str();
      std::string v = str();
      if (pos_ > end) fail("map entry runs past the map");
      m.emplace(std::move(k), std::move(v));
    }
    return m;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return b_.size() - pos_; }

 private:
  void need(uint64_t n) const {
    if (n > b_.size() - pos_) fail("field runs past the end of the record");
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw McapError(std::string(what_) + " record at " + hex_offset(off_) + ": " + why);
  }
  const std::string& b_;
  size_t pos_ = 0;
  uint64_t off_;
  const char* what_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {
  }
}

void McapWriter::raw(const void* p, size_t n) {
  if (n == 0) return;
  if (std::fwrite(p, 1, n, file_) != n)
    throw McapError(path_ + ": write failed: " + std::strerror(errno));
  offset_ += n;
}

void McapWriter::record(Op op, const std::string& body) {
  std::string head;
  put_u8(head, static_cast<uint8_t>(op));
  put_le<uint64_t>(head, body.size());
  raw(head.data(), head.size());
  raw(body.data(), body.size());
}

void McapWriter::open(const std::string& path, const std::string& profile,
                      const std::string& library) {
  close();
  path_ = path;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw McapError(path + ": cannot create: " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  offset_ = 0;
  schemas_.clear();
  channels_.clear();
  channel_counts_.clear();
  message_count_ = first_time_ = last_time_ = 0;
  raw(kMagic, sizeof kMagic);
  std::string b;
  put_str(b, profile);
  put_str(b, library);
  record(Op::header, b);
}

uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                const std::string& data) {
  McapSchema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  std::string b;
  put_le<uint16_t>(b, s.id);
  put_str(b, s.name);
  put_str(b, s.encoding);
  put_str(b, s.data);  // bytes: u32 length + data, same layout as a string
  record(Op::schema, b);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

namespace {
std::string channel_body(const McapChannel& c) {
  std::string b;
  put_le<uint16_t>(b, c.id);
  put_le<uint16_t>(b, c.schema_id);
  put_str(b, c.topic);
  put_str(b, c.message_encoding);
  std::string m;
  for (const auto& [k, v] : c.metadata) {
    put_str(m, k);
    put_str(m, v);
  }
  put_str(b, m);  // map: u32 byte length + entries
  return b;
}
std::string schema_body(const McapSchema& s) {
  std::string b;
  put_le<uint16_t>(b, s.id);
  put_str(b, s.name);
  put_str(b, s.encoding);
  put_str(b, s.data);
  return b;
}
}  // namespace

uint16_t McapWriter::add_channel(uint16_t schema_id, const std::string& topic,
                                 const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  McapChannel c{static_cast<uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding,
                metadata};
  record(Op::channel, channel_body(c));
  channels_.push_back(std::move(c));
  channel_counts_[channels_.back().id] = 0;
  return channels_.back().id;
}

void McapWriter::write_message(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                               uint64_t publish_time, const uint8_t* data, size_t size) {
  std::string head;
  put_u8(head, static_cast<uint8_t>(Op::message));
  put_le<uint64_t>(head, 2 + 4 + 8 + 8 + size);
  put_le<uint16_t>(head, channel_id);
  put_le<uint32_t>(head, sequence);
  put_le<uint64_t>(head, log_time);
  put_le<uint64_t>(head, publish_time);
  raw(head.data(), head.size());
  raw(data, size);
  if (message_count_ == 0 || log_time < first_time_) first_time_ = log_time;
  if (log_time > last_time_) last_time_ = log_time;
  ++message_count_;
  ++channel_counts_[channel_id];
}

void McapWriter::flush() {
  if (file_ != nullptr && std::fflush(file_) != 0)
    throw McapError(path_ + ": write failed: " + std::strerror(errno));
}

void McapWriter::close() {
  if (file_ == nullptr) return;
  FILE* f = file_;
  try {
    std::string de;
    put_le<uint32_t>(de, 0);  // data section CRC not computed
    record(Op::data_end, de);
    const uint64_t summary_start = offset_;
    for (const auto& s : schemas_) record(Op::schema, schema_body(s));
    for (const auto& c : channels_) record(Op::channel, channel_body(c));
    std::string st;
    put_le<uint64_t>(st, message_count_);
    put_le<uint16_t>(st, static_cast<uint16_t>(schemas_.size()));
    put_le<uint32_t>(st, static_cast<uint32_t>(channels_.size()));
    put_le<uint32_t>(st, 0);  // attachments
    put_le<uint32_t>(st, 0);  // metadata
    put_le<uint32_t>(st, 0);  // chunks
    put_le<uint64_t>(st, first_time_);
    put_le<uint64_t>(st, last_time_);
    std::string counts;
    for (const auto& [id, n] : channel_counts_) {
      put_le<uint16_t>(counts, id);
      put_le<uint64_t>(counts, n);
    }
    put_str(st, counts);
    record(Op::statistics, st);
    std::string ft;
    put_le<uint64_t>(ft, summary_start);
    put_le<uint64_t>(ft, 0);  // no summary offset section
    put_le<uint32_t>(ft, 0);  // summary CRC not computed
    record(Op::footer, ft);
    raw(kMagic, sizeof kMagic);
  } catch (...) {
    std::fclose(f);
    file_ = nullptr;
    throw;
  }
  file_ = nullptr;
  if (std::fclose(f) != 0) throw McapError(path_ + ": close failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
McapReader::McapReader(const std::string& path, bool allow_truncated) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw McapError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (fstat(fileno(file_), &st) != 0) throw McapError(path + ": cannot stat");
  size_ = static_cast<uint64_t>(st.st_size);
  try {
    scan(allow_truncated);
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

McapReader::~McapReader() {
  if (file_ != nullptr) std::fclose(file_);
}

void McapReader::scan(bool allow_truncated) {
  auto fail = [&](uint64_t off, const std::string& why) -> McapError {
    return McapError(path_ + ": not a valid MCAP file: " + why + " (at " + hex_offset(off) +
                     " of " + std::to_string(size_) + " bytes)");
  };
  uint8_t magic[8];
  if (size_ < 8 || std::fread(magic, 1, 8, file_) != 8)
    throw fail(0, "shorter than the 8-byte magic");
  if (std::memcmp(magic, kMagic, 8) != 0) throw fail(0, "does not start with the MCAP magic");
  uint64_t off = 8;
  bool first = true, data_end = false, footer = false;
  std::string body;
  // The file ends early: an error, or (allow_truncated, after a complete Header) the end of it.
  auto truncated = [&](uint64_t at, const std::string& why) {
    McapError e = fail(at, why);
    if (!allow_truncated || first) throw e;
    truncated_ = e.what();
  };
  while (!footer) {
    if (off == size_) {
      truncated(off,
                data_end
                    ? "ends after DataEnd without a Footer (truncated)"
                    : "ends without DataEnd and Footer (truncated, e.g. the recorder was killed)");
      return;
    }
    uint8_t head[9];
    if (size_ - off < 9 || std::fread(head, 1, 9, file_) != 9) {
      truncated(off, "truncated record header");
      return;
    }
    const auto op = static_cast<Op>(head[0]);
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(head[1 + i]) << (8 * i);
    const uint64_t body_off = off + 9;
    if (len > size_ - body_off) {
      truncated(off, "record with opcode " + std::to_string(head[0]) + " of " +
                         std::to_string(len) +
                         " bytes runs past the end of the file (truncated or corrupt)");
      return;
    }
    if (first && op != Op::header) throw fail(off, "first record is not a Header");
    if (!first && op == Op::header) throw fail(off, "second Header record");
    if (op == Op::message) {
      // read only the 22-byte message header; the payload stays in the file
      if (len < 22) throw fail(off, "Message record shorter than its fixed fields");
      uint8_t mh[22];
      if (std::fread(mh, 1, 22, file_) != 22) throw fail(off, "read error");
      auto le = [&](int at, int n) {
        uint64_t v = 0;
        for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(mh[at + i]) << (8 * i);
        return v;
      };
      McapMessageRef m;
      m.channel_id = static_cast<uint16_t>(le(0, 2));
      m.sequence = static_cast<uint32_t>(le(2, 4));
      m.log_time = le(6, 8);
      m.publish_time = le(14, 8);
      m.data_offset = body_off + 22;
      m.data_size = len - 22;
      if (channels_.count(m.channel_id) == 0) {
        throw fail(off, "Message on channel " + std::to_string(m.channel_id) +
                            ", which no Channel record defined");
      }
      messages_.push_back(m);
      if (std::fseek(file_, static_cast<long>(m.data_offset + m.data_size), SEEK_SET) != 0)
        throw fail(off, "seek");
    } else {
      if (len > (256u << 20)) throw fail(off, "implausibly large non-message record");
      body.resize(len);
      if (len > 0 && std::fread(body.data(), 1, len, file_) != len) throw fail(off, "read error");
      switch (op) {
        case Op::header: {
          Cursor c(body, off, "Header");
          profile_ = c.str();
          library_ = c.str();
          break;
        }
        case Op::schema: {
          Cursor c(body, off, "Schema");
          McapSchema s;
          s.id = c.le<uint16_t>();
          s.name = c.str();
          s.encoding = c.str();
          s.data = c.str();
          if (s.id == 0) throw fail(off, "Schema with the reserved id 0");
          if (!data_end) schemas_[s.id] = std::move(s);
          break;
        }
        case Op::channel: {
          Cursor c(body, off, "Channel");
          McapChannel ch;
          ch.id = c.le<uint16_t>();
          ch.schema_id = c.le<uint16_t>();
          ch.topic = c.str();
          ch.message_encoding = c.str();
          ch.metadata = c.str_map();
          if (ch.schema_id != 0 && schemas_.count(ch.schema_id) == 0) {
            throw fail(off, "Channel " + std::to_string(ch.id) + " refers to schema " +
                                std::to_string(ch.schema_id) + ", which no Schema record defined");
          }
          if (!data_end) channels_[ch.id] = std::move(ch);
          break;
        }
        case Op::chunk:
          throw fail(off,
                     "chunked MCAP files are not supported by this reader (mimic_record writes "
                     "unchunked)");
        case Op::data_end:
          if (data_end) throw fail(off, "second DataEnd record");
          data_end = true;
          break;
        case Op::footer: {
          Cursor c(body, off, "Footer");
          summary_start_ = c.le<uint64_t>();
          footer = true;
          break;
        }
        default:
          break;  // records this reader does not need (indexes, statistics, attachments, metadata)
      }
    }
    first = false;
    off = body_off + len;
  }
  uint8_t tail[8];
  if (size_ - off != 8 || std::fread(tail, 1, 8, file_) != 8 || std::memcmp(tail, kMagic, 8) != 0) {
    throw fail(off, "the Footer is not followed by the closing magic");
  }
}

void McapReader::read(const McapMessageRef& m, std::vector<uint8_t>& out) {
  out.resize(m.data_size);
  if (std::fseek(file_, static_cast<long>(m.data_offset), SEEK_SET) != 0 ||
      (m.data_size > 0 && std::fread(out.data(), 1, m.data_size, file_) != m.data_size)) {
    throw McapError(path_ + ": read error at offset " + std::to_string(m.data_offset));
  }
}

}  // namespace mimic::record
