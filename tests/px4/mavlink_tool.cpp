// TEST TOOL: recoil's MAVLink codec on the command line, for the cross-checks
// against node-mavlink (tools/px4/mavlink_crosscheck.mjs).
//   mavlink_tool samples      one JSON line per known message: its frame (hex) and field values
//   mavlink_tool decode HEX   one JSON line per item the parser finds in the bytes
#include <cstdio>
#include <string>

#include "recoil/px4/mavlink.hpp"

namespace mav = recoil::px4::mavlink;

namespace {

std::string hex(const std::vector<uint8_t>& bytes) {
  std::string out;
  char two[3];
  for (uint8_t b : bytes) {
    std::snprintf(two, sizeof two, "%02x", b);
    out += two;
  }
  return out;
}

std::string fields_json(const mav::Message& m) {
  std::string out = "{";
  const auto& values = m.values();
  size_t at = 0;
  for (const auto& field : m.def().fields) {
    if (out.size() > 1) out += ",";
    out += '"';
    out += field.name;
    out += "\":";
    if (field.type == mav::FieldType::ch) {
      out += '"';
      out += m.text(field.name);
      out += '"';
      at += field.array_length;
      continue;
    }
    out += "[";
    for (size_t k = 0; k < field.array_length; ++k, ++at) {
      char number[32];
      std::snprintf(number, sizeof number, "%.17g", values[at]);
      if (k) out += ',';
      out += number;
    }
    out += "]";
  }
  return out + "}";
}

// Deterministic values across each type's range: negatives, fractions, large integers.
double sample_value(const mav::FieldDef& field, size_t k) {
  switch (field.type) {
    case mav::FieldType::f32: return static_cast<float>(-3.25 + 1.7 * static_cast<double>(k));
    case mav::FieldType::f64: return -1.0 / 3.0 + static_cast<double>(k);
    case mav::FieldType::i8: return -100 + static_cast<double>(k);
    case mav::FieldType::i16: return -30000 + 7 * static_cast<double>(k);
    case mav::FieldType::i32: return -2000000000 + 3 * static_cast<double>(k);
    case mav::FieldType::i64: return -4000000000000 + static_cast<double>(k);
    case mav::FieldType::u8: return 200 + static_cast<double>(k % 50);
    case mav::FieldType::u16: return 60000 + static_cast<double>(k);
    case mav::FieldType::u32: return 4000000000.0 + static_cast<double>(k);
    case mav::FieldType::u64: return 9007199254740000.0 + static_cast<double>(k);
    case mav::FieldType::ch: return 0;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "samples") {
    uint8_t sequence = 0;
    for (const auto& def : mav::messages()) {
      mav::Message m(def);
      size_t k = 0;
      for (const auto& field : def.fields) {
        if (field.type == mav::FieldType::ch) {
          m.set_text(field.name, "RCL_WARN");
          continue;
        }
        for (size_t i = 0; i < field.array_length; ++i) m.set(field.name, sample_value(field, k++), i);
      }
      std::printf("{\"name\":\"%s\",\"id\":%u,\"hex\":\"%s\",\"fields\":%s}\n", def.name, def.id,
                  hex(mav::encode_frame(m, {sequence++, 1, 1})).c_str(), fields_json(m).c_str());
    }
    return 0;
  }
  if (mode == "decode" && argc == 3) {
    const std::string text = argv[2];
    std::vector<uint8_t> bytes;
    for (size_t i = 0; i + 1 < text.size(); i += 2) bytes.push_back(static_cast<uint8_t>(std::stoul(text.substr(i, 2), nullptr, 16)));
    mav::FrameParser parser;
    parser.feed(bytes);
    while (auto r = parser.next()) {
      std::printf("{\"kind\":\"%s\",\"id\":%u,\"signed\":%s,\"sequence\":%u", std::string(mav::kind_name(r->kind)).c_str(),
                  r->message_id, r->is_signed ? "true" : "false", r->header.sequence);
      if (r->message) std::printf(",\"name\":\"%s\",\"fields\":%s", r->message->def().name, fields_json(*r->message).c_str());
      std::printf("}\n");
    }
    return 0;
  }
  std::fprintf(stderr, "usage: mavlink_tool samples | decode HEX\n");
  return 1;
}
