// The pickle of a torch archive walked opcode by opcode, for
// archive_check.cpp (recoil/learning/archive_check.hpp says why): the
// storages it references, or what is wrong with it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace recoil::learning::archive {

// The `size` bytes at `at`, little-endian (zip and pickle alike).
uint64_t little_endian(std::string_view bytes, size_t at, int size);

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

// Walks a pickle's opcodes (protocols 0 to 5, as Python's pickletools lists
// them) up to STOP. "" when well formed in the sense of the header comment.
// Every storage it references goes to `storages`.
std::string pickle_problem(std::string_view pickle, std::vector<StorageReference>& storages);

}  // namespace recoil::learning::archive
