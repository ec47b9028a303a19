#include "recoil/learning/archive_check.hpp"

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <zlib.h>

#include "pickle_walk.hpp"

namespace recoil::learning {

using archive::little_endian;
using archive::pickle_problem;
using archive::StorageReference;

namespace {

bool ends_with(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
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
  std::map<std::string, uint64_t> records;  // name: uncompressed bytes
  struct Referenced {
    std::string pickle, record;
    StorageReference storage;
  };
  std::vector<Referenced> referenced;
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
    records[std::string(name)] = full_size;
    if (method == 0 && ends_with(name, ".pkl")) {
      std::vector<StorageReference> storages;
      const std::string problem = pickle_problem(data, storages);
      if (!problem.empty()) return record + ": " + problem;
      const std::string folder(name.substr(0, name.size() - 4));  // archive/data.pkl: archive/data/<key>
      for (StorageReference& storage : storages) referenced.push_back({record, folder + "/" + storage.key, storage});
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
  // Every storage a pickle references must be a record at least as long as it claims.
  for (const Referenced& r : referenced) {
    const auto it = records.find(r.record);
    if (it == records.end())
      return r.pickle + ": the storage at byte " + std::to_string(r.storage.opcode_at) + " names no record ('" +
             r.record + "')";
    if (it->second < r.storage.bytes)
      return r.pickle + ": the storage at byte " + std::to_string(r.storage.opcode_at) + " claims " +
             std::to_string(r.storage.bytes) + " bytes of '" + r.record + "', which holds " +
             std::to_string(it->second);
  }
  return "";
}

}  // namespace recoil::learning
