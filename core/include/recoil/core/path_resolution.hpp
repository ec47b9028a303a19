// The one way a path written in a file is found: relative to the folder of
// the file that names it (docs/scenarios.md, "Files recoil reads"), whatever
// the working folder of the command.
#pragma once

#include <filesystem>
#include <string>

namespace recoil {

// The folder relative paths in `file` are read against: the file's own
// folder, absolute ("scenarios/a.toml" run from /work: "/work/scenarios").
inline std::string folder_of_file(const std::string& file) {
  return std::filesystem::absolute(std::filesystem::path(file)).parent_path().string();
}

// `path` as a file in `base_dir` names it: unchanged when absolute, else
// base_dir/path; lexically normal either way ("/w/s" and "../p.pt": "/w/p.pt").
inline std::string resolve_near(const std::string& base_dir, const std::string& path) {
  const std::filesystem::path given(path);
  return (given.is_absolute() ? given : std::filesystem::path(base_dir) / given).lexically_normal().string();
}

}  // namespace recoil
