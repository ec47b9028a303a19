#include "recoil/learning/archive_check.hpp"

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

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

// A tensor's storage as a pickle names it: BINPERSID on the tuple
// ("storage", torch.<Type>Storage, key, location, numel). libtorch 1.13 reads
// the record <pickle's stem>/<key> and makes a storage of numel elements on
// it whatever the record's length (found by tests/fuzz: a key changed to a
// shorter record's made the reader read past it).
struct StorageReference {
  std::string key;
  uint64_t bytes = 0;  // numel × the element size
  size_t opcode_at = 0;
};

// What the pickle's stack holds, as far as a storage tuple needs: strings,
// integers and globals by value, small tuples of those by their elements,
// everything else as "other".
struct PickleItem {
  enum class Kind { other, mark, text, integer, global, tuple } kind = Kind::other;
  std::string text;
  int64_t number = 0;
  std::vector<PickleItem> elements;  // a tuple of at most 5 scalars
};

// Bytes per element of torch.<Type>Storage; 0 for a type this reader does not know.
uint64_t storage_element_bytes(const std::string& global) {
  static const std::map<std::string, uint64_t> sizes = {
      {"torch FloatStorage", 4}, {"torch DoubleStorage", 8}, {"torch HalfStorage", 2}, {"torch BFloat16Storage", 2},
      {"torch LongStorage", 8},  {"torch IntStorage", 4},    {"torch ShortStorage", 2}, {"torch CharStorage", 1},
      {"torch ByteStorage", 1},  {"torch BoolStorage", 1},   {"torch ComplexFloatStorage", 8},
      {"torch ComplexDoubleStorage", 16}};
  const auto it = sizes.find(global);
  return it == sizes.end() ? 0 : it->second;
}

// Walks a pickle's opcodes (protocols 0 to 5, as Python's pickletools lists
// them) up to STOP. "" when well formed in the sense of the header comment.
// Every storage it references goes to `storages`.
std::string pickle_problem(std::string_view pickle, std::vector<StorageReference>& storages) {
  using Kind = PickleItem::Kind;
  std::vector<PickleItem> stack;
  std::map<uint64_t, PickleItem> memo;
  std::string stack_problem;
  auto push = [&](PickleItem item) { stack.push_back(std::move(item)); };
  auto push_other = [&] { stack.emplace_back(); };
  auto pop = [&](size_t n) {
    if (stack.size() < n) return false;
    stack.resize(stack.size() - n);
    return true;
  };
  // Removes the items above the topmost mark, and the mark; returns them (empty and false without a mark).
  auto pop_to_mark = [&](std::vector<PickleItem>& items) {
    for (size_t i = stack.size(); i-- > 0;)
      if (stack[i].kind == Kind::mark) {
        items.assign(std::make_move_iterator(stack.begin() + static_cast<std::ptrdiff_t>(i) + 1),
                     std::make_move_iterator(stack.end()));
        stack.resize(i);
        return true;
      }
    return false;
  };
  auto make_tuple = [](std::vector<PickleItem> items) {
    PickleItem tuple;
    tuple.kind = Kind::tuple;
    for (const PickleItem& e : items)
      if (e.kind != Kind::text && e.kind != Kind::integer && e.kind != Kind::global) tuple.kind = Kind::other;
    if (items.size() > 5) tuple.kind = Kind::other;
    if (tuple.kind == Kind::tuple) tuple.elements = std::move(items);
    return tuple;
  };
  auto text_item = [](std::string_view bytes) {
    PickleItem item;
    if (bytes.size() <= 256) item.kind = Kind::text, item.text = std::string(bytes);
    return item;
  };
  auto integer_item = [](int64_t value) {
    PickleItem item;
    item.kind = Kind::integer;
    item.number = value;
    return item;
  };
  auto memo_get = [&](uint64_t index) {
    const auto it = memo.find(index);
    if (it == memo.end()) return false;
    stack.push_back(it->second);
    return true;
  };
  auto memo_put = [&](uint64_t index) {
    if (stack.empty() || stack.back().kind == Kind::mark) return false;
    memo[index] = stack.back();
    return true;
  };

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
  std::vector<PickleItem> items;
  while (at < end) {
    const size_t opcode_at = at;
    const auto op = static_cast<uint8_t>(pickle[at++]);
    const auto where = [opcode_at] { return " at byte " + std::to_string(opcode_at); };
    const std::string underflow = "a pickle takes more from its stack than it holds";
    switch (op) {
      case '.':  // STOP
        return "";
      // No argument; what each does to the stack.
      case '(': {  // MARK
        PickleItem mark;
        mark.kind = Kind::mark;
        push(std::move(mark));
        break;
      }
      case 'N': case 0x88: case 0x89: case ']': case '}': case 0x8f: case 0x97:  // None, True, False, [], {}, set(), buffer
        push_other();
        break;
      case ')':  // EMPTY_TUPLE
        push(make_tuple({}));
        break;
      case '0':  // POP
        if (!pop(1)) return underflow + where();
        break;
      case '2':  // DUP
        if (stack.empty()) return underflow + where();
        push(stack.back());
        break;
      case '1': case 'e': case 'u': case 0x90:  // POP_MARK, APPENDS, SETITEMS, ADDITEMS
        if (!pop_to_mark(items)) return underflow + where();
        break;
      case 'l': case 'd': case 0x91: case 'o':  // LIST, DICT, FROZENSET, OBJ
        if (!pop_to_mark(items)) return underflow + where();
        push_other();
        break;
      case 't':  // TUPLE
        if (!pop_to_mark(items)) return underflow + where();
        push(make_tuple(std::move(items)));
        break;
      case 0x85: case 0x86: case 0x87: {  // TUPLE1, TUPLE2, TUPLE3
        const size_t n = op - 0x84u;
        if (stack.size() < n) return underflow + where();
        std::vector<PickleItem> elements(std::make_move_iterator(stack.end() - static_cast<std::ptrdiff_t>(n)),
                                         std::make_move_iterator(stack.end()));
        pop(n);
        push(make_tuple(std::move(elements)));
        break;
      }
      case 'a': case 'b':  // APPEND, BUILD
        if (!pop(1)) return underflow + where();
        break;
      case 's':  // SETITEM
        if (!pop(2)) return underflow + where();
        break;
      case 'R': case 0x81: case 0x93: {  // REDUCE, NEWOBJ, STACK_GLOBAL
        if (!pop(2)) return underflow + where();
        push_other();
        break;
      }
      case 0x92:  // NEWOBJ_EX
        if (!pop(3)) return underflow + where();
        push_other();
        break;
      case 0x94:  // MEMOIZE
        if (!memo_put(memo.size())) return underflow + where();
        break;
      case 0x98:  // READONLY_BUFFER
        break;
      case 'Q': {  // BINPERSID: a storage
        if (stack.empty()) return underflow + where();
        const PickleItem id = std::move(stack.back());
        stack.pop_back();
        const auto& e = id.elements;
        const bool storage = id.kind == Kind::tuple && e.size() == 5 && e[0].kind == Kind::text &&
                             e[0].text == "storage" && e[1].kind == Kind::global && e[2].kind == Kind::text &&
                             e[3].kind == Kind::text && e[4].kind == Kind::integer && e[4].number >= 0;
        const uint64_t element = storage ? storage_element_bytes(e[1].text) : 0;
        if (element == 0) return "a pickle references a storage this reader does not know" + where();
        const auto numel = static_cast<uint64_t>(e[4].number);
        if (numel > (uint64_t{1} << 40)) return "a pickle claims a storage of " + std::to_string(numel) + " elements" + where();
        storages.push_back({e[2].text, numel * element, opcode_at});
        push_other();
        break;
      }
      // One byte of argument.
      case 'K':  // BININT1
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        push(integer_item(static_cast<uint8_t>(pickle[at])));
        at += 1;
        break;
      case 'h':  // BINGET
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        if (!memo_get(static_cast<uint8_t>(pickle[at]))) return "a pickle reads an empty memo slot" + where();
        at += 1;
        break;
      case 'q':  // BINPUT
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        if (!memo_put(static_cast<uint8_t>(pickle[at]))) return underflow + where();
        at += 1;
        break;
      case 0x80:  // PROTO
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        at += 1;
        break;
      case 0x82:  // EXT1
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        at += 1;
        push_other();
        break;
      case 'M':  // BININT2
        if (!need(2)) return "a pickle ends inside an opcode" + where();
        push(integer_item(static_cast<int64_t>(little_endian(pickle, at, 2))));
        at += 2;
        break;
      case 0x83:  // EXT2
        if (!need(2)) return "a pickle ends inside an opcode" + where();
        at += 2;
        push_other();
        break;
      case 'J':  // BININT (signed)
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        push(integer_item(static_cast<int32_t>(static_cast<uint32_t>(little_endian(pickle, at, 4)))));
        at += 4;
        break;
      case 'j':  // LONG_BINGET
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        if (!memo_get(little_endian(pickle, at, 4))) return "a pickle reads an empty memo slot" + where();
        at += 4;
        break;
      case 0x84:  // EXT4
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        at += 4;
        push_other();
        break;
      case 'r': {  // LONG_BINPUT: a memo slot
        if (!need(4)) return "a pickle ends inside an opcode" + where();
        const uint64_t index = little_endian(pickle, at, 4);
        if (!memo_index_ok(index))
          return "a pickle numbers a memo slot " + std::to_string(index) + where() + ", past its " + std::to_string(end) +
                 " bytes";
        if (!memo_put(index)) return underflow + where();
        at += 4;
        break;
      }
      case 'G':  // BINFLOAT
        if (!need(8)) return "a pickle ends inside an opcode" + where();
        at += 8;
        push_other();
        break;
      case 'U': case 'C': case 0x8a: case 0x8c: {  // a 1-byte length, then that many bytes
        if (!need(1)) return "a pickle ends inside an opcode" + where();
        const uint64_t length = static_cast<uint8_t>(pickle[at++]);
        if (!need(length)) return "a pickle claims " + std::to_string(length) + " bytes" + where() + ", past its end";
        const std::string_view value = pickle.substr(at, static_cast<size_t>(length));
        if (op == 0x8a) {  // LONG1: a little-endian two's-complement integer
          if (length > 8) {
            push_other();
          } else {
            uint64_t bits = length ? little_endian(pickle, at, static_cast<int>(length)) : 0;
            if (length > 0 && length < 8 && (bits >> (8 * length - 1)) & 1) bits |= ~uint64_t{0} << (8 * length);
            push(integer_item(static_cast<int64_t>(bits)));
          }
        } else {
          push(text_item(value));
        }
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
        if (op == 0x8b)
          push_other();  // LONG4
        else
          push(text_item(pickle.substr(at, static_cast<size_t>(length))));
        at += length;
        break;
      }
      case 0x8d: case 0x8e: case 0x96: {  // an 8-byte length
        if (!need(8)) return "a pickle ends inside an opcode" + where();
        const uint64_t length = little_endian(pickle, at, 8);
        at += 8;
        if (!need(length)) return "a pickle claims " + std::to_string(length) + " bytes" + where() + ", past its end";
        push(text_item(pickle.substr(at, static_cast<size_t>(length))));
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
      case 'p': case 'g': {  // PUT, GET: a decimal memo slot on a line
        const size_t newline = pickle.find('\n', at);
        if (newline == std::string_view::npos) return "a pickle ends inside an opcode" + where();
        const std::string_view digits = pickle.substr(at, newline - at);
        if (digits.empty() || digits.size() > 19 || digits.find_first_not_of("0123456789") != std::string_view::npos)
          return "a pickle has a malformed memo slot" + where();
        const uint64_t index = std::stoull(std::string(digits));
        if (!memo_index_ok(index))
          return "a pickle numbers a memo slot " + std::string(digits) + where() + ", past its " + std::to_string(end) +
                 " bytes";
        if (op == 'p' ? !memo_put(index) : !memo_get(index))
          return (op == 'p' ? underflow : std::string("a pickle reads an empty memo slot")) + where();
        at = newline + 1;
        break;
      }
      case 'F': case 'I': case 'L': case 'P': case 'S': case 'V':  // one line
        if (!skip_line()) return "a pickle ends inside an opcode" + where();
        push_other();
        break;
      case 'c': {  // GLOBAL: module and name, each on a line
        const size_t module_end = pickle.find('\n', at);
        const size_t name_end = module_end == std::string_view::npos ? module_end : pickle.find('\n', module_end + 1);
        if (name_end == std::string_view::npos) return "a pickle ends inside an opcode" + where();
        PickleItem global;
        global.kind = Kind::global;
        if (name_end - at <= 256)
          global.text = std::string(pickle.substr(at, module_end - at)) + " " +
                        std::string(pickle.substr(module_end + 1, name_end - module_end - 1));
        push(std::move(global));
        at = name_end + 1;
        break;
      }
      case 'i':  // INST: two lines, then the arguments down to a mark
        if (!skip_line() || !skip_line()) return "a pickle ends inside an opcode" + where();
        if (!pop_to_mark(items)) return underflow + where();
        push_other();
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
