#include "pickle_walk.hpp"

#include <cstring>
#include <map>

namespace recoil::learning::archive {

uint64_t little_endian(std::string_view bytes, size_t at, int size) {
  uint64_t value = 0;
  for (int k = size - 1; k >= 0; --k) value = (value << 8) | static_cast<uint8_t>(bytes[at + static_cast<size_t>(k)]);
  return value;
}

namespace {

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

}  // namespace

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

}  // namespace recoil::learning::archive
