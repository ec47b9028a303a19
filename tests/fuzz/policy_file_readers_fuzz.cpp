// libFuzzer target: the readers of policy.pt (the mlp plugin's input) and
// checkpoint.pt (--resume). The first byte picks what the rest is:
//   0: a policy file's bytes        1: a checkpoint's bytes
//   2: the fields of a policy file, written by libtorch as `recoil train`
//      would, so the checks of the values (sizes, shapes, statistics) are
//      reached past the archive format
// Anything but a PolicyFileError or CheckpointError is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <ATen/Parallel.h>
#include <torch/optim/adam.h>
#include <torch/serialize/output-archive.h>

#include "recoil/learning/checkpoint.hpp"
#include "recoil/learning/policy_file.hpp"

namespace {

using namespace recoil::learning;

const std::string& scratch_file() {
  static const std::string path = [] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp && *tmp ? tmp : "/tmp") + "/recoil_fuzz_" + std::to_string(::getpid()) + ".pt";
  }();
  return path;
}

void write(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// Reads fixed-size values from the input, zeros once it runs out.
class Fields {
 public:
  Fields(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  template <class T>
  T take() {
    T value{};
    const size_t n = std::min(sizeof(T), size_ - std::min(size_, at_));
    if (n) std::memcpy(&value, data_ + at_, n);
    at_ += sizeof(T);
    return value;
  }

 private:
  const uint8_t* data_;
  size_t size_, at_ = 0;
};

void structured_policy(const uint8_t* data, size_t size) {
  Fields f(data, size);
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(f.take<uint8_t>() % 8 ? kPolicyFormat : "other")));
  archive.write("format_version", c10::IValue(static_cast<int64_t>(f.take<uint8_t>() % 8 ? kPolicyFormatVersion : 7)));
  const auto small = [&] { return static_cast<int64_t>(f.take<int16_t>()); };
  const int64_t history = f.take<uint8_t>() % 4 ? f.take<uint8_t>() % 3 : small();
  archive.write("observation_size", c10::IValue(f.take<uint8_t>() % 4 ? 19 * (history + 1) : small()));
  archive.write("history_steps", c10::IValue(history));
  archive.write("action_size", c10::IValue(f.take<uint8_t>() % 4 ? int64_t{3} : small()));
  std::vector<int64_t> hidden;
  const int layers = f.take<uint8_t>() % 4;
  // Mostly small widths; sometimes any 32-bit one (a corrupt or hostile header).
  for (int i = 0; i < layers; ++i) hidden.push_back(f.take<uint8_t>() % 8 ? f.take<uint8_t>() % 24 : f.take<int32_t>());
  archive.write("hidden_sizes", c10::IValue(c10::List<int64_t>(hidden)));
  static const char* const activations[] = {"elu", "relu", "tanh", "selu", ""};
  archive.write("activation", c10::IValue(std::string(activations[f.take<uint8_t>() % 5])));
  archive.write("observes_trigger", c10::IValue(static_cast<bool>(f.take<uint8_t>() & 1)));
  for (const char* key : {"max_collective_thrust_n", "max_body_rate_rad_s", "policy_dt_s", "observation_clip"})
    archive.write(key, c10::IValue(f.take<double>()));
  archive.write("normalize_observation", c10::IValue(static_cast<bool>(f.take<uint8_t>() & 1)));
  archive.write("trained_on", c10::IValue(std::string("fuzz")));
  const int64_t statistics = f.take<uint8_t>() % 4 ? 19 * (history + 1) : f.take<uint8_t>();
  archive.write("observation_mean", torch::zeros({std::max<int64_t>(0, statistics)}, torch::kFloat64));
  archive.write("observation_variance", torch::ones({std::max<int64_t>(0, statistics)}, torch::kFloat64));
  torch::serialize::OutputArchive actor;
  int64_t in = 19 * (history + 1);
  std::vector<int64_t> widths;
  for (int64_t w : hidden) widths.push_back(std::clamp<int64_t>(w, 0, 24));
  widths.push_back(3);
  for (size_t layer = 0; layer < widths.size(); ++layer) {
    const int64_t out = widths[layer] + (f.take<uint8_t>() % 16 == 0 ? 1 : 0);  // now and then a wrong shape
    actor.write("weight" + std::to_string(layer), torch::zeros({out, std::max<int64_t>(0, in)}), false);
    actor.write("bias" + std::to_string(layer), torch::zeros({out}), false);
    in = out;
  }
  archive.write("actor", actor);
  archive.write("checksum", c10::IValue(f.take<int64_t>()));
  archive.save_to(scratch_file());
  try {
    load_policy_file(scratch_file());
  } catch (const PolicyFileError&) {
  }
}

void checkpoint(const uint8_t* data, size_t size) {
  write(scratch_file(), data, size);
  try {
    // Past the identity check with the file's own identity, to reach the rest.
    CheckpointState state;
    state.identity = checkpoint_identity(scratch_file());
    state.networks = ActorCritic(19, 3, std::vector<int64_t>{16, 16}, Activation::elu, 0.0);
    torch::optim::Adam optimizer(state.networks->parameters(), torch::optim::AdamOptions(1e-3));
    RunningNormalizer observation_stats(19), value_stats(1);
    TrainingProgress progress;
    state.optimizer = &optimizer;
    state.observation_stats = &observation_stats;
    state.value_stats = &value_stats;
    state.generator = at::make_generator<at::CPUGeneratorImpl>(1);
    state.progress = &progress;
    load_checkpoint(scratch_file(), state);
  } catch (const CheckpointError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  at::set_num_threads(1);  // one input at a time: a thread pool per call only costs time
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t mode = data[0] % 3;
  ++data;
  --size;
  if (mode == 0) {
    write(scratch_file(), data, size);
    try {
      load_policy_file(scratch_file());
    } catch (const PolicyFileError&) {
    }
  } else if (mode == 1) {
    checkpoint(data, size);
  } else {
    structured_policy(data, size);
  }
  return 0;
}
