// A check of a libtorch archive's bytes before libtorch reads them.
//
// policy.pt and checkpoint.pt are zip files of stored records, among them
// pickles (data.pkl). libtorch 1.13 trusts the sizes these carry: a corrupt
// or hostile file that claims a 4 GB string, or a pickle memo slot numbered in
// the billions, makes it allocate gigabytes (minutes under a sanitizer, an
// abort when the allocation fails there) before it refuses the file. This
// check refuses such files in microseconds: every zip entry must lie inside
// the file, and every stored pickle must be a well-formed opcode stream whose
// lengths stay inside the pickle and whose memo indices stay below its size
// (a pickle numbers its memo slots from 0, one per PUT of at least 2 bytes),
// and every TorchScript code record must be the plain class of typed
// attributes libtorch writes for an archive (anything else goes to libtorch's
// TorchScript parser, which a mutated record can crash), and every tensor
// storage a pickle references must be a known type on a record at least as
// long as the storage claims (libtorch builds the storage on the record
// whatever its length). It does not decide that a file is a policy or a
// checkpoint; libtorch and the readers after it do.
#pragma once

#include <string>
#include <string_view>

namespace recoil::learning {

// "" when nothing is wrong, else what is (for an error message).
std::string torch_archive_problem(std::string_view bytes);

}  // namespace recoil::learning
