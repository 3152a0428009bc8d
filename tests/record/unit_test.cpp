// MCAP writer/reader and the CDR codec of mimic_record / mimic_play, in-process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "mimic/msg/introspect.hpp"
#include "mimic/record/cdr.hpp"
#include "mimic/record/mcap.hpp"

namespace mimic::record {
namespace {

template <class... Ts, class F>
void for_each_type(msg::TypeList<Ts...>, F&& f) {
  (f(std::type_identity<Ts>{}), ...);
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "record_unit_" + std::to_string(getpid()) + "_" + name;
}

std::string read_all(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void write_all(const std::string& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(s.data(), static_cast<std::streamsize>(s.size()));
}

// mimic's own types and the ROS 2 types (idl/ros2: mimic_record records them too)
TEST(RecordCdr, EveryMessageTypeRoundTripsFieldByField) {
  size_t types = 0;
  for_each_type(msg::EveryMessage{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    T in;
    msg::fill_nondefault(in, 7, 3);
    std::vector<uint8_t> cdr;
    serialize_cdr(in, cdr);
    ASSERT_GE(cdr.size(), 8u) << msg::TypeName<T>::value;
    EXPECT_EQ(cdr[0], 0x00);
    EXPECT_EQ(cdr[1], 0x01) << "little-endian plain CDR encapsulation";
    T out;
    std::string err;
    ASSERT_TRUE(deserialize_cdr(cdr.data(), cdr.size(), out, err))
        << msg::TypeName<T>::value << ": " << err;
    EXPECT_TRUE(msg::diff(in, out).empty())
        << msg::TypeName<T>::value << ": " << msg::diff(in, out).front();
    ++types;
  });
  EXPECT_GE(types, 21u + 20u);  // mimic's 21 and (at least) the 20 ROS 2 types of the first release
}

// Fast CDR skips alignment padding without writing it: serialising into a buffer that held a
// longer payload must still give the bytes a fresh buffer gets (the recorder reuses its buffer).
TEST(RecordCdr, AReusedBufferGivesTheBytesOfAFreshOne) {
  for_each_type(msg::EveryMessage{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    T big, small;
    msg::fill_nondefault(big, 11, 6);
    msg::fill_nondefault(small, 5, 2);
    std::vector<uint8_t> reused(1 << 16, 0xee), fresh;
    serialize_cdr(big, reused);
    serialize_cdr(small, reused);
    serialize_cdr(small, fresh);
    EXPECT_EQ(reused, fresh) << msg::TypeName<T>::value;
  });
}

TEST(RecordCdr, TruncatedOrCorruptPayloadsAreRejectedWithoutCrashing) {
  for_each_type(msg::EveryMessage{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    T in;
    msg::fill_nondefault(in, 3, 4);
    std::vector<uint8_t> cdr;
    serialize_cdr(in, cdr);
    T out;
    std::string err;
    // every strict prefix that cuts into the last field must fail cleanly
    for (size_t n = 0; n + 4 < cdr.size(); n += std::max<size_t>(1, cdr.size() / 37)) {
      EXPECT_FALSE(deserialize_cdr(cdr.data(), n, out, err))
          << msg::TypeName<T>::value << " prefix " << n;
    }
    // a huge sequence / string length anywhere must not allocate or crash
    for (size_t at = 4; at + 4 <= cdr.size(); at += 4) {
      auto bad = cdr;
      bad[at] = bad[at + 1] = bad[at + 2] = bad[at + 3] = 0xff;
      (void)deserialize_cdr(bad.data(), bad.size(), out,
                            err);  // result depends on the field; must return
    }
    auto bad = cdr;
    bad[1] = 0x07;  // not plain CDR
    EXPECT_FALSE(deserialize_cdr(bad.data(), bad.size(), out, err));
    EXPECT_NE(err.find("not plain CDR"), std::string::npos) << err;
  });
}

TEST(RecordCdr, SchemaTextHasEveryTypeAndNoPreprocessorLines) {
  const std::string& idl = idl_schema_text();
  EXPECT_EQ(idl.find("#include"), std::string::npos);
  EXPECT_EQ(idl.find("#ifndef"), std::string::npos);
  for_each_type(msg::AllStructs{}, [&](auto tag) {
    using T = typename decltype(tag)::type;
    std::string name = msg::TypeName<T>::value;
    // mimic's own structs; the ROS 2 types' channels have their .msg text (ros2msg), not IDL
    if (name.rfind("mimic::msg::", 0) != 0) return;
    name = name.substr(name.rfind(':') + 1);
    EXPECT_NE(idl.find("struct " + name + " {"), std::string::npos) << name;
  });
  EXPECT_LT(idl.find("struct Header"), idl.find("struct JointTarget")) << "common.idl comes first";
}

// schema_text: the real IDL by default; the truncation / corruption sweeps use a short one
std::string sample_file(const std::string& name, int messages,
                        const std::string& schema_text = idl_schema_text()) {
  const std::string p = temp_path(name);
  McapWriter w;
  w.open(p, "", "unit");
  const uint16_t s = w.add_schema("mimic::msg::JointCommand", "omgidl", schema_text);
  const uint16_t c =
      w.add_channel(s, "ns/robot/joint_command", "cdr", {{"mimic.topic", "robot/joint_command"}});
  for (int i = 0; i < messages; ++i) {
    msg::JointCommand m;
    msg::fill_nondefault(m, static_cast<uint64_t>(i), 2);
    std::vector<uint8_t> cdr;
    serialize_cdr(m, cdr);
    w.write_message(c, static_cast<uint32_t>(i + 1), 1000 + static_cast<uint64_t>(i),
                    500 + static_cast<uint64_t>(i), cdr.data(), cdr.size());
  }
  w.close();
  return p;
}

TEST(RecordMcap, WriterAndReaderRoundTrip) {
  const std::string p = sample_file("roundtrip.mcap", 10);
  McapReader r(p);
  EXPECT_EQ(r.library(), "unit");
  EXPECT_TRUE(r.has_summary());
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(r.schemas().at(1).name, "mimic::msg::JointCommand");
  EXPECT_EQ(r.schemas().at(1).encoding, "omgidl");
  EXPECT_EQ(r.schemas().at(1).data, idl_schema_text());
  ASSERT_EQ(r.channels().size(), 1u);
  const auto& ch = r.channels().at(1);
  EXPECT_EQ(ch.topic, "ns/robot/joint_command");
  EXPECT_EQ(ch.message_encoding, "cdr");
  EXPECT_EQ(ch.metadata.at("mimic.topic"), "robot/joint_command");
  ASSERT_EQ(r.messages().size(), 10u);
  std::vector<uint8_t> data;
  for (size_t i = 0; i < 10; ++i) {
    const auto& m = r.messages()[i];
    EXPECT_EQ(m.sequence, i + 1);
    EXPECT_EQ(m.log_time, 1000 + i);
    EXPECT_EQ(m.publish_time, 500 + i);
    r.read(m, data);
    msg::JointCommand got, want;
    msg::fill_nondefault(want, i, 2);
    std::string err;
    ASSERT_TRUE(deserialize_cdr(data.data(), data.size(), got, err)) << err;
    EXPECT_TRUE(msg::diff(want, got).empty());
  }
  std::remove(p.c_str());
}

TEST(RecordMcap, EveryTruncationIsAClearError) {
  const std::string p = sample_file("trunc_src.mcap", 5, "module m { struct S { int32 a; }; };");
  const std::string full = read_all(p);
  const std::string t = temp_path("trunc.mcap");
  for (size_t n = 0; n < full.size(); ++n) {
    write_all(t, full.substr(0, n));
    try {
      McapReader r(t);
      ADD_FAILURE() << "a file cut at " << n << " of " << full.size() << " bytes was accepted";
    } catch (const McapError& e) {
      EXPECT_NE(std::string(e.what()).find("not a valid MCAP file"), std::string::npos) << e.what();
    }
  }
  std::remove(p.c_str());
  std::remove(t.c_str());
}

TEST(RecordMcap, AllowTruncatedReadsUpToTheLastCompleteRecord) {
  const std::string p = sample_file("allow_src.mcap", 5, "module m { struct S { int32 a; }; };");
  const std::string full = read_all(p);
  const std::string t = temp_path("allow.mcap");
  size_t last = 0;
  for (size_t n = 0; n <= full.size(); ++n) {
    write_all(t, full.substr(0, n));
    try {
      McapReader r(t, /*allow_truncated=*/true);
      EXPECT_GE(r.messages().size(), last) << n;
      last = r.messages().size();
      EXPECT_EQ(r.truncated().empty(), n == full.size()) << n << ": " << r.truncated();
      std::vector<uint8_t> d;
      for (const auto& m : r.messages()) {
        r.read(m, d);
        EXPECT_EQ(d.size(), m.data_size);
      }
    } catch (const McapError& e) {
      // only a file without a complete Header (or with a Footer but a broken closing magic) fails
      EXPECT_TRUE(n < 8 + 9 + 8 + 4 || n >= full.size() - 8)
          << n << " of " << full.size() << ": " << e.what();
    }
  }
  EXPECT_EQ(last, 5u);
  std::remove(p.c_str());
  std::remove(t.c_str());
}

TEST(RecordMcap, CorruptFilesAreClearErrors) {
  const std::string p = sample_file("corrupt_src.mcap", 3, "module m { struct S { int32 a; }; };");
  const std::string full = read_all(p);
  const std::string t = temp_path("corrupt.mcap");
  auto expect_error = [&](const std::string& bytes, const std::string& needle) {
    write_all(t, bytes);
    try {
      McapReader r(t);
      ADD_FAILURE() << "accepted; expected: " << needle;
    } catch (const McapError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("hello world, not an mcap file at all", "does not start with the MCAP magic");
  std::string b = full;
  b[8] = 0x05;  // first record is not a Header
  expect_error(b, "first record is not a Header");
  b = full;
  b[9 + 7] = 0x7f;  // Header length byte: runs past the end
  expect_error(b, "runs past the end");
  b = full;
  b[b.size() - 1] = 'x';  // closing magic
  expect_error(b, "closing magic");
  // any single flipped byte: error or a readable file, never a crash
  for (size_t i = 0; i < full.size(); ++i) {
    b = full;
    b[i] = static_cast<char>(b[i] ^ 0x5a);
    write_all(t, b);
    try {
      McapReader r(t);
      std::vector<uint8_t> d;
      for (const auto& m : r.messages()) r.read(m, d);
    } catch (const McapError&) {
    }
  }
  std::remove(p.c_str());
  std::remove(t.c_str());
}

TEST(RecordMcap, MissingFileIsAClearError) {
  try {
    McapReader r("/nonexistent/dir/x.mcap");
    FAIL();
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace mimic::record
