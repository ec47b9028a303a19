#include "recoil/learning/archive_check.hpp"

#include <cstdint>
#include <cstring>
#include <string>

#include <zlib.h>

namespace recoil::learning {

namespace {

uint64_t little_endian(std::string_view bytes, size_t at, int size) {
  uint64_t value = 0;
  for (int k = size - 1; k >= 0; --k) value = (value << 8) | static_cast<uint8_t>(bytes[at + static_cast<size_t>(k)]);
  return value;
}

bool ends_with(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

// Walks a pickle's opcodes (protocols 0 to 5, as Python's pickletools lists
// them) up to STOP. "" when well formed in the sense of the header comment.
std::string pickle_problem(std::string_view pickle) {
  const size_t end = pickle.size();
  size_t at = 0;
  auto need = [&](uint64_t bytes) { return bytes <= end - at; };
  auto memo_index_ok = [&](uint64_t index) { return index < end; };
  auto skip_line = [&]() {
    const size_t newline = pickle.find('\n', at);
    if (newline == std::string_view::npos) return false;
    at = newline + 1;
    return true;
  };
  while (at < end) {
    const size_t opcode_at = at;
    const auto op = static_cast<uint8_t>(pickle[at++]);
    const auto where = [opcode_at] { return " at byte " + std::to_string(opcode_at); };
    switch (op) {
      case '.':  // STOP
        return "";
      case '(': case '0': case '1': case '2': case 'N': case 'Q': case 'R': case 'a': case 'b': case 'd':
      case '}': case 'e': case 'l': case ']': case 'o': case 's': case 't': case ')': case 'u':
      case 0x81: case 0x85: case 0x86: case 0x87: case 0x88: case 0x89: case 0x8f: case 0x90: case 0x91:
      case 0x92: case 0x93: case 0x94: case 0x97: case 0x98:
        break;  // no argument
      case 'K': case 'h': case 'q': case 0x80: case 0x82:
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        at += 1;
        break;
      case 'M': case 0x83:
        if (!need(2)) return "a pickle ends inside an opcode" + where();
        at += 2;
        break;
      case 'J': case 'j': case 0x84:
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        at += 4;
        break;
      case 'r': {  // LONG_BINPUT: a memo slot
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        const uint64_t index = little_endian(pickle, at, 4);
        if (!memo_index_ok(index))
          return "a pickle numbers a memo slot " + std::to_string(index) + where() + ", past its " + std::to_string(end) +
                 " bytes";
        at += 4;
        break;
      }
      case 'G':
        if (!need(8)) return "a pickle ends inside an opcode" + where();
        at += 8;
        break;
      case 'U': case 'C': case 0x8a: case 0x8c: {  // a 1-byte length, then that many bytes
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        const uint64_t length = static_cast<uint8_t>(pickle[at++]);
        if (!need(length)) return "a pickle claims " + std::to_string(length) + " bytes" + where() + ", past its end";
        at += length;
        break;
      }
      case 'T': case 'X': case 'B': case 0x8b: {  // a 4-byte length
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        const uint64_t length = little_endian(pickle, at, 4);
        at += 4;
        if ((op == 'T' || op == 0x8b) && length >= (uint64_t{1} << 31))
          return "a pickle claims a negative length" + where();
        if (!need(length)) return "a pickle claims " + std::to_string(length) + " bytes" + where() + ", past its end";
        at += length;
        break;
      }
      case 0x8d: case 0x8e: case 0x96: {  // an 8-byte length
        if (!need(8)) return "a pickle ends inside an opcode" + where();
        const uint64_t length = little_endian(pickle, at, 8);
        at += 8;
        if (!need(length)) return "a pickle claims " + std::to_string(length) + " bytes" + where() + ", past its end";
        at += length;
        break;
      }
      case 0x95: {  // FRAME: the length of the opcodes that follow
        if (!need(8)) return "a pickle ends inside an opcode" + where();
        const uint64_t length = little_endian(pickle, at, 8);
        at += 8;
        if (!need(length)) return "a pickle frame claims " + std::to_string(length) + " bytes" + where() + ", past its end";
        break;
      }
      case 'p': {  // PUT: a decimal memo slot on a line
        const size_t newline = pickle.find('\n', at);
        if (newline == std::string_view::npos) return "a pickle ends inside an opcode" + where();
        const std::string_view digits = pickle.substr(at, newline - at);
        if (digits.empty() || digits.size() > 19 || digits.find_first_not_of("0123456789") != std::string_view::npos)
          return "a pickle has a malformed memo slot" + where();
        if (!memo_index_ok(std::stoull(std::string(digits))))
          return "a pickle numbers a memo slot " + std::string(digits) + where() + ", past its " + std::to_string(end) +
                 " bytes";
        at = newline + 1;
        break;
      }
      case 'F': case 'I': case 'L': case 'P': case 'S': case 'V': case 'g':  // one line
        if (!skip_line()) return "a pickle ends inside an opcode" + where();
        break;
      case 'c': case 'i':  // two lines
        if (!skip_line() || !skip_line()) return "a pickle ends inside an opcode" + where();
        break;
      default:
        return "a pickle has an unknown opcode" + where();
    }
  }
  return "a pickle ends without its STOP opcode";
}


bool identifier_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// A type annotation as libtorch writes them for an archive's attributes:
// str, int, float, bool, Tensor, __torch__.<...>.Module, and List[...],
// Tuple[..., ...], Optional[...], Dict[..., ...] of those. Advances `at`.
bool parse_type(std::string_view text, size_t& at, int depth = 0) {
  if (depth > 8) return false;
  const size_t start = at;
  while (at < text.size() && (identifier_char(text[at]) || text[at] == '.')) ++at;
  const std::string_view name = text.substr(start, at - start);
  const bool generic = name == "List" || name == "Tuple" || name == "Optional" || name == "Dict";
  if (!generic) {
    const bool module_path = name.substr(0, 10) == "__torch__." && name.back() != '.' &&
                             name.find("..") == std::string_view::npos;
    return name == "str" || name == "int" || name == "float" || name == "bool" || name == "Tensor" || module_path;
  }
  if (at >= text.size() || text[at] != '[') return false;
  ++at;
  for (;;) {
    if (!parse_type(text, at, depth + 1)) return false;
    if (text.substr(at, 2) == ", ") {
      at += 2;
      continue;
    }
    if (at < text.size() && text[at] == ']') {
      ++at;
      return true;
    }
    return false;
  }
}

bool whole_type(std::string_view text) {
  size_t at = 0;
  return parse_type(text, at) && at == text.size();
}

// `[` then `"name", ` repeated, then `]`: libtorch's __parameters__ / __buffers__ lists.
bool name_list(std::string_view text) {
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') return false;
  std::string_view items = text.substr(1, text.size() - 2);
  while (!items.empty()) {
    if (items.front() != '"') return false;
    const size_t close = items.find('"', 1);
    if (close == std::string_view::npos || items.substr(close, 3) != "\", ") return false;
    for (char c : items.substr(1, close - 1))
      if (!identifier_char(c) && c != '.' && c != '/') return false;
    items.remove_prefix(close + 3);
  }
  return true;
}

// The TorchScript class libtorch writes for an archive's module (code/*.py):
// a class header, then only attribute lists and typed attributes. Anything
// else would be parsed by libtorch's TorchScript front end, which a mutated
// file can crash; a policy or checkpoint never needs it.
std::string code_problem(std::string_view code) {
  size_t line_number = 0;
  while (!code.empty()) {
    const size_t newline = code.find('\n');
    const std::string_view line = code.substr(0, newline);
    code.remove_prefix(newline == std::string_view::npos ? code.size() : newline + 1);
    ++line_number;
    bool ok = false;
    if (line_number == 1) {
      ok = line == "class Module(Module):";
    } else if (line.empty() || line == "  __annotations__ = []") {
      ok = true;
    } else if (line.substr(0, 19) == "  __parameters__ = ") {
      ok = name_list(line.substr(19));
    } else if (line.substr(0, 16) == "  __buffers__ = ") {
      ok = name_list(line.substr(16));
    } else if (line.substr(0, 19) == "  __annotations__[\"") {
      const size_t close = line.find("\"] = ", 19);
      ok = close != std::string_view::npos && line.substr(19, close - 19).find_first_of("\"\\") == std::string_view::npos &&
           whole_type(line.substr(close + 5));
    } else if (line.substr(0, 2) == "  ") {
      const size_t colon = line.find(" : ", 2);
      ok = colon != std::string_view::npos && colon > 2;
      for (size_t k = 2; ok && k < colon; ++k) ok = identifier_char(line[k]);
      ok = ok && whole_type(line.substr(colon + 3));
    }
    if (!ok) return "line " + std::to_string(line_number) + " is not an attribute declaration";
  }
  return "";
}

// A deflated record's bytes, at most `size` of them ("" and false if it does not inflate to exactly that).
bool inflate_record(std::string_view deflated, size_t size, std::string& out) {
  out.assign(size, '\0');
  z_stream stream{};
  if (inflateInit2(&stream, -MAX_WBITS) != Z_OK) return false;
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(deflated.data()));
  stream.avail_in = static_cast<uInt>(deflated.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(size);
  const int status = inflate(&stream, Z_FINISH);
  const bool whole = status == Z_STREAM_END && stream.total_out == size;
  inflateEnd(&stream);
  return whole;
}

}  // namespace

std::string torch_archive_problem(std::string_view bytes) {
  constexpr size_t kEndRecord = 22, kCentralHeader = 46, kLocalHeader = 30;
  const size_t size = bytes.size();
  if (size < kEndRecord) return "too short for a zip archive";
  // The end-of-central-directory record: the last one, before a comment of at most 65 535 bytes.
  size_t end_record = std::string_view::npos;
  const size_t lowest = size - kEndRecord > 65535 ? size - kEndRecord - 65535 : 0;
  for (size_t at = size - kEndRecord + 1; at-- > lowest;)
    if (std::memcmp(bytes.data() + at, "PK\x05\x06", 4) == 0) {
      end_record = at;
      break;
    }
  if (end_record == std::string_view::npos) return "no zip end record";
  const uint64_t entries = little_endian(bytes, end_record + 10, 2);
  const uint64_t directory_size = little_endian(bytes, end_record + 12, 4);
  const uint64_t directory_at = little_endian(bytes, end_record + 16, 4);
  // Sizes past 32 bits live in zip64 records: such a file is far larger than a policy or checkpoint; left to libtorch.
  if (entries == 0xFFFF || directory_size == 0xFFFFFFFF || directory_at == 0xFFFFFFFF) return "";
  if (directory_at > end_record || directory_size > end_record - directory_at)
    return "the zip directory lies outside the file";

  size_t at = static_cast<size_t>(directory_at);
  const size_t directory_end = static_cast<size_t>(directory_at + directory_size);
  for (uint64_t entry = 0; entry < entries; ++entry) {
    if (directory_end - at < kCentralHeader || std::memcmp(bytes.data() + at, "PK\x01\x02", 4) != 0)
      return "zip directory entry " + std::to_string(entry) + " is malformed";
    const uint64_t method = little_endian(bytes, at + 10, 2);
    const uint64_t stored_size = little_endian(bytes, at + 20, 4);
    const uint64_t full_size = little_endian(bytes, at + 24, 4);
    const size_t name_length = little_endian(bytes, at + 28, 2);
    const size_t extra_length = little_endian(bytes, at + 30, 2), comment_length = little_endian(bytes, at + 32, 2);
    const uint64_t local_at = little_endian(bytes, at + 42, 4);
    if (directory_end - at - kCentralHeader < name_length + extra_length + comment_length)
      return "zip directory entry " + std::to_string(entry) + " is malformed";
    const std::string_view name = bytes.substr(at + kCentralHeader, name_length);
    at += kCentralHeader + name_length + extra_length + comment_length;
    if (stored_size == 0xFFFFFFFF || full_size == 0xFFFFFFFF || local_at == 0xFFFFFFFF) return "";  // zip64 again
    const std::string record = "zip entry '" + std::string(name) + "'";
    // Deflate shrinks by at most ~1032:1; stored records are as long as they say.
    if (stored_size > size || full_size > (method == 0 ? stored_size : 1032 * stored_size + 1024))
      return record + " claims " + std::to_string(full_size) + " bytes, more than the file can hold";
    if (local_at > size || size - local_at < kLocalHeader || std::memcmp(bytes.data() + local_at, "PK\x03\x04", 4) != 0)
      return record + " has no local header where the directory says";
    const size_t data_at = static_cast<size_t>(local_at) + kLocalHeader + little_endian(bytes, local_at + 26, 2) +
                           little_endian(bytes, local_at + 28, 2);
    if (data_at > size || size - data_at < stored_size) return record + " runs past the end of the file";
    const std::string_view data = bytes.substr(data_at, static_cast<size_t>(stored_size));
    if (method == 0 && ends_with(name, ".pkl")) {
      const std::string problem = pickle_problem(data);
      if (!problem.empty()) return record + ": " + problem;
    }
    if (name.find("/code/") != std::string_view::npos && ends_with(name, ".py")) {
      constexpr uint64_t kLargestCode = 1 << 20;  // a class of attributes: a few kB even for a checkpoint
      if (full_size > kLargestCode) return record + ": " + std::to_string(full_size) + " bytes of code";
      std::string inflated;
      if (method != 0 && (method != 8 || !inflate_record(data, static_cast<size_t>(full_size), inflated)))
        return record + " does not decompress to its size";
      const std::string problem = code_problem(method == 0 ? data : std::string_view(inflated));
      if (!problem.empty()) return record + ": " + problem;
    }
  }
  return "";
}

}  // namespace recoil::learning
