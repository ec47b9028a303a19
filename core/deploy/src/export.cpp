#include "recoil/deploy/export.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "recoil/deploy/c_export.hpp"
#include "recoil/deploy/onnx_export.hpp"
#include "recoil/deploy/px4_module.hpp"

namespace recoil::deploy {

namespace fs = std::filesystem;

ExportFormat parse_export_format(const std::string& text) {
  if (text == "c") return ExportFormat::c;
  if (text == "onnx") return ExportFormat::onnx;
  throw ExportError("unknown format '" + text + "' (expected \"c\" or \"onnx\")");
}

std::string default_plugin_name(const std::string& policy_file) {
  std::string name = fs::path(policy_file).stem().string();
  for (char& ch : name) {
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) ch = '_';
  }
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name.front()))) name = "policy_" + name;
  return name;
}

namespace {

void check_plugin_name(const std::string& name) {
  const bool valid = !name.empty() && std::islower(static_cast<unsigned char>(name.front())) &&
                     std::all_of(name.begin(), name.end(), [](char ch) {
                       return std::islower(static_cast<unsigned char>(ch)) ||
                              std::isdigit(static_cast<unsigned char>(ch)) || ch == '_';
                     });
  if (!valid)
    throw ExportError("plugin name '" + name + "' must be lower-case letters, digits and '_', starting with a letter");
}

struct PendingFile {
  std::string name, text;
};

// Writes every file beside its final name, then renames them all into place.
// On any failure the files of this export are removed: no partial export is
// left that looks complete.
std::vector<ExportedFile> write_all(const std::string& out_dir, const std::vector<PendingFile>& files) {
  std::error_code ec;
  const fs::path dir(out_dir);
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw ExportError(out_dir + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw ExportError(out_dir + ": cannot create the output folder (" + ec.message() + ")");

  const std::string suffix = ".partial." + std::to_string(::getpid());
  std::vector<fs::path> written;  // temporary files, then final ones
  std::vector<fs::path> made_dirs;  // sub-folders this export created (px4_module/)
  auto remove_written = [&] {
    std::error_code ignored;
    for (const auto& path : written) fs::remove(path, ignored);
    for (auto d = made_dirs.rbegin(); d != made_dirs.rend(); ++d) fs::remove(*d, ignored);  // only if empty
  };
  for (const PendingFile& file : files) {
    const fs::path parent = (dir / file.name).parent_path();
    if (!fs::is_directory(parent, ec)) {
      if (fs::create_directory(parent, ec)) made_dirs.push_back(parent);
      if (ec) {
        remove_written();
        throw ExportError(parent.string() + ": cannot create the folder (" + ec.message() + ")");
      }
    }
    const fs::path temporary = dir / (file.name + suffix);
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (out) written.push_back(temporary);
    out.write(file.text.data(), static_cast<std::streamsize>(file.text.size()));
    out.close();
    if (!out) {
      remove_written();
      throw ExportError((dir / file.name).string() + ": cannot write");
    }
  }
  std::vector<ExportedFile> result;
  for (size_t k = 0; k < files.size(); ++k) {
    const fs::path final_path = dir / files[k].name;
    fs::rename(written[k], final_path, ec);
    if (ec) {
      remove_written();
      throw ExportError(final_path.string() + ": cannot write (" + ec.message() + ")");
    }
    written[k] = final_path;
    result.push_back({final_path.string(), files[k].text.size()});
  }
  return result;
}

}  // namespace

ExportReport export_policy(const ExportRequest& request) {
  std::vector<ExportFormat> formats = request.formats;
  if (formats.empty()) formats = {ExportFormat::c, ExportFormat::onnx};
  if (request.out_dir.empty()) throw ExportError("no output folder (--out DIR)");
  if (request.scenario_file.empty() && !request.scenario_overrides.empty())
    throw ExportError("--set overrides the training scenario: give it with --scenario FILE");
  ExportReport report;
  report.plugin_name = request.plugin_name.empty() ? default_plugin_name(request.policy_file) : request.plugin_name;
  check_plugin_name(report.plugin_name);
  report.policy = load_dense_policy(request.policy_file);
  if (!request.scenario_file.empty()) {
    report.training = load_training_setup(request.scenario_file, request.scenario_overrides);
    if (const std::string mismatch = training_setup_mismatch(report.policy, *report.training); !mismatch.empty())
      throw ExportError(mismatch);
  }
  const TrainingSetup* training = report.training ? &*report.training : nullptr;

  std::vector<PendingFile> files;
  const bool c = std::find(formats.begin(), formats.end(), ExportFormat::c) != formats.end();
  const bool onnx = std::find(formats.begin(), formats.end(), ExportFormat::onnx) != formats.end();
  if (c) {
    const std::string header = c_header(report.policy, training), source = c_source(report.policy);
    files.push_back({"recoil_policy.h", header});
    files.push_back({"recoil_policy.c", source});
    files.push_back({"recoil_policy_plugin.cpp", plugin_source(report.policy, report.plugin_name)});
    files.push_back({"CMakeLists.txt", plugin_cmake(report.plugin_name)});
    // The PX4 module carries its own copy of the policy: the folder is what goes into PX4's tree.
    for (const auto& [name, text] : px4_module_files(report.policy, training))
      files.push_back({std::string(kPx4ModuleFolder) + "/" + name, text});
    files.push_back({std::string(kPx4ModuleFolder) + "/recoil_policy.h", header});
    files.push_back({std::string(kPx4ModuleFolder) + "/recoil_policy.c", source});
  }
  if (onnx) files.push_back({"policy.onnx", onnx_model(report.policy, training)});
  report.files = write_all(request.out_dir, files);
  return report;
}

}  // namespace recoil::deploy
