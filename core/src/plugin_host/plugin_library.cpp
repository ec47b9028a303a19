#include "recoil/core/plugin_library.hpp"

#include <dlfcn.h>
#include <elf.h>

#include "recoil/core/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

namespace recoil {

namespace fs = std::filesystem;

const char* kind_name(recoil_plugin_kind kind) {
  switch (kind) {
    case RECOIL_KIND_DISTURBANCE: return "disturbance";
    case RECOIL_KIND_TRIGGER: return "trigger";
    case RECOIL_KIND_CONTROLLER: return "controller";
    case RECOIL_KIND_POLICY: return "policy";
  }
  return "unknown";
}

struct PluginLibrary::Handle {
  boost::dll::shared_library library;
};

PluginLibrary::PluginLibrary(std::unique_ptr<Handle> handle, const recoil_plugin* descriptor, std::string path)
    : handle_(std::move(handle)), descriptor_(descriptor), path_(std::move(path)) {}

PluginLibrary::~PluginLibrary() = default;

namespace {

// Why `path` cannot be a plugin, judged from the file itself before the
// loader is asked (whose error for most of these is "Bad file descriptor");
// "" if it looks like a shared library for this machine.
std::string not_a_library(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) return "is a folder, not a plugin library (a .so file)";
  if (!fs::is_regular_file(status)) return "is not a regular file (a device, pipe or socket), so not a plugin library";
  std::ifstream in(path, std::ios::binary);
  unsigned char header[64] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const auto got = static_cast<size_t>(in.gcount());
  if (got == 0) return "cannot load shared library: the file is empty";
  if (got < 4 || std::memcmp(header, ELFMAG, SELFMAG) != 0) {
    const bool text = std::all_of(header, header + got, [](unsigned char c) { return c == '\n' || c == '\t' || c == '\r' || (c >= 32 && c < 127); });
    return std::string("cannot load shared library: not an ELF file") + (text ? " (it is a text file)" : "");
  }
  if (header[EI_CLASS] != ELFCLASS64) return "cannot load shared library: a 32-bit ELF file; this recoil is 64-bit";
  if (got < sizeof(Elf64_Ehdr)) return "cannot load shared library: a truncated ELF file";
  Elf64_Ehdr elf;
  std::memcpy(&elf, header, sizeof elf);
#if defined(__x86_64__)
  constexpr uint16_t kMachine = EM_X86_64;
#elif defined(__aarch64__)
  constexpr uint16_t kMachine = EM_AARCH64;
#else
  constexpr uint16_t kMachine = 0;
#endif
  if (kMachine != 0 && elf.e_machine != kMachine)
    return "cannot load shared library: built for another processor (ELF machine " + std::to_string(elf.e_machine) + ")";
  if (elf.e_type == ET_EXEC) return "is an executable program, not a shared library";
  if (elf.e_type != ET_DYN) return "cannot load shared library: an ELF file of type " + std::to_string(elf.e_type) + ", not a shared library";
  // A position-independent executable is ET_DYN too; it asks for an interpreter.
  in.clear();
  for (uint16_t i = 0; i < elf.e_phnum && elf.e_phentsize == sizeof(Elf64_Phdr); ++i) {
    Elf64_Phdr program{};
    in.seekg(static_cast<std::streamoff>(elf.e_phoff + static_cast<uint64_t>(i) * sizeof program));
    if (!in.read(reinterpret_cast<char*>(&program), sizeof program)) break;
    if (program.p_type == PT_INTERP) return "is an executable program (position-independent), not a shared library";
  }
  return "";
}

// The keys a plugin declares are what the host checks scenarios against: a
// duplicate, an empty range or a default outside it is the plugin's bug, and
// is refused when the plugin is loaded rather than met later as a confusing
// error about the user's scenario.
void check_declared_keys(const recoil_plugin& d, const std::string& path) {
  const std::string who = path + ": plugin '" + d.name + "' declares ";
  for (uint32_t i = 0; i < d.config_key_count; ++i) {
    const recoil_config_key& key = d.config_keys[i];
    if (!key.name || !*key.name) throw PluginError(who + "config key " + std::to_string(i) + " without a name");
    const std::string name = key.name;
    for (uint32_t j = 0; j < i; ++j)
      if (d.config_keys[j].name && name == d.config_keys[j].name) throw PluginError(who + "config key '" + name + "' twice");
    if (key.type < RECOIL_VALUE_NUMBER || key.type > RECOIL_VALUE_STRING)
      throw PluginError(who + "config key '" + name + "' with unknown value type " + std::to_string(static_cast<int>(key.type)));
    if (key.type != RECOIL_VALUE_NUMBER && key.type != RECOIL_VALUE_INTEGER) continue;
    char text[160];
    if (std::isnan(key.min_value) || std::isnan(key.max_value) || key.min_value > key.max_value) {
      std::snprintf(text, sizeof text, "config key '%s' with the empty range [%g, %g]", key.name, key.min_value, key.max_value);
      throw PluginError(who + text);
    }
    if (!(key.default_number >= key.min_value && key.default_number <= key.max_value)) {
      std::snprintf(text, sizeof text, "config key '%s' whose default %g is outside its range [%g, %g]", key.name,
                    key.default_number, key.min_value, key.max_value);
      throw PluginError(who + text);
    }
  }
}

}  // namespace

std::shared_ptr<PluginLibrary> PluginLibrary::open(const std::string& path) {
  if (!fs::exists(path)) throw PluginError(path + ": no such plugin file");
  if (const std::string why = not_a_library(path); !why.empty()) throw PluginError(path + ": " + why);
  auto handle = std::make_unique<Handle>();
  boost::system::error_code ec;
  // Local symbols: two plugins may both define the same helper names.
  handle->library.load(path, ec, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  if (ec) {
    // Boost reports the loader's failure as an errno; dlerror() says what it was (a missing dependency, ...).
    std::string detail = ec.message();
    if (void* probe = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      ::dlclose(probe);
    } else if (const char* text = ::dlerror()) {
      detail = text;
    }
    throw PluginError(path + ": cannot load shared library: " + detail);
  }
  if (!handle->library.has("recoil_plugin_abi_version") || !handle->library.has("recoil_plugin_entry"))
    throw PluginError(path + ": not a recoil plugin (no recoil_plugin_abi_version / recoil_plugin_entry symbol)");

  const uint32_t abi = handle->library.get<uint32_t()>("recoil_plugin_abi_version")();
  if (abi == 1)
    throw PluginError(path + ": built for plugin ABI 1; this recoil uses ABI " + std::to_string(RECOIL_ABI_VERSION) +
                      ". Rebuild it against this SDK; the changes are in docs/plugins.md, section \"Migrating from "
                      "ABI 1 to ABI 2\"");
  if (abi != RECOIL_ABI_VERSION)
    throw PluginError(path + ": plugin built for recoil ABI " + std::to_string(abi) + ", this recoil uses ABI " +
                      std::to_string(RECOIL_ABI_VERSION) + "; rebuild the plugin against this SDK");

  const recoil_plugin* d = handle->library.get<const recoil_plugin*()>("recoil_plugin_entry")();
  if (!d) throw PluginError(path + ": recoil_plugin_entry() returned no descriptor");
  if (d->abi_version != RECOIL_ABI_VERSION || d->struct_size != sizeof(recoil_plugin))
    throw PluginError(path + ": descriptor says ABI " + std::to_string(d->abi_version) + ", size " +
                      std::to_string(d->struct_size) + " bytes; expected ABI " + std::to_string(RECOIL_ABI_VERSION) +
                      ", size " + std::to_string(sizeof(recoil_plugin)));
  if (d->kind < RECOIL_KIND_DISTURBANCE || d->kind > RECOIL_KIND_POLICY)
    throw PluginError(path + ": unknown plugin kind " + std::to_string(static_cast<int>(d->kind)));
  if (!d->name || !d->create || !d->destroy || !d->reset || !d->step)
    throw PluginError(path + ": descriptor lacks a name or a function");
  if (d->config_key_count > 0 && !d->config_keys) throw PluginError(path + ": descriptor declares keys but no key table");
  check_declared_keys(*d, path);
  return std::shared_ptr<PluginLibrary>(new PluginLibrary(std::move(handle), d, path));
}

std::string builtin_plugin_dir() {
  // The build tree has <build>/bin and <build>/lib/recoil/plugins; an install
  // has <prefix>/bin and <prefix>/<libdir>/recoil/plugins (libdir may be lib/<triplet>).
  const fs::path prefix = fs::path(boost::dll::program_location().string()).parent_path().parent_path();
  const fs::path installed = prefix / RECOIL_INSTALL_PLUGIN_RELDIR;
  if (fs::is_directory(installed)) return installed.lexically_normal().string();
  return (prefix / "lib" / "recoil" / "plugins").lexically_normal().string();
}

PluginRegistry::PluginRegistry(std::vector<std::string> extra_dirs) : dirs_(std::move(extra_dirs)) {
  if (const char* env = std::getenv("RECOIL_PLUGIN_PATH")) {
    std::string all = env;
    size_t start = 0;
    while (start <= all.size()) {
      const size_t colon = std::min(all.find(':', start), all.size());
      if (colon > start) dirs_.push_back(all.substr(start, colon - start));
      start = colon + 1;
    }
  }
  dirs_.push_back(builtin_plugin_dir());
}

std::shared_ptr<PluginLibrary> PluginRegistry::open_cached(const std::string& path) {
  const std::string key = fs::weakly_canonical(path).string();
  for (const auto& [cached_path, library] : cache_)
    if (cached_path == key) return library;
  auto library = PluginLibrary::open(path);
  cache_.emplace_back(key, library);
  return library;
}

std::shared_ptr<PluginLibrary> PluginRegistry::find(recoil_plugin_kind kind, const std::string& name_or_path) {
  const bool is_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".so");
  std::shared_ptr<PluginLibrary> library;
  if (is_path) {
    library = open_cached(name_or_path);
  } else {
    const std::string file = std::string(kind_name(kind)) + "_" + name_or_path + ".so";
    for (const auto& dir : dirs_) {
      const fs::path candidate = fs::path(dir) / file;
      if (fs::exists(candidate)) {
        library = open_cached(candidate.string());
        break;
      }
    }
    if (!library) {
      std::string searched;
      std::vector<std::string> names;  // the plugins of this kind that are there, for a did-you-mean
      const std::string prefix = std::string(kind_name(kind)) + "_";
      for (const auto& dir : dirs_) {
        searched += (searched.empty() ? "" : ", ") + dir;
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
          const std::string stem = entry.path().stem().string();
          if (entry.path().extension() == ".so" && stem.starts_with(prefix)) names.push_back(stem.substr(prefix.size()));
        }
      }
      const std::string near = closest_match(name_or_path, names);
      throw PluginError("no " + std::string(kind_name(kind)) + " plugin named '" + name_or_path + "'" +
                        (near.empty() ? "" : " (did you mean '" + near + "'?)") + " (looked for " + file + " in " +
                        searched + "; `recoil plugins` lists what is there)");
    }
  }
  const recoil_plugin& d = library->descriptor();
  if (d.kind != kind)
    throw PluginError(library->path() + ": plugin '" + d.name + "' is a " + kind_name(d.kind) + " plugin, not a " +
                      kind_name(kind) + " plugin");
  if (!is_path && name_or_path != d.name)
    throw PluginError(library->path() + ": file is named for '" + name_or_path + "' but the plugin calls itself '" +
                      d.name + "'");
  return library;
}

std::vector<PluginListing> PluginRegistry::scan() {
  std::vector<PluginListing> listings;
  std::vector<std::string> seen;
  for (const auto& dir : dirs_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().extension() == ".so") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      const std::string key = fs::weakly_canonical(file).string();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
      seen.push_back(key);
      PluginListing listing{file.string(), nullptr, ""};
      try {
        listing.library = open_cached(file.string());
      } catch (const PluginError& e) {
        listing.problem = e.what();
      }
      listings.push_back(std::move(listing));
    }
  }
  return listings;
}

}  // namespace recoil
