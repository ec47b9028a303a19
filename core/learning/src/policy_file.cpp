#include "recoil/learning/policy_file.hpp"

// C++17-clean on purpose: the fuzz build compiles it with clang 14 (see checkpoint.cpp).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

#include "recoil/core/atomic_write.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/learning/archive_check.hpp"
#include "recoil/learning/fnv_hash.hpp"
#include "recoil/learning/tensor_bounds.hpp"
#include "recoil/plugin_abi.h"

namespace recoil::learning {

namespace {

torch::Tensor to_tensor(const std::vector<double>& values) {
  return torch::tensor(values, torch::kFloat64);
}

std::vector<double> to_vector(const torch::Tensor& tensor, const std::string& path, const std::string& key) {
  if (!storage_covers(tensor)) throw PolicyFileError(path + ": entry '" + key + "' holds less data than its shape says");
  const torch::Tensor t = tensor.to(torch::kFloat64).contiguous();
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

c10::IValue read_value(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  c10::IValue value;
  if (!archive.try_read(key, value)) throw PolicyFileError(path + ": not a recoil policy file (no '" + key + "' entry)");
  return value;
}

int64_t read_int(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  const c10::IValue value = read_value(archive, key, path);
  if (!value.isInt()) throw PolicyFileError(path + ": entry '" + key + "' is not an integer");
  return value.toInt();
}

double read_double(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  const c10::IValue value = read_value(archive, key, path);
  if (!value.isDouble()) throw PolicyFileError(path + ": entry '" + key + "' is not a number");
  return value.toDouble();
}

bool read_bool(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  const c10::IValue value = read_value(archive, key, path);
  if (!value.isBool()) throw PolicyFileError(path + ": entry '" + key + "' is not a boolean");
  return value.toBool();
}

std::string read_string(torch::serialize::InputArchive& archive, const std::string& key, const std::string& path) {
  const c10::IValue value = read_value(archive, key, path);
  if (!value.isString()) throw PolicyFileError(path + ": entry '" + key + "' is not a string");
  return value.toStringRef();
}

// A fingerprint of everything the plugin uses: the archive format does not
// check its own contents, so a flipped bit would otherwise fly.
int64_t content_fingerprint(const PolicyDescription& d, const Mlp& actor, const std::vector<double>& mean,
                            const std::vector<double>& variance) {
  Fnv1a64 hash;
  std::ostringstream fields;  // (a stream: GCC 12 warns falsely on chained string +)
  fields << d.observation_size << ',' << d.history_steps << ',' << d.action_size << ',' << activation_name(d.activation)
         << ',' << d.observes_trigger << ',' << d.normalize_observation;
  for (int64_t width : d.hidden_sizes) fields << ',' << width;
  const std::string header = fields.str();
  hash.add_bytes(header.data(), header.size());
  for (double value : {d.max_collective_thrust_n, d.max_body_rate_rad_s, d.policy_dt_s, d.observation_clip})
    hash.add_bytes(&value, sizeof value);
  for (const auto& parameter : actor->parameters()) {
    const torch::Tensor p = parameter.detach().contiguous();
    hash.add_bytes(p.data_ptr(), static_cast<size_t>(p.numel()) * p.element_size());
  }
  hash.add(mean);
  hash.add(variance);
  // Only when recorded: the fingerprint of a file written before the world record stays what it was.
  if (!d.world_toml.empty()) hash.add_bytes(d.world_toml.data(), d.world_toml.size());
  return static_cast<int64_t>(hash.value());
}

}  // namespace

void save_policy_file(const std::string& path, const PolicyDescription& d, const Mlp& actor,
                      const std::vector<double>& observation_mean, const std::vector<double>& observation_variance) {
  try {
    torch::serialize::OutputArchive archive;
    archive.write("format", c10::IValue(std::string(kPolicyFormat)));
    archive.write("format_version", c10::IValue(kPolicyFormatVersion));
    archive.write("observation_size", c10::IValue(d.observation_size));
    archive.write("history_steps", c10::IValue(d.history_steps));
    archive.write("action_size", c10::IValue(d.action_size));
    archive.write("hidden_sizes", c10::IValue(c10::List<int64_t>(d.hidden_sizes)));
    archive.write("activation", c10::IValue(std::string(activation_name(d.activation))));
    archive.write("observes_trigger", c10::IValue(d.observes_trigger));
    archive.write("max_collective_thrust_n", c10::IValue(d.max_collective_thrust_n));
    archive.write("max_body_rate_rad_s", c10::IValue(d.max_body_rate_rad_s));
    archive.write("policy_dt_s", c10::IValue(d.policy_dt_s));
    archive.write("normalize_observation", c10::IValue(d.normalize_observation));
    archive.write("observation_clip", c10::IValue(d.observation_clip));
    archive.write("trained_on", c10::IValue(d.trained_on));
    archive.write("trigger_plugin", c10::IValue(d.trigger_plugin));
    archive.write("trigger_config", c10::IValue(d.trigger_config_toml));
    archive.write("disturbance_plugin", c10::IValue(d.disturbance_plugin));
    if (!d.world_toml.empty()) archive.write("world", c10::IValue(d.world_toml));
    archive.write("observation_mean", to_tensor(observation_mean));
    archive.write("observation_variance", to_tensor(observation_variance));
    torch::serialize::OutputArchive actor_archive;
    actor->save(actor_archive);
    archive.write("actor", actor_archive);
    archive.write("checksum", c10::IValue(content_fingerprint(d, actor, observation_mean, observation_variance)));
    // In memory first: libtorch's file writer terminates the process when a write fails (see checkpoint.cpp).
    std::ostringstream file_bytes;
    archive.save_to(file_bytes);
    try {
      write_file_atomically(path, file_bytes.str());
    } catch (const std::runtime_error& e) {
      throw PolicyFileError(e.what());
    }
  } catch (const PolicyFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw PolicyFileError(path + ": cannot write the policy file: " + e.what());
  }
}

PolicyFile load_policy_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw PolicyFileError(path + ": policy file not found");
  std::string bytes;
  try {
    bytes = read_input_file(path, "policy file", kMaxPolicyFileBytes, /*allow_empty=*/true);
  } catch (const std::runtime_error& e) {
    throw PolicyFileError(e.what());
  }
  // Before libtorch, which trusts the sizes inside (archive_check.hpp).
  if (const std::string problem = torch_archive_problem(bytes); !problem.empty())
    throw PolicyFileError(path + ": not a readable policy file (" + problem + ")");
  torch::serialize::InputArchive archive;
  try {
    std::istringstream stream(std::move(bytes));
    archive.load_from(stream);
  } catch (const std::exception& e) {
    throw PolicyFileError(path + ": not a readable policy file (corrupt, truncated or not a libtorch archive)");
  }
  try {
    if (read_string(archive, "format", path) != kPolicyFormat)
      throw PolicyFileError(path + ": not a recoil policy file (format '" + read_string(archive, "format", path) + "')");
    const int64_t version = read_int(archive, "format_version", path);
    if (version != kPolicyFormatVersion)
      throw PolicyFileError(path + ": policy file format version " + std::to_string(version) +
                            ", this build reads version " + std::to_string(kPolicyFormatVersion));
    PolicyFile policy;
    PolicyDescription& d = policy.description;
    d.observation_size = read_int(archive, "observation_size", path);
    d.history_steps = read_int(archive, "history_steps", path);
    d.action_size = read_int(archive, "action_size", path);
    {
      const c10::IValue hidden = read_value(archive, "hidden_sizes", path);
      if (!hidden.isIntList()) throw PolicyFileError(path + ": entry 'hidden_sizes' is not a list of integers");
      d.hidden_sizes = hidden.toIntVector();
    }
    try {
      d.activation = parse_activation(read_string(archive, "activation", path));
    } catch (const std::invalid_argument& e) {
      throw PolicyFileError(path + ": " + e.what());
    }
    d.observes_trigger = read_bool(archive, "observes_trigger", path);
    d.normalize_observation = read_bool(archive, "normalize_observation", path);
    d.max_collective_thrust_n = read_double(archive, "max_collective_thrust_n", path);
    d.max_body_rate_rad_s = read_double(archive, "max_body_rate_rad_s", path);
    d.policy_dt_s = read_double(archive, "policy_dt_s", path);
    d.observation_clip = read_double(archive, "observation_clip", path);
    if (!(d.observation_clip > 0)) throw PolicyFileError(path + ": observation_clip must be > 0");
    d.trained_on = read_string(archive, "trained_on", path);
    // Optional: files written before recoil recorded the training trigger lack them.
    c10::IValue trigger;
    if (archive.try_read("trigger_plugin", trigger) && trigger.isString()) d.trigger_plugin = trigger.toStringRef();
    if (archive.try_read("trigger_config", trigger) && trigger.isString()) d.trigger_config_toml = trigger.toStringRef();
    if (archive.try_read("disturbance_plugin", trigger) && trigger.isString()) d.disturbance_plugin = trigger.toStringRef();
    if (archive.try_read("world", trigger) && trigger.isString()) d.world_toml = trigger.toStringRef();

    if (d.action_size != RECOIL_ACTION_SIZE)
      throw PolicyFileError(path + ": policy has " + std::to_string(d.action_size) + " actions, recoil uses " +
                            std::to_string(RECOIL_ACTION_SIZE));
    // Bounds before any size is used: a header must not make the reader allocate
    // whatever it claims (found by tests/fuzz). The scenario allows H <= 1000.
    if (d.history_steps < 0 || d.history_steps > 1000)
      throw PolicyFileError(path + ": history_steps " + std::to_string(d.history_steps) + " is not in [0, 1000]");
    if (d.observation_size != static_cast<int64_t>(RECOIL_OBS_FRAME_SIZE) * (d.history_steps + 1))
      throw PolicyFileError(path + ": observation size " + std::to_string(d.observation_size) +
                            " does not match history_steps " + std::to_string(d.history_steps));
    int64_t parameters = 0, inputs = d.observation_size;
    for (int64_t width : d.hidden_sizes) {
      if (width < 1 || width > kMaxPolicyLayerWidth)
        throw PolicyFileError(path + ": hidden layer width " + std::to_string(width) + " is not in [1, " +
                              std::to_string(kMaxPolicyLayerWidth) + "]");
      parameters += (inputs + 1) * width;
      inputs = width;
    }
    if (d.hidden_sizes.size() > 64 || parameters > kMaxPolicyParameters)
      throw PolicyFileError(path + ": a network of " + std::to_string(d.hidden_sizes.size()) + " hidden layers and " +
                            std::to_string(parameters) + " parameters is beyond what this reader accepts (" +
                            std::to_string(kMaxPolicyParameters) + ")");

    torch::Tensor mean, variance;
    if (!archive.try_read("observation_mean", mean) || !archive.try_read("observation_variance", variance))
      throw PolicyFileError(path + ": the observation statistics are missing");
    policy.observation_mean = to_vector(mean, path, "observation_mean");
    policy.observation_variance = to_vector(variance, path, "observation_variance");
    if (static_cast<int64_t>(policy.observation_mean.size()) != d.observation_size ||
        static_cast<int64_t>(policy.observation_variance.size()) != d.observation_size)
      throw PolicyFileError(path + ": observation statistics do not match the observation size");

    policy.actor = Mlp(d.observation_size, d.hidden_sizes, d.action_size, d.activation);
    std::vector<std::vector<int64_t>> expected_shapes;
    for (const auto& p : policy.actor->parameters()) expected_shapes.push_back(p.sizes().vec());
    torch::serialize::InputArchive actor_archive;
    if (!archive.try_read("actor", actor_archive)) throw PolicyFileError(path + ": the actor weights are missing");
    policy.actor->load(actor_archive);
    // InputArchive::read reshapes silently; the shapes must be what the header says.
    const auto loaded = policy.actor->parameters();
    for (size_t i = 0; i < loaded.size(); ++i)
      if (loaded[i].sizes().vec() != expected_shapes[i] || loaded[i].scalar_type() != torch::kFloat32 ||
          !storage_covers(loaded[i]))
        throw PolicyFileError(path + ": actor weights do not match the network the file describes");
    if (read_int(archive, "checksum", path) !=
        content_fingerprint(d, policy.actor, policy.observation_mean, policy.observation_variance))
      throw PolicyFileError(path + ": corrupt policy file (its content does not match its checksum)");
    policy.actor->eval();
    return policy;
  } catch (const PolicyFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw PolicyFileError(path + ": not a valid policy file: " + e.what());
  }
}

ObservationNormalization policy_normalization(const PolicyFile& policy) {
  const PolicyDescription& d = policy.description;
  ObservationNormalization n =
      d.normalize_observation
          ? ObservationNormalization::from_statistics(policy.observation_mean, policy.observation_variance,
                                                      d.observation_clip)
          : ObservationNormalization::identity(d.observation_size);
  if (!d.observes_trigger)
    for (int64_t frame = 0; frame <= d.history_steps; ++frame)
      n.mask_entry(frame * RECOIL_OBS_FRAME_SIZE + (RECOIL_OBS_FRAME_SIZE - 1));
  return n;
}

}  // namespace recoil::learning
