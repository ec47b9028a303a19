#include "recoil/pipeline/eval_config.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/path_resolution.hpp"
#include "recoil/core/scenario.hpp"
#include "recoil/core/table_reader.hpp"

namespace recoil::pipeline {

namespace fs = std::filesystem;

Setting parse_setting(const std::string& assignment, const std::string& what) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw std::invalid_argument(what + " " + assignment + ": expected key=value");
  Setting setting{assignment.substr(0, eq), false, assignment,
                  what.ends_with(":") ? what.substr(0, what.size() - 1) : what};
  const std::string text = assignment.substr(eq + 1);
  // The hints name the option only when it is --set: a --policy's keys come from its text or its file.
  const bool from_set = what == "--set";
  if (text.find_first_of("\r\n") != std::string::npos)
    // TOML would read the next line as another key and drop it from view.
    throw std::invalid_argument(what + " " + setting.key + ": the value has a line break; " +
                                (from_set ? "--set sets one key to a one-line value" : "a key takes a one-line value"));
  for (size_t start = 0;;) {
    const auto dot = setting.key.find('.', start);
    if (setting.key.compare(start, dot == std::string::npos ? std::string::npos : dot - start, "") == 0)
      throw std::invalid_argument(what + " " + assignment + ": empty key in '" + setting.key + "'");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  toml::table holder;
  try {
    holder = toml::parse("v = " + text, std::string_view("--set"));
  } catch (const toml::parse_error&) {
    holder.insert_or_assign("v", text);  // bare words are strings
  }
  const toml::node& value = *holder.get("v");
  bool holds_table = value.is_table();
  if (const toml::array* array = value.as_array())
    for (const auto& item : *array) holds_table |= item.is_table() || item.is_array_of_tables();
  if (holds_table)
    throw std::invalid_argument(what + " " + setting.key + ": the value is a table; " +
                                (from_set ? "--set sets one key: " + setting.key + ".<key>=value"
                                          : std::string("a plugin's config key takes one value, not a table")));
  if (const auto* s = value.as_string()) setting.value = s->get();
  else if (const auto* i = value.as_integer()) setting.value = i->get();
  else if (const auto* f = value.as_floating_point()) setting.value = f->get();
  else if (const auto* b = value.as_boolean()) setting.value = b->get();
  else if (const auto* a = value.as_array()) setting.value = *a;
  else setting.value = text;  // dates and times: no scenario key takes one; the reader says so
  return setting;
}

void apply_setting(toml::table& document, const Setting& setting) {
  toml::table holder;
  std::visit([&](const auto& v) { holder.insert_or_assign("v", v); }, setting.value);
  Diagnostics diagnostics;
  set_document_key(document, setting.key, *holder.get("v"), diagnostics, setting.origin);
  if (!diagnostics.empty()) throw std::invalid_argument(diagnostics.messages().front());
}

PolicyChoice parse_policy_choice(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--policy " + text + ": expected NAME=path/policy.pt, NAME=plugin:<name>, NAME=path.so or NAME=path/policy.toml");
  PolicyChoice choice;
  choice.name = text.substr(0, eq);
  choice.given = text.substr(eq + 1);
  const std::string& what = choice.given;
  if (what.rfind("plugin:", 0) == 0) {
    // plugin:<name>[,key=value...]: the keys go to the plugin's config table.
    std::stringstream parts(what.substr(7));
    std::string part;
    std::getline(parts, part, ',');
    choice.source = PolicySource::plugin;
    choice.path = part;
    while (std::getline(parts, part, ',')) choice.plugin_config.push_back(parse_setting("policy.config." + part, "--policy " + text + ":"));
  } else if (what.ends_with(".so")) {
    choice.source = PolicySource::shared_object;
    choice.path = fs::absolute(what).string();
  } else if (what.ends_with(".toml")) {
    // A policy plugin and its settings in a file of their own: [policy] plugin = ..., [policy.config] keys.
    const std::string where = "--policy " + text + ": " + what;
    toml::table file;
    std::string contents;
    try {
      contents = read_input_file(what, "policy file", kMaxScenarioFileBytes);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument("--policy " + text + ": " + e.what());  // "PATH: why"
    }
    try {
      file = toml::parse(contents, what);
    } catch (const toml::parse_error& e) {
      throw std::invalid_argument(where + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
    }
    for (const auto& [key, node] : file)
      if (key.str() != "policy")
        throw std::invalid_argument(where + ": only a [policy] table may be given, not '" + std::string(key.str()) + "'");
    const toml::table* policy = file["policy"].as_table();
    const auto plugin = policy ? (*policy)["plugin"].value<std::string>() : std::nullopt;
    if (!plugin) throw std::invalid_argument(where + ": [policy] plugin = \"<name>\" is required");
    choice.source = PolicySource::plugin;
    choice.path = *plugin;
    for (const auto& [key, node] : *policy) {
      if (key.str() == "plugin") continue;
      const toml::table* config = node.as_table();
      if (key.str() != "config" || !config)
        throw std::invalid_argument(where + ": [policy] holds only plugin and [policy.config]");
      for (const auto& [name, value] : *config) {
        // The value as the file typed it, not formatted back to text and read again.
        const std::string key = "policy.config." + std::string(name.str());
        Setting setting{key, false, key, node_location(what, value)};  // origin: the policy file's line
        bool holds_table = value.is_table();
        if (const toml::array* array = value.as_array()) {
          for (const auto& item : *array) holds_table |= item.is_table() || item.is_array_of_tables();
          setting.value = *array;
        } else if (const auto* v = value.as_string()) setting.value = v->get();
        else if (const auto* i = value.as_integer()) setting.value = i->get();
        else if (const auto* f = value.as_floating_point()) setting.value = f->get();
        else if (const auto* b = value.as_boolean()) setting.value = b->get();
        else holds_table = true;  // a date or time: no plugin key takes one
        if (holds_table)
          throw std::invalid_argument(where + ": " + key + ": the value is a table; a plugin's config key takes one value (" +
                                      setting.origin + ")");
        std::ostringstream given;  // "v = <value>", for the report and messages only
        given << toml::toml_formatter(toml::table{{"v", value}});
        setting.given = key + "=" + given.str().substr(4);
        choice.plugin_config.push_back(std::move(setting));
      }
    }
  } else {
    if (!fs::exists(what)) throw std::invalid_argument("--policy " + text + ": no file " + what);
    try {
      check_input_file(what, "policy file", kMaxPolicyFileBytes);  // a folder, /dev/zero: said now, naming the file
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument("--policy " + text + ": " + e.what());
    }
    choice.source = PolicySource::policy_file;
    choice.path = fs::absolute(what).string();
  }
  return choice;
}

void add_policy_setting(PolicyChoice& policy, const std::string& key_value, const std::string& origin) {
  const auto eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument(policy.name + ": policy override '" + key_value + "': expected dotted.key=value");
  const std::string key = key_value.substr(0, eq);
  // What the policy flies with may differ; what decides the episodes and the
  // airframe may not, or the policies would not meet the same episodes.
  for (const char* shared : {"scenario.", "initial.", "shot.", "disturbance.", "timing.", "reward.", "airframe.", "aim."})
    if (key.rfind(shared, 0) == 0)
      throw std::invalid_argument(policy.name + ": policy override '" + key_value + "': " + shared +
                                  "* decides the shared episodes; set it for every policy (--set) instead");
  if (key == "policy.plugin")  // the policy's slot is its --policy (or [[eval.policy]] file)
    throw std::invalid_argument(policy.name + ": policy override '" + key_value +
                                "': the policy is chosen by its --policy NAME=... (or file = in [[eval.policy]])");
  policy.settings.push_back(parse_setting(key_value, origin.empty() ? "--policy-set " + policy.name : origin));
}

namespace {

PolicyChoice* named(std::vector<PolicyChoice>& policies, const std::string& text, char separator) {
  const auto at = text.find(separator);
  if (at == std::string::npos) return nullptr;
  for (auto& policy : policies)
    if (policy.name.size() == at && text.compare(0, at, policy.name) == 0) return &policy;
  return nullptr;
}

// A train_log.csv as `recoil train` writes it: the samples and mean_return
// columns and at least one row whose cells there are numbers ("nan" allowed:
// epochs without a finished episode).
void check_train_log(const std::string& name, const std::string& path) {
  const std::string where = "--train-log " + name + "=" + path + ": ";
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::invalid_argument(where + "no such file");
  std::ifstream in;
  try {
    in = open_input_file(path, "training log", kMaxRunTableBytes);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument("--train-log " + name + "=" + e.what());  // "PATH: why"
  }
  std::string header;
  if (!in || !std::getline(in, header)) throw std::invalid_argument(where + "cannot read it, or it is empty");
  std::vector<std::string> columns;
  for (std::stringstream h(header); std::getline(h, header, ',');) columns.push_back(header);
  const auto column = [&](const char* column_name) {
    const auto it = std::find(columns.begin(), columns.end(), column_name);
    if (it == columns.end()) throw std::invalid_argument(where + "not a train_log.csv (no column '" + column_name + "')");
    return static_cast<size_t>(it - columns.begin());
  };
  const size_t samples = column("samples"), mean_return = column("mean_return");
  size_t rows = 0, line_number = 1;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    for (std::stringstream l(line); std::getline(l, line, ',');) cells.push_back(line);
    for (size_t c : {samples, mean_return}) {
      double value = 0;
      const std::string cell = c < cells.size() ? cells[c] : "";
      const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (cell.empty() || error != std::errc() || end != cell.data() + cell.size())
        throw std::invalid_argument(where + "line " + std::to_string(line_number) + ": " + columns[c] + " '" + cell +
                                    "' is not a number");
    }
    ++rows;
  }
  if (rows == 0) throw std::invalid_argument(where + "no epochs in it");
}

}  // namespace

void add_policy_setting(std::vector<PolicyChoice>& policies, const std::string& text) {
  PolicyChoice* target = named(policies, text, ':');
  if (!target)
    throw std::invalid_argument("--policy-set " + text + ": expected NAME:key=value with NAME one of the --policy names");
  add_policy_setting(*target, text.substr(target->name.size() + 1));
}

void add_train_log(std::vector<PolicyChoice>& policies, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--train-log " + text + ": expected NAME=train_log.csv");
  PolicyChoice* target = named(policies, text, '=');
  if (!target) {
    std::string names;
    for (const auto& p : policies) names += (names.empty() ? "" : ", ") + p.name;
    throw std::invalid_argument("--train-log " + text + ": no --policy named '" + text.substr(0, eq) +
                                "' (policies: " + names + ")");
  }
  target->train_log = text.substr(eq + 1);
}

void attach_policy_records(std::vector<PolicyChoice>& policies, const PolicyRecordReader& read) {
  std::vector<std::shared_ptr<const PolicyRecord>> read_already;
  for (PolicyChoice& policy : policies) {
    if (policy.source != PolicySource::policy_file || policy.record || !read) continue;
    for (const auto& record : read_already)
      if (record->file == policy.path) policy.record = record;
    if (policy.record) continue;
    PolicyRecord record = read(policy.path);
    record.file = policy.path;
    policy.record = read_already.emplace_back(std::make_shared<const PolicyRecord>(std::move(record)));
  }
}

void check_eval_config(const EvalConfig& config) {
  const auto& policies = config.policies;
  for (size_t i = 0; i < policies.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (policies[i].name == policies[j].name)
        throw std::invalid_argument("--policy " + policies[i].name + ": two policies of that name; names label the tables");
  for (const auto& policy : policies)
    if (!policy.train_log.empty()) check_train_log(policy.name, policy.train_log);
}

namespace {

// One [[eval.policy]] entry; paths relative to the scenario's folder.
void read_policy_entry(const toml::table* entry, const std::string& where, const Scenario& scenario,
                       Diagnostics& diagnostics, EvalConfig& config) {
  toml::table resolved;
  TableReader reader(entry, where, scenario.file, diagnostics, resolved);
  const std::string name = reader.text("name", "");
  std::string file = reader.text("file", "");
  std::string train_log = reader.text("train_log", "");
  const std::vector<std::string> own = reader.text_list("set");
  reader.finish();
  if (name.empty() || file.empty()) {
    diagnostics.error(reader.location("name") + ": every [[eval.policy]] needs a name and a file");
    return;
  }
  auto near_scenario = [&](const std::string& path) { return resolve_near(scenario.base_dir, path); };
  if (file.rfind("plugin:", 0) != 0) {
    file = near_scenario(file);
    if (!fs::exists(file)) {
      diagnostics.error(reader.location("file") + ": " + name + ": no file " + file);
      return;
    }
  }
  PolicyChoice choice;
  try {
    choice = parse_policy_choice(name + "=" + file);
  } catch (const std::invalid_argument& e) {
    diagnostics.error(reader.location("file") + ": " + e.what());
    return;
  }
  for (const auto& key_value : own) {
    try {
      add_policy_setting(choice, key_value, node_location(scenario.file, *reader.take("set")));
    } catch (const std::invalid_argument& e) {
      diagnostics.error(reader.location("set") + ": " + e.what());
    }
  }
  if (!train_log.empty()) {
    choice.train_log = near_scenario(train_log);
    if (!fs::exists(choice.train_log)) diagnostics.error(reader.location("train_log") + ": no file " + choice.train_log);
  }
  config.policies.push_back(std::move(choice));
}

}  // namespace

EvalConfig read_eval_config(const Scenario& scenario, bool require_policies) {
  Diagnostics diagnostics;
  toml::table resolved;
  const toml::table* section = scenario.document["eval"].as_table();
  TableReader reader(section, "eval", scenario.file, diagnostics, resolved);
  EvalConfig config;
  config.episodes = static_cast<uint32_t>(reader.integer("episodes", 8, Range::between(1, 10000)));
  const std::string suite = reader.text("robustness_suite", "");
  if (!suite.empty()) {
    config.robustness_suite = resolve_near(scenario.base_dir, suite);
    std::error_code ec;
    if (!fs::is_regular_file(config.robustness_suite, ec))
      diagnostics.error(reader.location("robustness_suite") + ": no file " + config.robustness_suite);
  }
  reader.accept("policy");
  reader.finish();
  const toml::array* entries = nullptr;
  if (const toml::node* policies = section ? section->get("policy") : nullptr) {
    entries = policies->as_array();
    if (!entries || !entries->is_array_of_tables())
      diagnostics.error(node_location(scenario.file, *policies) + ": eval.policy: expected [[eval.policy]] tables");
    for (size_t i = 0; entries && i < entries->size(); ++i)
      read_policy_entry((*entries)[i].as_table(), "eval.policy[" + std::to_string(i) + "]", scenario, diagnostics,
                        config);
  }
  if (require_policies && (!entries || entries->empty()))
    diagnostics.error(scenario.file + ": eval.policy: names no policy; `recoil run` evaluates the [[eval.policy]] entries");
  diagnostics.throw_if_any();
  return config;
}

}  // namespace recoil::pipeline
