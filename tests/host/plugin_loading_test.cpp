// Opening plugin libraries: the ABI handshake and every way a file can fail to
// be a usable plugin. Each refusal is a PluginError naming the file.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include <filesystem>

#include "recoil/core/plugin_library.hpp"
#include "test_support.hpp"

namespace {

using recoil::PluginLibrary;
using recoil::test::fixture_plugin;
using recoil::test::plugin_error;

TEST(PluginLoading, GoodPluginLoadsWithItsDescriptor) {
  const std::string path = fixture_plugin("disturbance", "configurable");
  const auto library = PluginLibrary::open(path);
  const recoil_plugin& d = library->descriptor();
  EXPECT_EQ(library->path(), path);
  EXPECT_EQ(d.abi_version, RECOIL_ABI_VERSION);
  EXPECT_EQ(d.struct_size, sizeof(recoil_plugin));
  EXPECT_EQ(d.kind, RECOIL_KIND_DISTURBANCE);
  EXPECT_STREQ(d.name, "configurable");
  EXPECT_STREQ(d.version, "2.5-test");
  EXPECT_EQ(d.state_doubles_per_env, 7u);
  ASSERT_EQ(d.config_key_count, 4u);
  EXPECT_STREQ(d.config_keys[0].name, "gain_n");
  EXPECT_EQ(d.config_keys[0].type, RECOIL_VALUE_NUMBER);
  EXPECT_DOUBLE_EQ(d.config_keys[0].default_number, 1.5);
  EXPECT_DOUBLE_EQ(d.config_keys[0].max_value, 10.0);
  EXPECT_EQ(d.config_keys[1].type, RECOIL_VALUE_INTEGER);
  EXPECT_EQ(d.config_keys[2].type, RECOIL_VALUE_BOOLEAN);
  EXPECT_EQ(d.config_keys[3].type, RECOIL_VALUE_STRING);
  EXPECT_STREQ(d.config_keys[3].default_text, "calm");
  EXPECT_NE(d.create, nullptr);
  EXPECT_NE(d.step, nullptr);
}

TEST(PluginLoading, EveryFirstPartyPluginLoadsAndIsNamedForItsFile) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(recoil::test::builtin_plugin_dir())) {
    if (entry.path().extension() != ".so") continue;
    const auto library = PluginLibrary::open(entry.path().string());
    const recoil_plugin& d = library->descriptor();
    EXPECT_EQ(entry.path().stem().string(), std::string(recoil::kind_name(d.kind)) + "_" + d.name);
    ++count;
  }
  EXPECT_GE(count, 8);  // the 8 built-in plugins, at least
}

TEST(PluginLoading, RegistryFindsByNameAndByPathAndCachesTheLibrary) {
  auto registry = recoil::test::registry();
  const auto by_name = registry.find(RECOIL_KIND_TRIGGER, "pulse");
  EXPECT_EQ(by_name->path(), recoil::test::builtin_plugin("trigger", "pulse"));
  const auto by_path = registry.find(RECOIL_KIND_TRIGGER, recoil::test::builtin_plugin("trigger", "pulse"));
  EXPECT_EQ(by_name.get(), by_path.get());
  // The fixture folder comes first: a fixture shadows nothing here, but it is searched.
  EXPECT_STREQ(registry.find(RECOIL_KIND_CONTROLLER, "hover_hold")->descriptor().name, "hover_hold");
  EXPECT_EQ(registry.search_path().front(), recoil::test::fixture_plugin_dir());
}

TEST(PluginLoading, RegistryReadsRecoilPluginPathEnvironmentVariable) {
  ::setenv("RECOIL_PLUGIN_PATH", ("/nonexistent:" + recoil::test::fixture_plugin_dir()).c_str(), 1);
  recoil::PluginRegistry registry(std::vector<std::string>{});
  ::setenv("RECOIL_PLUGIN_PATH", "", 1);
  EXPECT_STREQ(registry.find(RECOIL_KIND_POLICY, "zero")->descriptor().name, "zero");
  ASSERT_GE(registry.search_path().size(), 3u);
  EXPECT_EQ(registry.search_path()[0], "/nonexistent");
}

TEST(PluginLoading, WrongAbiVersionIsRefusedNamingTheFileAndBothVersions) {
  // The fixture's recoil_plugin_entry() aborts: passing means the host did
  // not read anything past the version.
  const std::string path = fixture_plugin("disturbance", "wrong_abi");
  const std::string m = plugin_error([&] { PluginLibrary::open(path); });
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "ABI " + std::to_string(RECOIL_ABI_VERSION + 1));
  EXPECT_CONTAINS(m, "ABI " + std::to_string(RECOIL_ABI_VERSION));
}

TEST(PluginLoading, AbiOnePluginIsRefusedWithTheMigrationMessage) {
  // Built for ABI 1 (its entry aborts): refused on the version, naming the
  // file, both versions and the migration section of the plugin guide.
  const std::string path = fixture_plugin("disturbance", "abi_v1");
  const std::string m = plugin_error([&] { PluginLibrary::open(path); });
  EXPECT_EQ(m, path +
                   ": built for plugin ABI 1; this recoil uses ABI 2. Rebuild it against this SDK; the changes are in "
                   "docs/plugins.md, section \"Migrating from ABI 1 to ABI 2\"");
  // The section the message sends the author to exists.
  std::ifstream guide(std::string(RECOIL_TEST_SOURCE_DIR) + "/docs/plugins.md");
  const std::string text((std::istreambuf_iterator<char>(guide)), std::istreambuf_iterator<char>());
  EXPECT_CONTAINS(text, "\n## Migrating from ABI 1 to ABI 2\n");
}

TEST(PluginLoading, WrongDescriptorStructSizeIsRefused) {
  const std::string path = fixture_plugin("disturbance", "bad_struct_size");
  const std::string m = plugin_error([&] { PluginLibrary::open(path); });
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, std::to_string(sizeof(recoil_plugin) + 8));
  EXPECT_CONTAINS(m, std::to_string(sizeof(recoil_plugin)));
}

TEST(PluginLoading, SharedLibraryWithoutRecoilSymbolsIsNotAPlugin) {
  const std::string path = fixture_plugin("disturbance", "not_a_plugin");
  const std::string m = plugin_error([&] { PluginLibrary::open(path); });
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "not a recoil plugin");
}

TEST(PluginLoading, FileThatIsNotASharedLibraryIsRefused) {
  const std::string path = fixture_plugin("disturbance", "garbage");
  const std::string m = plugin_error([&] { PluginLibrary::open(path); });
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "cannot load shared library");
}

TEST(PluginLoading, AFileThatCannotBeAPluginSaysWhatItIs) {
  recoil::test::ScratchDir dir("files");
  // Each of these made the loader say only "Bad file descriptor".
  EXPECT_CONTAINS(plugin_error([] { PluginLibrary::open(fixture_plugin("disturbance", "garbage")); }),
                  "cannot load shared library: not an ELF file (it is a text file)");
  EXPECT_CONTAINS(plugin_error([] { PluginLibrary::open("/dev/zero"); }),
                  "/dev/zero: is not a regular file (a device, pipe or socket), so not a plugin library");
  EXPECT_CONTAINS(plugin_error([&] { PluginLibrary::open(dir.str()); }), dir.str() + ": is a folder, not a plugin library");
  EXPECT_CONTAINS(plugin_error([] { PluginLibrary::open("/bin/true"); }),
                  "/bin/true: is an executable program (position-independent), not a shared library");
  recoil::test::write_file(dir / "empty.so", "");
  EXPECT_CONTAINS(plugin_error([&] { PluginLibrary::open(dir / "empty.so"); }), "the file is empty");
  recoil::test::write_file(dir / "binary.so", std::string("\x7f" "ELF" "\x01\x01\x01", 7));
  EXPECT_CONTAINS(plugin_error([&] { PluginLibrary::open(dir / "binary.so"); }), "a 32-bit ELF file");
}

TEST(PluginLoading, APluginWhoseDeclaredKeysAreInconsistentIsRefusedWhenLoaded) {
  EXPECT_CONTAINS(plugin_error([] { PluginLibrary::open(fixture_plugin("disturbance", "duplicate_key")); }),
                  "plugin 'duplicate_key' declares config key 'gain' twice");
  EXPECT_CONTAINS(plugin_error([] { PluginLibrary::open(fixture_plugin("disturbance", "empty_range")); }),
                  "plugin 'empty_range' declares config key 'gain' with the empty range [5, 0]");
  EXPECT_CONTAINS(plugin_error([] { PluginLibrary::open(fixture_plugin("disturbance", "default_out_of_range")); }),
                  "declares config key 'gain' whose default 20 is outside its range [0, 10]");
}

TEST(PluginLoading, MissingFileIsRefused) {
  const std::string path = recoil::test::fixture_plugin_dir() + "/disturbance_does_not_exist.so";
  const std::string m = plugin_error([&] { PluginLibrary::open(path); });
  EXPECT_CONTAINS(m, path);
  EXPECT_CONTAINS(m, "no such plugin file");
  auto registry = recoil::test::registry();
  EXPECT_CONTAINS(plugin_error([&] { registry.find(RECOIL_KIND_DISTURBANCE, path); }), "no such plugin file");
}

TEST(PluginLoading, MisspeltPluginNameSuggestsTheClosestOfItsKind) {
  auto registry = recoil::test::registry();
  EXPECT_CONTAINS(plugin_error([&] { registry.find(RECOIL_KIND_DISTURBANCE, "recoil_impuls"); }),
                  "no disturbance plugin named 'recoil_impuls' (did you mean 'recoil_impulse'?)");
  // Only names of the same kind are offered: "pulse" is a trigger.
  const std::string m = plugin_error([&] { registry.find(RECOIL_KIND_POLICY, "puls"); });
  EXPECT_EQ(m.find("did you mean"), std::string::npos) << m;
}

TEST(PluginLoading, MissingPluginNameListsTheSearchPath) {
  auto registry = recoil::test::registry();
  const std::string m = plugin_error([&] { registry.find(RECOIL_KIND_TRIGGER, "nope"); });
  EXPECT_CONTAINS(m, "no trigger plugin named 'nope'");
  EXPECT_CONTAINS(m, "trigger_nope.so");
  EXPECT_CONTAINS(m, recoil::test::fixture_plugin_dir());
  EXPECT_CONTAINS(m, recoil::test::builtin_plugin_dir());
}

TEST(PluginLoading, PluginOfTheWrongKindForItsSlotIsRefused) {
  auto registry = recoil::test::registry();
  // By path: a trigger in the controller slot.
  const std::string by_path = plugin_error(
      [&] { registry.find(RECOIL_KIND_CONTROLLER, recoil::test::builtin_plugin("trigger", "pulse")); });
  EXPECT_CONTAINS(by_path, "trigger_pulse.so");
  EXPECT_CONTAINS(by_path, "is a trigger plugin, not a controller plugin");
  // By name: disturbance_misfiled.so holds a trigger.
  const std::string by_name = plugin_error([&] { registry.find(RECOIL_KIND_DISTURBANCE, "misfiled"); });
  EXPECT_CONTAINS(by_name, "disturbance_misfiled.so");
  EXPECT_CONTAINS(by_name, "is a trigger plugin, not a disturbance plugin");
}

TEST(PluginLoading, FileNamedForAnotherPluginIsRefused) {
  auto registry = recoil::test::registry();
  const std::string m = plugin_error([&] { registry.find(RECOIL_KIND_DISTURBANCE, "renamed"); });
  EXPECT_CONTAINS(m, "named for 'renamed'");
  EXPECT_CONTAINS(m, "calls itself 'other'");
}

TEST(PluginLoading, ScanListsEveryLibraryAndWhyTheBadOnesWereSkipped) {
  recoil::PluginRegistry registry(std::vector<std::string>{recoil::test::fixture_plugin_dir()});
  const auto listings = registry.scan();
  auto find = [&](const std::string& file) -> const recoil::PluginListing* {
    for (const auto& l : listings)
      if (std::filesystem::path(l.path).filename() == file) return &l;
    return nullptr;
  };
  for (const char* good : {"controller_hover_hold.so", "policy_zero.so", "disturbance_configurable.so"}) {
    const auto* l = find(good);
    ASSERT_NE(l, nullptr) << good;
    EXPECT_NE(l->library, nullptr) << good << ": " << l->problem;
  }
  for (const char* bad : {"disturbance_wrong_abi.so", "disturbance_bad_struct_size.so", "disturbance_not_a_plugin.so",
                          "disturbance_garbage.so"}) {
    const auto* l = find(bad);
    ASSERT_NE(l, nullptr) << bad;
    EXPECT_EQ(l->library, nullptr) << bad;
    EXPECT_CONTAINS(l->problem, bad);
  }
  // (The built-in folder beside the `recoil` binary is checked by the CLI tests.)
}

}  // namespace
