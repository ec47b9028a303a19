// torch_archive_problem: the check of a libtorch archive's bytes before
// libtorch reads them (archive_check.hpp). Sound archives pass (every shipped
// policy file, and small archives built here), and each kind of lie a corrupt
// file can tell is named: a memo slot or a length past the pickle's end, an
// unknown opcode, a pickle without STOP, a record larger than the file, a
// missing end record, code that is not libtorch's class of attributes. The
// fuzzer's findings that made libtorch allocate 4 GB and 27 GB, or crash in
// its TorchScript parser, are refused here in microseconds.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "recoil/learning/archive_check.hpp"

namespace recoil::learning {
namespace {

void put(std::string& out, uint64_t value, int bytes) {
  for (int k = 0; k < bytes; ++k) out.push_back(static_cast<char>((value >> (8 * k)) & 0xff));
}

// A zip with one stored entry, as libtorch writes them (CRC left 0: unchecked here).
// `claimed_size`: the size the directory states (default: the true one).
std::string stored_zip(const std::string& name, const std::string& data, uint64_t claimed_size = UINT64_MAX) {
  const uint64_t size = claimed_size == UINT64_MAX ? data.size() : claimed_size;
  std::string zip;
  put(zip, 0x04034b50, 4);
  put(zip, 20, 2), put(zip, 0, 2), put(zip, 0, 2), put(zip, 0, 4), put(zip, 0, 4);
  put(zip, size, 4), put(zip, size, 4), put(zip, name.size(), 2), put(zip, 0, 2);
  zip += name + data;
  const size_t directory_at = zip.size();
  put(zip, 0x02014b50, 4);
  put(zip, 20, 2), put(zip, 20, 2), put(zip, 0, 2), put(zip, 0, 2), put(zip, 0, 4), put(zip, 0, 4);
  put(zip, size, 4), put(zip, size, 4), put(zip, name.size(), 2), put(zip, 0, 2), put(zip, 0, 2);
  put(zip, 0, 2), put(zip, 0, 2), put(zip, 0, 4), put(zip, 0, 4);
  zip += name;
  const size_t directory_size = zip.size() - directory_at;
  put(zip, 0x06054b50, 4);
  put(zip, 0, 2), put(zip, 0, 2), put(zip, 1, 2), put(zip, 1, 2);
  put(zip, directory_size, 4), put(zip, directory_at, 4), put(zip, 0, 2);
  return zip;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(ArchiveCheck, EveryShippedPolicyFilePasses) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(RECOIL_SOURCE_DIR) + "/scenarios/policies"))
    if (entry.path().extension() == ".pt") {
      EXPECT_EQ(torch_archive_problem(read_file(entry.path().string())), "") << entry.path();
      ++files;
    }
  EXPECT_GE(files, 6);
}

TEST(ArchiveCheck, ASmallSoundPicklePasses) {
  // PROTO 2, EMPTY_DICT, BINPUT 0, BINUNICODE "format", LONG_BINPUT 1, SHORT_BINUNICODE "x", SETITEM, STOP
  std::string pickle = "\x80\x02}q";
  pickle += '\0';
  pickle += "X";
  put(pickle, 6, 4);
  pickle += "formatr";
  put(pickle, 1, 4);
  pickle += "\x8c\x01xs.";
  EXPECT_EQ(torch_archive_problem(stored_zip("archive/data.pkl", pickle)), "");
  EXPECT_EQ(torch_archive_problem(stored_zip("archive/data/0", std::string(64, '\xff'))), "")
      << "only pickles are walked";
}

TEST(ArchiveCheck, EachLieIsNamed) {
  auto problem = [](const std::string& pickle) { return torch_archive_problem(stored_zip("archive/data.pkl", pickle)); };
  std::string memo = "\x80\x02)r";
  put(memo, 1701734753, 4);
  memo += ".";
  EXPECT_NE(problem(memo).find("memo slot 1701734753"), std::string::npos) << problem(memo);
  EXPECT_NE(problem("\x80\x02)p99999\n.").find("memo slot 99999"), std::string::npos);
  std::string length = "\x80\x02X";
  put(length, 4294967293u, 4);
  length += "abc.";
  EXPECT_NE(problem(length).find("claims 4294967293 bytes"), std::string::npos) << problem(length);
  EXPECT_NE(problem("\x80\x02\xff.").find("unknown opcode at byte 2"), std::string::npos);
  EXPECT_NE(problem("\x80\x02}").find("without its STOP"), std::string::npos);
  EXPECT_NE(problem("\x80").find("ends inside an opcode"), std::string::npos);
  EXPECT_NE(problem("ctorch\nModule").find("ends inside an opcode"), std::string::npos);

  const std::string claims = torch_archive_problem(stored_zip("archive/data/0", "abcd", 27'000'000'000ull % (1ull << 32)));
  EXPECT_NE(claims.find("more than the file can hold"), std::string::npos) << claims;
  const std::string zip = stored_zip("archive/data.pkl", "\x80\x02}.");
  EXPECT_EQ(torch_archive_problem(zip.substr(0, zip.size() - 22)), "no zip end record");
  EXPECT_EQ(torch_archive_problem("PK"), "too short for a zip archive");
}

TEST(ArchiveCheck, CodeRecordsMustBeLibtorchsClassOfAttributes) {
  const std::string sound =
      "class Module(Module):\n  __parameters__ = [\"weight0\", \"bias0\", ]\n  __buffers__ = []\n"
      "  format : str\n  hidden_sizes : List[int]\n  gains : Tuple[float, float]\n  weight0 : Tensor\n"
      "  actor : __torch__.___torch_mangle_0.Module\n  __annotations__ = []\n"
      "  __annotations__[\"params/3\"] = str\n";
  EXPECT_EQ(torch_archive_problem(stored_zip("archive/code/__torch__.py", sound)), "");
  for (const std::string& bad : {std::string("class Module(Module):\n  x = 3\n"),
                                 std::string("class Module(Module):\n  def forward(self):\n    pass\n"),
                                 std::string("class Module(Module):\n  format : Final[str]\n"),
                                 std::string("class Other(Module):\n"),
                                 std::string("class Module(Module):\n  __parameters__ = [weight0, ]\n")}) {
    const std::string problem = torch_archive_problem(stored_zip("archive/code/__torch__.py", bad));
    EXPECT_NE(problem.find("is not an attribute declaration"), std::string::npos) << bad << " -> " << problem;
  }
  EXPECT_NE(torch_archive_problem(stored_zip("archive/code/__torch__.py", std::string(2 << 20, ' '))).find("bytes of code"),
            std::string::npos);
}

// A storage reference (BINPERSID on ("storage", torch.FloatStorage, key,
// location, numel)) must name a record at least numel × 4 bytes long.
TEST(ArchiveCheck, AStorageMustFitItsRecord) {
  // MARK, "storage", GLOBAL torch FloatStorage, "0", "cpu", BININT1 n, TUPLE, BINPERSID, STOP
  auto pickle = [](uint8_t numel, const std::string& key) {
    std::string p = "\x80\x02(X";
    put(p, 7, 4);
    p += "storagectorch\nFloatStorage\nX";
    put(p, key.size(), 4);
    p += key + "X";
    put(p, 3, 4);
    p += "cpuK";
    p.push_back(static_cast<char>(numel));
    p += "tQ.";
    return p;
  };
  // Two stored entries: the pickle and a 16-byte record archive/data/0.
  auto archive = [](const std::string& pkl) {
    // stored_zip holds one entry; build the two-entry zip from two one-entry zips' parts.
    const std::string a = stored_zip("archive/data.pkl", pkl), b = stored_zip("archive/data/0", std::string(16, '\0'));
    auto local = [](const std::string& zip, const std::string& name, size_t data) { return zip.substr(0, 30 + name.size() + data); };
    auto central = [](const std::string& zip, size_t local_size) { return zip.substr(local_size, zip.size() - 22 - local_size); };
    const std::string la = local(a, "archive/data.pkl", pkl.size()), lb = local(b, "archive/data/0", 16);
    std::string ca = central(a, la.size()), cb = central(b, lb.size());
    const uint32_t offset_b = static_cast<uint32_t>(la.size());
    for (int k = 0; k < 4; ++k) cb[42 + k] = static_cast<char>((offset_b >> (8 * k)) & 0xff);
    std::string zip = la + lb;
    const size_t directory_at = zip.size();
    zip += ca + cb;
    put(zip, 0x06054b50, 4);
    put(zip, 0, 2), put(zip, 0, 2), put(zip, 2, 2), put(zip, 2, 2);
    put(zip, ca.size() + cb.size(), 4), put(zip, directory_at, 4), put(zip, 0, 2);
    return zip;
  };
  EXPECT_EQ(torch_archive_problem(archive(pickle(4, "0"))), "") << "4 floats in 16 bytes";
  const std::string five = torch_archive_problem(archive(pickle(5, "0")));
  EXPECT_NE(five.find("claims 20 bytes of 'archive/data/0', which holds 16"), std::string::npos) << five;
  const std::string missing = torch_archive_problem(archive(pickle(1, "7")));
  EXPECT_NE(missing.find("names no record ('archive/data/7')"), std::string::npos) << missing;
  std::string other = pickle(1, "0");
  other.replace(other.find("FloatStorage"), 12, "WeirdStorage");
  EXPECT_NE(torch_archive_problem(archive(other)).find("a storage this reader does not know"), std::string::npos);
}

// The fuzzer's findings in libtorch (first byte 0: a policy file's bytes follow; 1: a checkpoint's).
TEST(ArchiveCheck, TheFuzzersLibtorchFindingsAreRefused) {
  const std::string folder = std::string(RECOIL_SOURCE_DIR) + "/tests/fuzz/regressions/policy_file_readers/";
  for (const auto& [file, expected] : std::vector<std::pair<std::string, std::string>>{
           {"unpickler-memo-slot-1701734753", "memo slot 1701734753"},
           {"unpickler-4gb-length-field", "claims 4294967293 bytes"},
           {"unpickler-4gb-length-field-2", "claims 4294967295 bytes"},
           {"script-type-parser-segv", "no local header"},
           {"checkpoint-script-type-parser-segv", "is not an attribute declaration"},
           // A storage key changed to a shorter record's: libtorch made a storage of 304 floats on 152 bytes.
           {"storage-claims-more-than-its-record", "claims 1216 bytes of 'archive/data/1', which holds 152"}}) {
    const std::string bytes = read_file(folder + file);
    ASSERT_FALSE(bytes.empty()) << file;
    ASSERT_TRUE(bytes[0] == '\0' || bytes[0] == '\1') << file << " is not a policy-file or checkpoint input";
    const std::string problem = torch_archive_problem(std::string_view(bytes).substr(1));
    EXPECT_NE(problem.find(expected), std::string::npos) << file << ": " << problem;
  }
}

}  // namespace
}  // namespace recoil::learning
