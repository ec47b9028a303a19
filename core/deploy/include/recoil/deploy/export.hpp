// `recoil export`: writes a trained policy as C (recoil_policy.h/.c, with the
// plugin source and CMakeLists.txt that fly it in recoil, and a PX4-module
// skeleton in px4_module/) and/or as ONNX (policy.onnx) into a folder. Nothing is written until the policy has been
// read and every file generated; the files are written beside their final
// names and renamed into place only when all of them are complete.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "recoil/deploy/dense_policy.hpp"
#include "recoil/deploy/training_setup.hpp"

namespace recoil::deploy {

enum class ExportFormat { c, onnx };

// "c" or "onnx"; anything else is an ExportError.
ExportFormat parse_export_format(const std::string& text);

// The plugin name for a policy file: its stem in lower case, characters
// other than [a-z0-9_] as '_' ("policies/IT-Policy.pt" → "it_policy").
std::string default_plugin_name(const std::string& policy_file);

struct ExportRequest {
  std::string policy_file;
  std::string out_dir;
  std::vector<ExportFormat> formats;  // empty: both
  std::string plugin_name;            // empty: default_plugin_name(policy_file)
  // The scenario the policy was trained in and the --set overrides of that
  // training; empty: the header says what the policy file does not record.
  std::string scenario_file;
  std::vector<std::string> scenario_overrides;
};

struct ExportedFile {
  std::string path;
  uint64_t bytes = 0;
};

struct ExportReport {
  DensePolicy policy;
  std::optional<TrainingSetup> training;  // when a scenario was given
  std::string plugin_name;
  std::vector<ExportedFile> files;
};

// Throws ExportError with one line naming the file or folder at fault.
ExportReport export_policy(const ExportRequest& request);

}  // namespace recoil::deploy
