#pragma once
// Malformed MVN datagrams, each with the drop reason the gateway must report: shared by the unit
// test (parser/decoder) and the integration test (sent to a running gateway over UDP).
#include <ostream>
#include <string>
#include <vector>

#include "mimic/mvn_gateway/protocol.hpp"
#include "spec_encoder.hpp"

namespace mimic::mvn_gateway {

using mvn_test::be16;
using mvn_test::be32;
using mvn_test::bef;
using mvn_test::bestr;
using mvn_test::Bytes;
using mvn_test::quat_items;
using mvn_test::quat_pose;
using mvn_test::SpecDatagram;

inline Bytes scaling_payload() {
  Bytes p;
  be32(p, 2);  // segments
  bestr(p, "Pelvis");
  bef(p, 0.f);
  bef(p, 0.f);
  bef(p, 0.95f);
  bestr(p, "L5");
  bef(p, 0.f);
  bef(p, 0.f);
  bef(p, 1.05f);
  be32(p, 1);  // points
  be16(p, 1);
  be16(p, 13);
  bestr(p, "pSacrum");
  be32(p, 0x5);
  bef(p, -0.1f);
  bef(p, 0.f);
  bef(p, 0.02f);
  return p;
}

struct Malformed {
  const char* name;
  Bytes bytes;
  DropReason reason;
};
inline void PrintTo(const Malformed& m, std::ostream* os) { *os << m.name; }

inline SpecDatagram with_float(SpecDatagram d, size_t item, size_t field, float v) {
  // field 0..2 position, 3..6 quaternion
  const size_t off = item * 32 + 4 + field * 4;
  Bytes f;
  bef(f, v);
  std::copy(f.begin(), f.end(), d.payload.begin() + static_cast<long>(off));
  return d;
}
inline SpecDatagram with_id(SpecDatagram d, size_t item, int32_t id) {
  Bytes f;
  be32(f, static_cast<uint32_t>(id));
  std::copy(f.begin(), f.end(), d.payload.begin() + static_cast<long>(item * 32));
  return d;
}
inline SpecDatagram typed(const char* id, Bytes payload, int items = 1) {
  SpecDatagram d;
  d.id = id;
  d.item_size = 0;
  d.item_count = items;
  d.payload = std::move(payload);
  return d;
}
inline Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }

inline std::vector<Malformed> malformed_cases() {
  const SpecDatagram good = quat_pose(10);
  std::vector<Malformed> v;
  auto add = [&](const char* name, Bytes b, DropReason r) { v.push_back({name, std::move(b), r}); };
  add("empty", {}, DropReason::too_short);
  {
    const Bytes g = good.bytes();
    add("23_bytes", Bytes(g.begin(), g.begin() + 23), DropReason::too_short);
  }
  {
    auto d = good;
    d.id = "MXTQ02";
    add("bad_magic", d.bytes(), DropReason::bad_magic);
    d.id = "MXTPG2";
    add("type_not_hex", d.bytes(), DropReason::bad_magic);
    d.id = std::string("MXTP\0\x02", 6);
    add("binary_type", d.bytes(), DropReason::bad_magic);
  }
  {
    auto b = good.bytes();
    b.pop_back();
    add("truncated_payload", b, DropReason::size_mismatch);
    b = good.bytes();
    b.push_back(0);
    add("trailing_byte", b, DropReason::size_mismatch);
    auto d = good;
    d.payload_size = 23 * 32 + 1;
    add("payload_size_too_big", d.bytes(), DropReason::size_mismatch);
    d.payload_size = 22 * 32;
    add("payload_size_too_small", d.bytes(), DropReason::size_mismatch);
    d.payload_size = 0xFFFF;
    add("payload_size_absurd", d.bytes(), DropReason::size_mismatch);
    SpecDatagram unknown;
    unknown.id = "MXTP7F";
    unknown.payload = Bytes(10, 0);
    unknown.payload_size = 11;
    add("unknown_type_size_mismatch", unknown.bytes(), DropReason::size_mismatch);
  }
  {
    auto d = good;
    d.item_count = 22;
    add("item_count_low", d.bytes(), DropReason::item_count_mismatch);
    d.item_count = 255;
    add("item_count_absurd", d.bytes(), DropReason::item_count_mismatch);
    d = good;
    d.payload = quat_items(1, 22);
    add("pose_missing_a_segment", d.bytes(), DropReason::item_count_mismatch);
    d.payload = {};
    d.item_count = 0;
    add("pose_empty", d.bytes(), DropReason::item_count_mismatch);
    d = good;
    d.payload = quat_items(1, 24);
    add("pose_more_items_than_segments", d.bytes(), DropReason::item_count_mismatch);
    d = good;
    d.payload.resize(d.payload.size() - 4);
    d.item_count = 23;
    add("item_not_multiple_of_32", d.bytes(), DropReason::item_count_mismatch);
  }
  {
    auto d = good;
    d.body = 22;
    add("body_count_22", d.bytes(), DropReason::bad_header_counts);
    d = good;
    d.props = 5;
    add("props_5", d.bytes(), DropReason::bad_header_counts);
    d = good;
    d.fingers = 20;
    add("fingers_20", d.bytes(), DropReason::bad_header_counts);
    d = good;
    d.body = 0;
    d.props = 1;
    add("legacy_header_with_props", d.bytes(), DropReason::bad_header_counts);
    d = good;
    d.body = 255;
    d.props = 255;
    d.fingers = 255;
    add("absurd_counts", d.bytes(), DropReason::bad_header_counts);
  }
  {
    auto d = good;
    d.character = 16;
    add("character_above_limit", d.bytes(), DropReason::bad_character);
    d.character = 255;
    add("character_255", d.bytes(), DropReason::bad_character);
  }
  add("segment_id_0", with_id(good, 0, 0).bytes(), DropReason::bad_segment_id);
  add("segment_id_negative", with_id(good, 3, -1).bytes(), DropReason::bad_segment_id);
  add("segment_id_24_without_props", with_id(good, 22, 24).bytes(), DropReason::bad_segment_id);
  add("segment_id_huge", with_id(good, 5, 0x7FFFFFFF).bytes(), DropReason::bad_segment_id);
  add("segment_id_repeated", with_id(good, 1, 1).bytes(), DropReason::bad_segment_id);
  add("position_nan", with_float(good, 4, 1, mvn_test::kNaN).bytes(), DropReason::non_finite);
  add("position_inf", with_float(good, 0, 2, -mvn_test::kInf).bytes(), DropReason::non_finite);
  add("quaternion_nan", with_float(good, 22, 3, mvn_test::kNaN).bytes(), DropReason::non_finite);
  add("quaternion_inf", with_float(good, 10, 6, mvn_test::kInf).bytes(), DropReason::non_finite);
  add("position_absurd", with_float(good, 2, 0, 1e9f).bytes(), DropReason::out_of_range);
  add("quaternion_zero",
      with_float(with_float(with_float(with_float(good, 7, 3, 0.f), 7, 4, 0.f), 7, 5, 0.f), 7, 6,
                 0.f)
          .bytes(),
      DropReason::out_of_range);
  add("quaternion_not_unit", with_float(good, 7, 3, 1.5f).bytes(), DropReason::out_of_range);
  {
    SpecDatagram e;
    e.id = "MXTP01";
    e.item_size = 28;
    for (int id = 1; id <= 23; ++id) {
      be32(e.payload, static_cast<uint32_t>(id));
      for (int k = 0; k < 6; ++k) bef(e.payload, id == 9 && k == 4 ? mvn_test::kNaN : 1.f);
    }
    add("euler_nan_angle", e.bytes(), DropReason::non_finite);
  }
  {
    SpecDatagram j;
    j.id = "MXTP20";
    j.item_size = 20;
    be32(j.payload, 0);  // point id 0: no segment
    be32(j.payload, 256 * 2 + 1);
    bef(j.payload, 0.f);
    bef(j.payload, 0.f);
    bef(j.payload, 0.f);
    add("joint_point_id_0", j.bytes(), DropReason::bad_segment_id);
  }
  {
    SpecDatagram p;
    p.id = "MXTP03";
    p.item_size = 16;
    be32(p.payload, 0xFFFFFFFF);
    bef(p.payload, 0.f);
    bef(p.payload, 0.f);
    bef(p.payload, 0.f);
    add("point_id_negative", p.bytes(), DropReason::bad_segment_id);
  }
  add("meta_line_without_colon", typed("MXTP12", text("name:x\nbroken line\n")).bytes(),
      DropReason::bad_payload);
  add("meta_empty_key", typed("MXTP12", text(":value\n")).bytes(), DropReason::bad_payload);
  add("meta_nul_byte", typed("MXTP12", Bytes{'n', ':', 0, '\n'}).bytes(), DropReason::bad_payload);
  {
    Bytes s = scaling_payload();
    s.pop_back();
    add("scaling_truncated", typed("MXTP13", s, 0).bytes(), DropReason::bad_payload);
    s = scaling_payload();
    s.push_back(0);
    add("scaling_trailing_bytes", typed("MXTP13", s, 0).bytes(), DropReason::bad_payload);
    Bytes huge;
    be32(huge, 1);
    be32(huge, 0x7FFFFFFF);  // string length far beyond the payload
    add("scaling_string_length_absurd", typed("MXTP13", huge, 0).bytes(), DropReason::bad_payload);
    Bytes neg;
    be32(neg, 1);
    be32(neg, 0xFFFFFFFF);  // negative string length
    add("scaling_string_length_negative", typed("MXTP13", neg, 0).bytes(), DropReason::bad_payload);
    Bytes many;
    be32(many, 100000);  // segment count far beyond anything real
    add("scaling_segment_count_absurd", typed("MXTP13", many, 0).bytes(), DropReason::bad_payload);
  }
  {
    Bytes c;
    bef(c, 1.f);
    bef(c, 2.f);
    bef(c, 3.f);
    c.push_back(0);
    add("com_13_bytes", typed("MXTP24", c).bytes(), DropReason::bad_payload);
    Bytes n;
    bef(n, mvn_test::kNaN);
    bef(n, 2.f);
    bef(n, 3.f);
    add("com_nan", typed("MXTP24", n).bytes(), DropReason::non_finite);
  }
  add("timecode_comma", typed("MXTP25", text("12:34:56,789")).bytes(), DropReason::bad_payload);
  add("timecode_11_bytes", typed("MXTP25", text("12:34:56.78")).bytes(), DropReason::bad_payload);
  add("timecode_minute_61", typed("MXTP25", text("12:61:56.789")).bytes(), DropReason::bad_payload);
  add("timecode_letters", typed("MXTP25", text("ab:cd:ef.ghi")).bytes(), DropReason::bad_payload);
  return v;
}

}  // namespace mimic::mvn_gateway
