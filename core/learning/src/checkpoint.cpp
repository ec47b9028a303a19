#include "recoil/learning/checkpoint.hpp"

// C++17-clean on purpose (as policy_file.cpp): the fuzz build compiles the
// file readers with clang 14, whose C++20 mode cannot read libtorch's headers.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "recoil/core/atomic_write.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/learning/archive_check.hpp"
#include "recoil/learning/fnv_hash.hpp"
#include "recoil/learning/tensor_bounds.hpp"

#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

namespace recoil::learning {

namespace {

void flatten(const toml::table& table, const std::string& prefix, std::vector<std::string>& lines) {
  for (const auto& [key, node] : table) {
    const std::string name = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* child = node.as_table()) {
      flatten(*child, name, lines);
      continue;
    }
    std::ostringstream value;
    node.visit([&](auto&& leaf) { value << leaf; });
    lines.push_back(name + " = " + value.str());
  }
}

// Keys that do not change what a training computes. train.population*: a
// member of a population is the training it would be alone, and a checkpoint
// written before the keys existed resumes under them.
bool ignored_in_identity(const std::string& key) {
  return key == "train.epochs" || key == "train.checkpoint_every" || key == "scenario.episodes" ||
         key.rfind("train.population", 0) == 0 || key == "policy" ||
         key.rfind("policy.", 0) == 0;
}

std::string key_of(const std::string& line) { return line.substr(0, line.find(" = ")); }

bool is_thread_count(const std::string& key) { return key == "scenario.threads" || key == "train.threads"; }

torch::Tensor doubles(const std::vector<double>& values) { return torch::tensor(values, torch::kFloat64); }

std::vector<double> to_doubles(const torch::Tensor& tensor, const std::string& path, const std::string& key) {
  if (tensor.scalar_type() != torch::kFloat64 || tensor.dim() != 1 || !storage_covers(tensor))
    throw CheckpointError(path + ": entry '" + key + "' is not a vector of float64");
  const torch::Tensor t = tensor.contiguous();
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

void write_normalizer(torch::serialize::OutputArchive& archive, const std::string& key, const RunningNormalizer& n) {
  torch::serialize::OutputArchive sub;
  sub.write("count", c10::IValue(n.count()));
  sub.write("mean", doubles(n.mean()));
  sub.write("squared_deviations", doubles(n.squared_deviations()));
  archive.write(key, sub);
}

class Reader {
 public:
  Reader(torch::serialize::InputArchive& archive, std::string path) : archive_(archive), path_(std::move(path)) {}
  c10::IValue value(const std::string& key) {
    c10::IValue v;
    if (!archive_.try_read(key, v)) throw CheckpointError(path_ + ": not a recoil checkpoint (no '" + key + "' entry)");
    return v;
  }
  int64_t integer(const std::string& key) {
    const c10::IValue v = value(key);
    if (!v.isInt()) throw CheckpointError(path_ + ": entry '" + key + "' is not an integer");
    return v.toInt();
  }
  double number(const std::string& key) {
    const c10::IValue v = value(key);
    if (!v.isDouble()) throw CheckpointError(path_ + ": entry '" + key + "' is not a number");
    return v.toDouble();
  }
  std::string text(const std::string& key) {
    const c10::IValue v = value(key);
    if (!v.isString()) throw CheckpointError(path_ + ": entry '" + key + "' is not a string");
    return v.toStringRef();
  }
  torch::Tensor tensor(const std::string& key) {
    torch::Tensor t;
    if (!archive_.try_read(key, t)) throw CheckpointError(path_ + ": entry '" + key + "' is missing");
    return t;
  }
  torch::serialize::InputArchive sub(const std::string& key) {
    torch::serialize::InputArchive a;
    if (!archive_.try_read(key, a)) throw CheckpointError(path_ + ": entry '" + key + "' is missing");
    return a;
  }

 private:
  torch::serialize::InputArchive& archive_;
  std::string path_;
};

void read_normalizer(torch::serialize::InputArchive archive, const std::string& path, const std::string& key,
                     RunningNormalizer& n) {
  Reader r(archive, path);
  try {
    n.restore(r.number("count"), to_doubles(r.tensor("mean"), path, key + ".mean"),
              to_doubles(r.tensor("squared_deviations"), path, key + ".squared_deviations"));
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path + ": " + key + ": " + e.what());
  }
}

// Loads module parameters, refusing any whose shape differs (InputArchive
// would silently reshape).
void load_module_checked(torch::nn::Module& module, torch::serialize::InputArchive archive, const std::string& path) {
  std::vector<std::vector<int64_t>> expected;
  for (const auto& p : module.parameters()) expected.push_back(p.sizes().vec());
  module.load(archive);
  const auto loaded = module.parameters();
  for (size_t i = 0; i < loaded.size(); ++i)
    if (loaded[i].sizes().vec() != expected[i] || !storage_covers(loaded[i]))
      throw CheckpointError(path + ": the saved network has other layer sizes than the scenario's");
}

// Opens the outer archive, checks format, version and the payload's
// fingerprint, and returns the payload archive.
// Called inside a catch: a CheckpointError goes on as it is; any other
// exception becomes "PATH: not a valid checkpoint: <its first line>".
[[noreturn]] void rethrow_as_invalid_checkpoint(const std::string& path) {
  try {
    throw;
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw CheckpointError(path + ": not a valid checkpoint: " + what.substr(0, what.find('\n')));
  }
}

torch::serialize::InputArchive open_checkpoint_payload(const std::string& path) {
  if (!std::filesystem::exists(path)) throw CheckpointError(path + ": no checkpoint to resume from");
  std::string bytes;
  try {
    bytes = read_input_file(path, "checkpoint", kMaxCheckpointBytes, /*allow_empty=*/true);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(e.what());
  }
  // Before libtorch, which trusts the sizes inside (archive_check.hpp).
  if (const std::string problem = torch_archive_problem(bytes); !problem.empty())
    throw CheckpointError(path + ": not a readable checkpoint (" + problem + ")");
  torch::serialize::InputArchive outer;
  try {
    std::istringstream stream(std::move(bytes));
    outer.load_from(stream);
  } catch (const std::exception&) {
    throw CheckpointError(path + ": not a readable checkpoint (corrupt, truncated or not a libtorch archive)");
  }
  try {
    Reader o(outer, path);
    if (o.text("format") != kCheckpointFormat) throw CheckpointError(path + ": not a recoil training checkpoint");
    const int64_t version = o.integer("format_version");
    if (version == 1)
      throw CheckpointError(path + ": checkpoint format version 1, this build reads version " +
                            std::to_string(kCheckpointFormatVersion) +
                            " (version 1 replayed the actions since the last environment rebuild; version 2 stores "
                            "the environments' state): resume it with the recoil that wrote it, or train again into "
                            "a new --out folder");
    if (version == 2)
      throw CheckpointError(path + ": checkpoint format version 2, this build reads version " +
                            std::to_string(kCheckpointFormatVersion) +
                            " (version 3 also records whether a quality check ended the training, "
                            "train.stop_at_p_x_m): resume it with the recoil that wrote it, or train again into a new "
                            "--out folder");
    if (version != kCheckpointFormatVersion)
      throw CheckpointError(path + ": checkpoint format version " + std::to_string(version) + ", this build reads " +
                            std::to_string(kCheckpointFormatVersion));
    const torch::Tensor stored = o.tensor("payload");
    if (stored.scalar_type() != torch::kUInt8 || stored.dim() != 1 || !storage_covers(stored))
      throw CheckpointError(path + ": entry 'payload' is not a byte vector");
    const torch::Tensor payload = stored.contiguous();
    Fnv1a64 hash;
    hash.add_bytes(payload.data_ptr(), static_cast<size_t>(payload.numel()));
    if (static_cast<int64_t>(hash.value()) != o.integer("payload_fnv1a64"))
      throw CheckpointError(path + ": corrupt checkpoint (its content does not match its fingerprint)");
    std::string payload_bytes(static_cast<const char*>(payload.data_ptr()), static_cast<size_t>(payload.numel()));
    if (const std::string problem = torch_archive_problem(payload_bytes); !problem.empty())
      throw CheckpointError(path + ": corrupt checkpoint (its payload: " + problem + ")");
    std::istringstream payload_stream(std::move(payload_bytes));
    torch::serialize::InputArchive archive;
    try {
      archive.load_from(payload_stream);
    } catch (const std::exception&) {
      throw CheckpointError(path + ": corrupt checkpoint (its payload is not a readable archive)");
    }
    return archive;
  } catch (...) {
    rethrow_as_invalid_checkpoint(path);
  }
}

}  // namespace

std::vector<std::string> training_identity(const toml::table& resolved_scenario) {
  std::vector<std::string> lines;
  flatten(resolved_scenario, "", lines);
  lines.erase(std::remove_if(lines.begin(), lines.end(),
                             [](const std::string& line) { return ignored_in_identity(key_of(line)); }),
              lines.end());
  std::sort(lines.begin(), lines.end());
  return lines;
}

void save_checkpoint(const std::string& path, const CheckpointState& s) {
  const TrainingProgress& p = *s.progress;
  try {
    torch::serialize::OutputArchive archive;
    archive.write("identity", c10::IValue(c10::List<std::string>(s.identity)));
    archive.write("epoch", c10::IValue(static_cast<int64_t>(p.epoch)));
    archive.write("samples", c10::IValue(static_cast<int64_t>(p.samples)));
    archive.write("wall_s", c10::IValue(p.wall_s));
    archive.write("learning_rate", c10::IValue(p.learning_rate));
    archive.write("env_seed_epoch", c10::IValue(static_cast<int64_t>(p.env_seed_epoch)));
    archive.write("environment_snapshot",
                  torch::from_blob(const_cast<uint8_t*>(p.environment_snapshot.data()),
                                   {static_cast<int64_t>(p.environment_snapshot.size())}, torch::kUInt8));
    archive.write("mean_return", c10::IValue(p.mean_return));
    archive.write("mean_episode_length", c10::IValue(p.mean_episode_length));
    archive.write("quality_met_epoch", c10::IValue(static_cast<int64_t>(p.quality_met_epoch)));
    {
      torch::serialize::OutputArchive networks;
      s.networks->save(networks);
      archive.write("networks", networks);
    }
    if (s.averaged_actor) {
      torch::serialize::OutputArchive averaged;
      s.averaged_actor->save(averaged);
      archive.write("averaged_actor", averaged);
    }
    {
      torch::serialize::OutputArchive optimizer;
      s.optimizer->save(optimizer);
      archive.write("optimizer", optimizer);
    }
    write_normalizer(archive, "observation_stats", *s.observation_stats);
    write_normalizer(archive, "value_stats", *s.value_stats);
    archive.write("generator", s.generator.get_state());

    // The archive format does not check its own contents: wrap the whole
    // state as one byte payload with a fingerprint, so a flipped bit is caught.
    std::ostringstream payload_stream;
    archive.save_to(payload_stream);
    const std::string payload = payload_stream.str();
    Fnv1a64 hash;
    hash.add_bytes(payload.data(), payload.size());
    torch::serialize::OutputArchive outer;
    outer.write("format", c10::IValue(std::string(kCheckpointFormat)));
    outer.write("format_version", c10::IValue(kCheckpointFormatVersion));
    outer.write("payload_fnv1a64", c10::IValue(static_cast<int64_t>(hash.value())));
    outer.write("payload", torch::from_blob(const_cast<char*>(payload.data()), {static_cast<int64_t>(payload.size())},
                                            torch::kUInt8));
    // Serialised in memory, then written by hand: libtorch's file writer
    // throws again from its destructor when a write fails (a full disk),
    // which terminates the process.
    std::ostringstream file_bytes;
    outer.save_to(file_bytes);
    try {
      write_file_atomically(path, file_bytes.str());
    } catch (const std::runtime_error& e) {
      throw CheckpointError(std::string(e.what()) + " (the previous checkpoint, if any, is kept)");
    }
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(path + ": cannot write the checkpoint: " + e.what());
  }
}

std::vector<std::string> load_checkpoint(const std::string& path, CheckpointState& s) {
  torch::serialize::InputArchive archive = open_checkpoint_payload(path);
  std::vector<std::string> warnings;
  try {
    Reader r(archive, path);

    // Identity first: refuse another training before loading anything.
    const c10::IValue identity_value = r.value("identity");
    if (!identity_value.isList()) throw CheckpointError(path + ": entry 'identity' is not a list");
    std::map<std::string, std::string> saved, current;
    for (const auto& item : identity_value.toListRef()) {
      const std::string line = item.toStringRef();
      saved[key_of(line)] = line;
    }
    for (const auto& line : s.identity) current[key_of(line)] = line;
    std::vector<std::string> differences;
    auto note = [&](const std::string& key, const std::string& before, const std::string& now) {
      const std::string text = key + ": checkpoint has " + (before.empty() ? "(absent)" : before.substr(key.size() + 3)) +
                               ", this run has " + (now.empty() ? "(absent)" : now.substr(key.size() + 3));
      (is_thread_count(key) ? warnings : differences).push_back(text);
    };
    for (const auto& [key, line] : saved) {
      auto it = current.find(key);
      if (it == current.end()) note(key, line, "");
      else if (it->second != line) note(key, line, it->second);
    }
    const std::set<std::string> defaults(s.identity_defaults.begin(), s.identity_defaults.end());
    for (const auto& [key, line] : current)
      if (!saved.count(key) && !defaults.count(line)) note(key, "", line);
    if (!differences.empty()) {
      std::string message = path + ": this checkpoint belongs to another training; it differs in";
      for (const auto& d : differences) message += "\n  " + d;
      message += "\n(resume with the same scenario, --set overrides and --seed, or train into a new --out folder)";
      throw CheckpointError(message);
    }

    TrainingProgress p;
    p.epoch = static_cast<uint32_t>(r.integer("epoch"));
    p.samples = static_cast<uint64_t>(r.integer("samples"));
    p.wall_s = r.number("wall_s");
    p.learning_rate = r.number("learning_rate");
    p.env_seed_epoch = static_cast<uint32_t>(r.integer("env_seed_epoch"));
    {
      const torch::Tensor snapshot = r.tensor("environment_snapshot");
      if (snapshot.scalar_type() != torch::kUInt8 || snapshot.dim() != 1 || !storage_covers(snapshot))
        throw CheckpointError(path + ": entry 'environment_snapshot' is not a byte vector");
      const torch::Tensor bytes = snapshot.contiguous();
      p.environment_snapshot.assign(bytes.data_ptr<uint8_t>(), bytes.data_ptr<uint8_t>() + bytes.numel());
    }
    p.mean_return = r.number("mean_return");
    p.mean_episode_length = r.number("mean_episode_length");
    p.quality_met_epoch = static_cast<uint32_t>(r.integer("quality_met_epoch"));
    if (p.env_seed_epoch > p.epoch) throw CheckpointError(path + ": inconsistent epochs");

    load_module_checked(*s.networks, r.sub("networks"), path);
    if (s.averaged_actor) load_module_checked(*s.averaged_actor, r.sub("averaged_actor"), path);
    torch::serialize::InputArchive optimizer = r.sub("optimizer");
    s.optimizer->load(optimizer);
    read_normalizer(r.sub("observation_stats"), path, "observation_stats", *s.observation_stats);
    read_normalizer(r.sub("value_stats"), path, "value_stats", *s.value_stats);
    const torch::Tensor generator_state = r.tensor("generator");
    if (!storage_covers(generator_state)) throw CheckpointError(path + ": entry 'generator' holds less data than its shape says");
    s.generator.set_state(generator_state);
    *s.progress = std::move(p);
  } catch (...) {
    rethrow_as_invalid_checkpoint(path);
  }
  return warnings;
}

std::vector<std::string> checkpoint_identity(const std::string& path) {
  torch::serialize::InputArchive archive = open_checkpoint_payload(path);
  try {
    const c10::IValue identity = Reader(archive, path).value("identity");
    if (!identity.isList()) throw CheckpointError(path + ": entry 'identity' is not a list");
    std::vector<std::string> lines;
    for (const auto& item : identity.toListRef()) {
      if (!item.isString()) throw CheckpointError(path + ": entry 'identity' is not a list of strings");
      lines.push_back(item.toStringRef());
    }
    return lines;
  } catch (...) {
    rethrow_as_invalid_checkpoint(path);
  }
}

}  // namespace recoil::learning

namespace recoil::learning {

void load_checkpoint_networks(const std::string& path, ActorCritic& networks) {
  torch::serialize::InputArchive archive = open_checkpoint_payload(path);
  try {
    load_module_checked(*networks, Reader(archive, path).sub("networks"), path);
  } catch (...) {
    rethrow_as_invalid_checkpoint(path);
  }
}

}  // namespace recoil::learning
