#pragma once
// Text for an XML attribute value or element: & < > " escaped. The XML mimic writes itself
// (Cyclone's domain configuration, MJCF models, DDS-Security governance and permissions).
#include <string>

namespace mimic {

inline std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace mimic
