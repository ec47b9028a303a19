// The environment's state apart from its model: snapshot(), restore(), the
// model description a snapshot is checked against, and the episode clocks.
#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>
#include <sstream>

#include "recoil/core/number_text.hpp"
#include "recoil/core/state_snapshot.hpp"
#include "recoil/core/vec_env.hpp"
#include "byte_record.hpp"
#include "vec_env_internal.hpp"

namespace recoil {

namespace {

// Every EnvBuffers member is in the list (the snapshot saves the list).
constexpr size_t kListedBuffers = [] {
  EnvBuffers b;
  size_t n = 0;
  for_each_env_buffer(b, [&](const char*, auto&) { ++n; });
  return n;
}();
static_assert(sizeof(EnvBuffers) == kListedBuffers * sizeof(std::vector<double>),
              "a member of EnvBuffers is missing from for_each_env_buffer (vec_env.hpp): add it there");

std::string value_text(const toml::node& node);

std::string table_text(const toml::table& table) {
  std::string out = "{";
  for (const auto& [key, value] : table) out += (out.size() > 1 ? ", " : "") + std::string(key.str()) + " = " + value_text(value);
  return out + "}";
}

std::string value_text(const toml::node& node) {
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + value_text(*a->get(i));
    return out + "]";
  }
  if (const auto* t = node.as_table()) return table_text(*t);
  if (const auto* d = node.as_floating_point()) return number_text(d->get());
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
  std::ostringstream out;
  node.visit([&](auto&& leaf) { out << leaf; });
  return out.str();
}

void flatten(const toml::table& table, const std::string& prefix, std::vector<std::string>& lines) {
  for (const auto& [key, node] : table) {
    const std::string name = prefix + std::string(key.str());
    if (const toml::table* child = node.as_table())
      flatten(*child, name + ".", lines);
    else
      lines.push_back(name + " = " + value_text(node));
  }
}

// Scenario keys that do not change what a state means: the seed only draws
// the initial random streams (the state carries the streams), results do not
// depend on the thread count, episodes is a rollout's count, name a label.
// The plugin slots (and where the plugins were found) are described from
// their instances instead; [train], [eval] and [sweep] belong to other commands.
bool outside_the_model(const std::string& key) {
  return key == "scenario.seed" || key == "scenario.threads" || key == "scenario.episodes" || key == "scenario.name";
}
bool outside_the_model_table(const std::string& key) {
  return key == "disturbance" || key == "trigger" || key == "controller" || key == "policy" || key == "plugins" ||
         key == "train" || key == "eval" || key == "sweep";
}

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += line + "\n";
  return text;
}

std::string key_of(const std::string& line) { return line.substr(0, line.find(" = ")); }

// "\n  key: snapshot has X, this environment has Y" for the first differences,
// in the order of the description (a plugin's name before its settings).
std::string model_differences(const std::string& stored_text, const std::vector<std::string>& current) {
  std::vector<std::string> stored;
  std::istringstream in(stored_text);
  for (std::string line; std::getline(in, line);) stored.push_back(line);
  std::map<std::string, std::string> stored_lines, current_lines;
  for (const auto& line : stored) stored_lines[key_of(line)] = line;
  for (const auto& line : current) current_lines[key_of(line)] = line;
  auto value = [](const std::map<std::string, std::string>& lines, const std::string& key) {
    auto it = lines.find(key);
    return it == lines.end() ? std::string("(absent)") : it->second.substr(key.size() + 3);
  };
  std::vector<std::string> keys;
  for (const auto& line : stored) {
    const std::string key = key_of(line);
    if (!current_lines.count(key) || current_lines[key] != line) keys.push_back(key);
  }
  for (const auto& line : current)
    if (!stored_lines.count(key_of(line))) keys.push_back(key_of(line));
  constexpr size_t kShown = 8;
  std::string text;
  for (size_t i = 0; i < keys.size() && i < kShown; ++i)
    text += "\n  " + keys[i] + ": snapshot has " + value(stored_lines, keys[i]) + ", this environment has " +
            value(current_lines, keys[i]);
  if (keys.size() > kShown) text += "\n  (and " + std::to_string(keys.size() - kShown) + " more)";
  return text;
}

// Episodes that ended in the last step, as bytes: env, episode, steps (u32),
// return (f64), end (u8), time (f64), detail (u32 size, bytes).
std::vector<uint8_t> encode_episodes(const std::vector<EpisodeSummary>& episodes) {
  using byte_record::append;
  using byte_record::put;
  std::vector<uint8_t> out;
  for (const EpisodeSummary& e : episodes) {
    put(out, e.env);
    put(out, e.episode);
    put(out, e.steps);
    put(out, e.return_sum);
    put(out, static_cast<uint8_t>(e.end));
    put(out, e.time_s);
    put(out, static_cast<uint32_t>(e.detail.size()));
    append(out, e.detail.data(), e.detail.size());
  }
  return out;
}

std::vector<EpisodeSummary> decode_episodes(std::span<const uint8_t> bytes, uint32_t num_envs) {
  std::vector<EpisodeSummary> episodes;
  size_t at = 0;
  auto take = [&](auto& value) {
    if (bytes.size() - at < sizeof(value)) throw SnapshotError("state snapshot: its list of ended episodes is cut short");
    std::memcpy(&value, bytes.data() + at, sizeof(value));
    at += sizeof(value);
  };
  while (at < bytes.size()) {
    EpisodeSummary e;
    uint8_t end = 0;
    uint32_t detail_size = 0;
    take(e.env);
    take(e.episode);
    take(e.steps);
    take(e.return_sum);
    take(end);
    take(e.time_s);
    take(detail_size);
    if (e.env >= num_envs || end > static_cast<uint8_t>(EpisodeEnd::diverged) || bytes.size() - at < detail_size)
      throw SnapshotError("state snapshot: its list of ended episodes is corrupt");
    e.end = static_cast<EpisodeEnd>(end);
    e.detail.assign(reinterpret_cast<const char*>(bytes.data() + at), detail_size);
    at += detail_size;
    episodes.push_back(std::move(e));
  }
  return episodes;
}

}  // namespace

// The order of the records; a plugin slot (any number of them, in slot
// order) is two arrays here, a new buffer one line in for_each_env_buffer.
template <class Env, class F>
void VecEnv::for_each_state_array(Env& env, F&& f) {
  for_each_env_buffer(env.buffers_, f);
  for (size_t k = 0; k < env.slots_.size(); ++k) {
    const std::string label = env.slot_label(k);
    f((label + ".state").c_str(), env.slots_[k]->state);
    f((label + ".rng").c_str(), env.slots_[k]->rng);
    // What each disturbance stated at reset: the tank drains by the shots that state one.
    f((label + ".shot_impulse_body_n_s").c_str(), env.slots_[k]->shot_impulse_body_n_s);
    f((label + ".shot_duration_s").c_str(), env.slots_[k]->shot_duration_s);
  }
  f("initial_rng", env.initial_rng_);
  f("noise_rng", env.noise_rng_);
  f("episode_variation_rng", env.episode_variation_rng_);
}

// "trigger", or "disturbance.1" for a second slot of one kind.
std::string VecEnv::slot_label(size_t k) const {
  const recoil_plugin_kind kind = slots_[k]->instance->descriptor().kind;
  size_t before = 0;
  for (size_t j = 0; j < k; ++j) before += slots_[j]->instance->descriptor().kind == kind;
  return std::string(kind_name(kind)) + (before ? "." + std::to_string(before) : "");
}

std::vector<std::string> VecEnv::model_description() const {
  std::vector<std::string> scenario_lines;
  for (const auto& [key, node] : scenario_.resolved) {
    const std::string name(key.str());
    if (outside_the_model_table(name)) continue;
    if (const toml::table* table = node.as_table())
      flatten(*table, name + ".", scenario_lines);
    else
      scenario_lines.push_back(name + " = " + value_text(node));
  }
  std::erase_if(scenario_lines, [](const std::string& line) { return outside_the_model(key_of(line)); });
  std::sort(scenario_lines.begin(), scenario_lines.end());

  std::vector<std::string> lines = {"num_envs = " + std::to_string(num_envs_),
                                    "observation_size = " + std::to_string(observation_size_),
                                    "bullet.body_state_doubles = " + std::to_string(BulletWorld::kBodyStateDoubles)};
  lines.insert(lines.end(), scenario_lines.begin(), scenario_lines.end());
  for (size_t k = 0; k < slots_.size(); ++k) {
    const PluginInstance& plugin = *slots_[k]->instance;
    const std::string label = slot_label(k);
    lines.push_back(label + ".plugin = " + plugin.descriptor().name);
    lines.push_back(label + ".version = " + plugin.descriptor().version);
    lines.push_back(label + ".state_doubles_per_env = " + std::to_string(slots_[k]->state_size));
    std::vector<std::string> config;
    flatten(plugin.config().resolved, label + ".config.", config);
    lines.insert(lines.end(), config.begin(), config.end());
  }
  return lines;
}

uint64_t VecEnv::model_hash() const {
  const std::string text = joined(model_description());
  return fnv1a64(text.data(), text.size());
}

std::vector<uint8_t> VecEnv::snapshot() const {
  const std::string model = joined(model_description());
  SnapshotWriter writer;
  writer.add("model", model.data(), model.size());
  for_each_state_array(*this, [&](const char* name, const auto& values) { writer.add(name, values); });
  std::vector<double> bodies(static_cast<size_t>(num_envs_) * BulletWorld::kBodyStateDoubles);
  for (const auto& chunk : chunks_)
    for (uint32_t local = 0; local < chunk->count; ++local)
      chunk->world->save_body(static_cast<int>(local),
                              &bodies[static_cast<size_t>(chunk->first + local) * BulletWorld::kBodyStateDoubles]);
  writer.add("bullet.bodies", bodies);
  writer.add("ended_episodes", encode_episodes(ended_));
  return writer.finish(fnv1a64(model.data(), model.size()));
}

void VecEnv::restore(std::span<const uint8_t> bytes) {
  // Everything is read and checked before anything is written: a refused
  // snapshot leaves the environment as it was.
  SnapshotReader reader(bytes);
  const std::vector<std::string> model_lines = model_description();
  const std::string model = joined(model_lines);
  const std::span<const uint8_t> stored_model = reader.next<char>("model", SnapshotReader::kAnyCount);
  const std::string stored(reinterpret_cast<const char*>(stored_model.data()), stored_model.size());
  if (reader.model_hash() != fnv1a64(model.data(), model.size()) || stored != model)
    throw SnapshotError("this state snapshot belongs to another environment model; it differs in" +
                        model_differences(stored, model_lines));
  std::vector<std::span<const uint8_t>> arrays;
  for_each_state_array(*this, [&](const char* name, auto& values) {
    using T = typename std::decay_t<decltype(values)>::value_type;
    arrays.push_back(reader.next<T>(name, values.size()));
  });
  const std::span<const uint8_t> bodies =
      reader.next<double>("bullet.bodies", static_cast<size_t>(num_envs_) * BulletWorld::kBodyStateDoubles);
  std::vector<EpisodeSummary> ended =
      decode_episodes(reader.next<uint8_t>("ended_episodes", SnapshotReader::kAnyCount), num_envs_);
  reader.finish();

  size_t i = 0;
  for_each_state_array(*this, [&](const char*, auto& values) { copy_record(arrays[i++], values); });
  std::vector<double> body(BulletWorld::kBodyStateDoubles);
  for (const auto& chunk : chunks_)
    for (uint32_t local = 0; local < chunk->count; ++local) {
      const size_t offset = static_cast<size_t>(chunk->first + local) * BulletWorld::kBodyStateDoubles * sizeof(double);
      std::memcpy(body.data(), bodies.data() + offset, body.size() * sizeof(double));
      chunk->world->load_body(static_cast<int>(local), body.data());
      const uint32_t e = chunk->first + local;
      chunk->world->set_mass_properties(static_cast<int>(local), buffers_.mass_kg[e], &buffers_.inertia_kg_m2[3 * e]);
    }
  ended_ = std::move(ended);
}

void VecEnv::stagger_episode_clocks(const std::vector<uint32_t>& start_step) {
  const uint32_t episode_steps = scenario_.timing.episode_steps;
  if (start_step.size() != num_envs_)
    throw std::invalid_argument("stagger_episode_clocks: " + std::to_string(start_step.size()) + " start steps for " +
                                std::to_string(num_envs_) + " environments");
  for (uint32_t e = 0; e < num_envs_; ++e)
    if (start_step[e] >= episode_steps)
      throw std::invalid_argument("stagger_episode_clocks: start step " + std::to_string(start_step[e]) + " of env " +
                                  std::to_string(e) + " is not inside its episode of " + std::to_string(episode_steps) +
                                  " steps");
  EnvBuffers& b = buffers_;
  for (uint32_t e = 0; e < num_envs_; ++e) {
    b.step_in_episode[e] = start_step[e];
    b.time_s[e] = scenario_.timing.policy_dt_s * start_step[e];
  }
}

}  // namespace recoil
