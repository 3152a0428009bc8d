#pragma once
// A minimal MCAP (https://mcap.dev/spec, major version 0) writer and reader for mimic recordings.
//
// Writer: unchunked, uncompressed. File layout:
//   magic | Header | (Schema | Channel | Message)* in arrival order | DataEnd
//   | summary: Schema* Channel* Statistics | Footer | magic
// All integers little endian; strings are u32 length + bytes; records are u8 opcode + u64 length.
// CRC fields are written as 0 ("not computed", allowed by the spec).
//
// Reader: scans a whole file once (validating every record it understands and skipping unknown
// opcodes, as the spec asks), keeps the schemas, channels and the offset of every Message, then
// reads messages on demand. Chunked files are reported as unsupported, not misread.
#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mimic::record {

// A file that is not a valid MCAP (or not one this reader can read): what, and at which offset.
struct McapError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Op : uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

struct McapSchema {
  uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct McapChannel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMessageRef {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  uint64_t data_offset = 0;  // file offset of the payload
  uint64_t data_size = 0;
};

class McapWriter {
 public:
  McapWriter() = default;
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates (truncates) path and writes the magic and Header; throws McapError.
  void open(const std::string& path, const std::string& profile, const std::string& library);
  // Returns the id (1, 2, ...) of a new schema / channel; writes its record into the data section.
  uint16_t add_schema(const std::string& name, const std::string& encoding,
                      const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic,
                       const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata);
  void write_message(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                     uint64_t publish_time, const uint8_t* data, size_t size);
  // Hands buffered records to the OS (so a recorder killed later leaves them in the file).
  void flush();
  // DataEnd, summary, Footer, magic; closes the file. Safe to call twice.
  void close();
  bool is_open() const { return file_ != nullptr; }
  uint64_t bytes_written() const { return offset_; }
  uint64_t messages() const { return message_count_; }

 private:
  void record(Op op, const std::string& body);
  void raw(const void* p, size_t n);
  FILE* file_ = nullptr;
  std::string path_;
  uint64_t offset_ = 0;
  std::vector<McapSchema> schemas_;
  std::vector<McapChannel> channels_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0;
  uint64_t first_time_ = 0, last_time_ = 0;
};

class McapReader {
 public:
  // Opens and scans path; throws McapError with the offset and the reason when the file is
  // truncated, corrupt or uses features this reader does not support. allow_truncated: a file
  // that ends early (a recorder killed before it wrote the Footer) is read up to its last complete
  // record instead, and truncated() says why it stopped.
  explicit McapReader(const std::string& path, bool allow_truncated = false);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::map<uint16_t, McapSchema>& schemas() const { return schemas_; }
  const std::map<uint16_t, McapChannel>& channels() const { return channels_; }
  const std::vector<McapMessageRef>& messages() const { return messages_; }  // in file order
  bool has_summary() const { return summary_start_ != 0; }
  const std::string& truncated() const { return truncated_; }  // empty: the file is complete
  // Reads the payload of a message into out; throws McapError on a read error.
  void read(const McapMessageRef& m, std::vector<uint8_t>& out);

 private:
  void scan(bool allow_truncated);
  FILE* file_ = nullptr;
  std::string truncated_;
  std::string path_;
  uint64_t size_ = 0;
  std::string profile_, library_;
  std::map<uint16_t, McapSchema> schemas_;
  std::map<uint16_t, McapChannel> channels_;
  std::vector<McapMessageRef> messages_;
  uint64_t summary_start_ = 0;
};

}  // namespace mimic::record
