// checkpoint.pt and policy.pt: round trips bit for bit, refusal of corrupt or
// foreign files, and the resume guarantee.
#include "recoil/learning/checkpoint.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "learning_fixture.hpp"
#include "recoil/core/vec_env.hpp"
#include "recoil/learning/policy_file.hpp"
#include "recoil/learning/privileged_facts.hpp"
#include "recoil/learning/train_config.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::learning {
namespace {

void expect_same_parameters(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) {
    const torch::Tensor* other = pb.find(item.key());
    ASSERT_NE(other, nullptr) << item.key();
    EXPECT_TRUE(torch::equal(item.value(), *other)) << item.key() << " differs";
  }
}

// A trainer-shaped state with Adam moments, statistics and progress.
struct State {
  ActorCritic networks{19, 3, std::vector<int64_t>{16, 8}, Activation::elu, 0.0};
  std::unique_ptr<torch::optim::Adam> optimizer;
  RunningNormalizer observation_stats{19}, value_stats{1};
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(11);
  TrainingProgress progress;

  explicit State(bool trained) {
    networks->initialize(generator);
    optimizer = std::make_unique<torch::optim::Adam>(networks->parameters(), torch::optim::AdamOptions(3e-4));
    if (!trained) return;
    for (int i = 0; i < 3; ++i) {  // a few steps so that Adam has moments
      const torch::Tensor x = torch::randn({32, 19}, generator);
      const torch::Tensor loss = networks->actor->forward(x).square().mean() + networks->critic->forward(x).mean() +
                                 networks->log_std.sum();
      optimizer->zero_grad();
      loss.backward();
      optimizer->step();
    }
    std::vector<float> rows(19 * 5);
    for (size_t i = 0; i < rows.size(); ++i) rows[i] = 0.37f * i - 3.f;
    observation_stats.update(rows.data(), 5);
    value_stats.update(rows.data(), 7);
    torch::randn({5}, generator);  // move the generator away from its seed
    progress.epoch = 7;
    progress.samples = 7 * 512;
    progress.wall_s = 12.5;
    progress.learning_rate = 2.5e-4;
    progress.env_seed_epoch = 5;
    progress.environment_snapshot = {0, 1, 2, 0xfe, 0x80, 0x7f, 3};
    progress.mean_return = 123.25;
    progress.mean_episode_length = 456.5;
  }
  CheckpointState view(std::vector<std::string> identity = {"scenario.seed = 1", "train.hidden_sizes = [ 16, 8 ]"}) {
    CheckpointState s;
    s.identity = std::move(identity);
    s.networks = networks;
    s.optimizer = optimizer.get();
    s.observation_stats = &observation_stats;
    s.value_stats = &value_stats;
    s.generator = generator;
    s.progress = &progress;
    return s;
  }
};

TEST(Checkpoint, SaveLoadRoundTripIsBitExact) {
  const std::string dir = test::scratch_folder("roundtrip");
  State saved(true);
  save_checkpoint(dir + "/checkpoint.pt", saved.view());

  State loaded(false);
  CheckpointState view = loaded.view();
  EXPECT_TRUE(load_checkpoint(dir + "/checkpoint.pt", view).empty());

  expect_same_parameters(*saved.networks, *loaded.networks);
  // Adam: the same next step from both, given the same gradient.
  for (State* s : {&saved, &loaded}) {
    torch::manual_seed(5);
    const torch::Tensor x = torch::randn({8, 19});
    s->optimizer->zero_grad();
    (s->networks->actor->forward(x).sum() + s->networks->critic->forward(x).sum() + s->networks->log_std.sum())
        .backward();
    s->optimizer->step();
  }
  expect_same_parameters(*saved.networks, *loaded.networks);
  EXPECT_DOUBLE_EQ(static_cast<torch::optim::AdamOptions&>(loaded.optimizer->param_groups()[0].options()).lr(), 3e-4);

  EXPECT_EQ(loaded.observation_stats.count(), saved.observation_stats.count());
  EXPECT_EQ(loaded.observation_stats.mean(), saved.observation_stats.mean());
  EXPECT_EQ(loaded.observation_stats.squared_deviations(), saved.observation_stats.squared_deviations());
  EXPECT_EQ(loaded.value_stats.mean(), saved.value_stats.mean());
  EXPECT_TRUE(torch::equal(torch::randn({4}, loaded.generator), torch::randn({4}, saved.generator)));

  const TrainingProgress& a = saved.progress;
  const TrainingProgress& b = loaded.progress;
  EXPECT_EQ(b.epoch, a.epoch);
  EXPECT_EQ(b.samples, a.samples);
  EXPECT_EQ(b.wall_s, a.wall_s);
  EXPECT_EQ(b.learning_rate, a.learning_rate);
  EXPECT_EQ(b.env_seed_epoch, a.env_seed_epoch);
  EXPECT_EQ(b.environment_snapshot, a.environment_snapshot);
  EXPECT_EQ(b.mean_return, a.mean_return);
  EXPECT_EQ(b.mean_episode_length, a.mean_episode_length);
}

TEST(Checkpoint, RefusesAnotherTrainingNamingTheDifference) {
  const std::string dir = test::scratch_folder("identity");
  State saved(true);
  save_checkpoint(dir + "/checkpoint.pt", saved.view());
  State other(false);
  CheckpointState view = other.view({"scenario.seed = 2", "train.hidden_sizes = [ 16, 8 ]"});
  try {
    load_checkpoint(dir + "/checkpoint.pt", view);
    FAIL() << "expected a CheckpointError";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.seed: checkpoint has 1, this run has 2"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(other.progress.epoch, 0u) << "nothing may be loaded from a refused checkpoint";
}

// The population's keys (train.population, _parallel, _selection_episodes,
// _selection_seed) change no member's training: a member of the field recipe
// resumes a checkpoint written before the recipe set them, or before they existed.
TEST(Checkpoint, ThePopulationKeysAreNotPartOfATrainingsIdentity) {
  toml::table document = default_training_document();
  auto* train = document["train"].as_table();
  ASSERT_NE(train, nullptr);
  train->insert_or_assign("population", 2);
  train->insert_or_assign("population_selection_episodes", 128);
  train->insert_or_assign("population_selection_seed", 5151);
  train->insert_or_assign("epochs", 2000);
  for (const std::string& line : training_identity(document))
    EXPECT_NE(line.rfind("train.population", 0), 0u) << line;
  EXPECT_EQ(training_identity(document), training_identity(default_training_document()));
}

// A checkpoint written before a [train] key existed resumes when this run
// has the key at its default (the behaviour from before it), and not when
// this run sets it otherwise. Before, every key added to recoil made every
// older training's checkpoint "another training".
TEST(Checkpoint, ResumesWithoutAKeyAddedSinceOnlyWhenThisRunHasItsDefault) {
  const std::string dir = test::scratch_folder("added_key");
  State saved(true);
  save_checkpoint(dir + "/checkpoint.pt", saved.view());
  const std::vector<std::string> defaults = training_identity(default_training_document());
  const std::string key = "train.learning_rate_anneal_from_epoch";
  const auto default_line = std::find_if(defaults.begin(), defaults.end(),
                                         [&](const std::string& line) { return line.rfind(key + " = ", 0) == 0; });
  ASSERT_NE(default_line, defaults.end());
  EXPECT_EQ(*default_line, key + " = 0");

  // ... and a scenario key the same way (reward.aim_exponent was added after this [train] key).
  const auto default_exponent = std::find_if(defaults.begin(), defaults.end(), [](const std::string& line) {
    return line.rfind("reward.aim_exponent = ", 0) == 0;
  });
  ASSERT_NE(default_exponent, defaults.end());
  EXPECT_EQ(*default_exponent, "reward.aim_exponent = 1.0");

  State at_default(false);
  CheckpointState view =
      at_default.view({"scenario.seed = 1", *default_line, *default_exponent, "train.hidden_sizes = [ 16, 8 ]"});
  view.identity_defaults = defaults;
  EXPECT_TRUE(load_checkpoint(dir + "/checkpoint.pt", view).empty());
  EXPECT_EQ(at_default.progress.epoch, 7u);

  State changed(false);
  CheckpointState other = changed.view({"scenario.seed = 1", key + " = 600", "train.hidden_sizes = [ 16, 8 ]"});
  other.identity_defaults = defaults;
  try {
    load_checkpoint(dir + "/checkpoint.pt", other);
    FAIL() << "expected a CheckpointError";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(key + ": checkpoint has (absent), this run has 600"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(changed.progress.epoch, 0u);
}

TEST(Checkpoint, RefusesOtherLayerSizes) {
  const std::string dir = test::scratch_folder("shapes");
  State saved(true);
  save_checkpoint(dir + "/checkpoint.pt", saved.view());
  // Same identity (a hand-made mismatch the identity did not catch), other network.
  State other(false);
  other.networks = ActorCritic(19, 3, std::vector<int64_t>{16, 9}, Activation::elu, 0.0);
  other.optimizer = std::make_unique<torch::optim::Adam>(other.networks->parameters(), torch::optim::AdamOptions(1e-3));
  CheckpointState view = other.view();
  EXPECT_THROW(load_checkpoint(dir + "/checkpoint.pt", view), CheckpointError);
}

TEST(Checkpoint, RefusesCorruptAndTruncatedFiles) {
  const std::string dir = test::scratch_folder("corrupt");
  State saved(true);
  save_checkpoint(dir + "/checkpoint.pt", saved.view());
  std::ifstream in(dir + "/checkpoint.pt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);

  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir + "/" + name, std::ios::binary) << content;
    return dir + "/" + name;
  };
  std::string flipped = bytes;
  for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64; ++i) flipped[i] = static_cast<char>(~flipped[i]);
  for (const std::string& path : {write("truncated.pt", bytes.substr(0, bytes.size() / 2)), write("flipped.pt", flipped),
                                  write("text.pt", "not a checkpoint\n"), dir + "/missing.pt"}) {
    State target(false);
    CheckpointState view = target.view();
    try {
      load_checkpoint(path, view);
      ADD_FAILURE() << path << " was accepted";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

// A folder given as a policy file was a raw "basic_filebuf::underflow" naming
// no file; /dev/zero was read for minutes until std::bad_alloc. Each is now
// refused before reading, in one line naming the file.
TEST(PolicyFile, AFolderADeviceAPipeOrAnOversizeFileIsRefusedNamingIt) {
  const std::string dir = test::scratch_folder("not_files");
  std::filesystem::create_directories(dir + "/policy_folder.pt");
  ASSERT_EQ(::mkfifo((dir + "/pipe.pt").c_str(), 0600), 0);
  std::ofstream(dir + "/huge.pt").close();
  std::filesystem::resize_file(dir + "/huge.pt", (uint64_t{256} << 20) + 1);  // sparse
  const auto policy_error = [](const std::string& path) {
    try {
      load_policy_file(path);
    } catch (const PolicyFileError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(policy_error(dir + "/policy_folder.pt"), dir + "/policy_folder.pt: is a folder, not a policy file");
  EXPECT_EQ(policy_error("/dev/zero"), "/dev/zero: is a device, pipe or socket, not a policy file (a regular file)");
  EXPECT_EQ(policy_error(dir + "/pipe.pt"), dir + "/pipe.pt: is a device, pipe or socket, not a policy file (a regular file)");
  EXPECT_EQ(policy_error(dir + "/huge.pt"),
            dir + "/huge.pt: 268435457 bytes: too large for a policy file (at most 268435456)");
  const auto checkpoint_error = [](const std::string& path) {
    State target(false);
    CheckpointState view = target.view();
    try {
      load_checkpoint(path, view);
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(checkpoint_error(dir + "/policy_folder.pt"), dir + "/policy_folder.pt: is a folder, not a checkpoint");
  EXPECT_EQ(checkpoint_error("/dev/zero"), "/dev/zero: is a device, pipe or socket, not a checkpoint (a regular file)");
}

// Versions 1 (the actions since the last environment rebuild, replayed) and
// 2 (no record of a quality stop): the outer archive has the same format
// name with the old version; each is refused saying what changed.
TEST(Checkpoint, RefusesOlderFormatVersionsSayingWhatChanged) {
  for (const int64_t version : {int64_t{1}, int64_t{2}}) {
    const std::string dir = test::scratch_folder("version" + std::to_string(version));
    torch::serialize::OutputArchive outer;
    outer.write("format", c10::IValue(std::string(kCheckpointFormat)));
    outer.write("format_version", c10::IValue(version));
    outer.write("payload_fnv1a64", c10::IValue(int64_t{0}));
    outer.write("payload", torch::zeros({8}, torch::kUInt8));
    outer.save_to(dir + "/checkpoint.pt");
    State target(false);
    CheckpointState view = target.view();
    try {
      load_checkpoint(dir + "/checkpoint.pt", view);
      FAIL() << "a version " << version << " checkpoint was accepted";
    } catch (const CheckpointError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("checkpoint format version " + std::to_string(version) + ", this build reads version 3"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find(version == 1 ? "replayed the actions" : "quality check"), std::string::npos) << what;
      EXPECT_NE(what.find("train again into a new --out folder"), std::string::npos) << what;
    }
  }
}

TEST(PolicyFile, RoundTripAndRefusals) {
  const std::string dir = test::scratch_folder("policy");
  auto generator = at::make_generator<at::CPUGeneratorImpl>(5);
  Mlp actor(38, std::vector<int64_t>{12, 7}, 3, Activation::tanh);
  actor->initialize(generator, 0.5);
  PolicyDescription d;
  d.observation_size = 38;
  d.history_steps = 1;
  d.hidden_sizes = {12, 7};
  d.activation = Activation::tanh;
  d.observes_trigger = false;
  d.max_collective_thrust_n = 30;
  d.max_body_rate_rad_s = 3;
  d.policy_dt_s = 0.01;
  std::vector<double> mean(38), variance(38);
  for (int k = 0; k < 38; ++k) mean[k] = 0.1 * k, variance[k] = 1.0 + k;
  save_policy_file(dir + "/policy.pt", d, actor, mean, variance);

  const PolicyFile loaded = load_policy_file(dir + "/policy.pt");
  EXPECT_EQ(loaded.description.observation_size, 38);
  EXPECT_EQ(loaded.description.history_steps, 1);
  EXPECT_EQ(loaded.description.hidden_sizes, d.hidden_sizes);
  EXPECT_EQ(loaded.description.activation, Activation::tanh);
  EXPECT_FALSE(loaded.description.observes_trigger);
  EXPECT_EQ(loaded.observation_mean, mean);
  EXPECT_EQ(loaded.observation_variance, variance);
  expect_same_parameters(*actor, *loaded.actor);
  // The masked trigger entries (o_t of both frames) read 0.
  const ObservationNormalization n = policy_normalization(loaded);
  EXPECT_EQ(n.inv_std[18].item<float>(), 0.0f);
  EXPECT_EQ(n.inv_std[37].item<float>(), 0.0f);
  EXPECT_GT(n.inv_std[17].item<float>(), 0.0f);

  {
    std::ifstream in(dir + "/policy.pt", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Flip one bit of a weight: find the first layer's first floats in the file.
    const torch::Tensor w = actor->weight(0).detach().contiguous();
    const std::string pattern(static_cast<const char*>(w.data_ptr()), 4 * sizeof(float));
    const size_t at = bytes.find(pattern);
    ASSERT_NE(at, std::string::npos);
    bytes[at + 1] = static_cast<char>(bytes[at + 1] ^ 0x01);
    std::ofstream(dir + "/flipped.pt", std::ios::binary) << bytes;
    EXPECT_THROW(load_policy_file(dir + "/flipped.pt"), PolicyFileError);
  }
  std::ofstream(dir + "/junk.pt") << "junk";
  EXPECT_THROW(load_policy_file(dir + "/junk.pt"), PolicyFileError);
  EXPECT_THROW(load_policy_file(dir + "/none.pt"), PolicyFileError);
  // A checkpoint is not a policy file.
  State state(true);
  save_checkpoint(dir + "/checkpoint.pt", state.view());
  try {
    load_policy_file(dir + "/checkpoint.pt");
    FAIL();
  } catch (const PolicyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("not a recoil policy file"), std::string::npos) << e.what();
  }
}

// ---- the resume guarantee --------------------------------------------------

std::vector<std::string> resume_overrides(uint32_t reseed_every) {
  return {"train.hidden_sizes=[16, 16]", "train.horizon_steps=8", "train.minibatch_size=32", "train.mini_epochs=2",
          "train.epochs=4", "train.checkpoint_every=10", "train.reseed_every=" + std::to_string(reseed_every),
          "train.threads=2"};
}

// critic_inputs: 0 = the observation's 19.
ActorCritic load_networks(const std::string& checkpoint, int64_t critic_inputs = 0) {
  ActorCritic networks(19, 3, std::vector<int64_t>{16, 16}, Activation::elu, 0.0, critic_inputs);
  load_checkpoint_networks(checkpoint, networks);
  return networks;
}

std::vector<std::string> log_rows_without_timing(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    // Keep epoch,samples and mean_return..learning_rate; drop wall_s and the time split.
    std::vector<std::string> fields;
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      fields.push_back(line.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    std::string kept;
    for (size_t i = 0; i < fields.size() && i < 11; ++i)
      if (i != 2) kept += fields[i] + ",";
    rows.push_back(kept);
  }
  return rows;
}

void expect_resume_matches_uninterrupted(uint32_t reseed_every, uint32_t stop_after,
                                         const std::vector<std::string>& extra = {}, int64_t critic_inputs = 0) {
  const std::string text = test::learning_scenario_text(16, 100, "recoil_impulse", "pulse");
  PluginRegistry registry = test::test_registry();
  const std::string straight = test::scratch_folder("straight");
  const std::string resumed = test::scratch_folder("resumed");
  std::vector<std::string> overrides = resume_overrides(reseed_every);
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  const Scenario scenario = test::learning_scenario(text, overrides, straight);

  TrainOptions options;
  options.progress = false;
  options.out_dir = straight;
  const TrainSummary full = train(scenario, registry, options);
  ASSERT_EQ(full.epochs_completed, 4u);
  ASSERT_FALSE(full.stopped);

  options.out_dir = resumed;
  options.stop_after_epoch = stop_after;
  const TrainSummary first = train(scenario, registry, options);
  ASSERT_TRUE(first.stopped);
  ASSERT_EQ(first.epochs_completed, stop_after);
  // Interrupted: the folder must not look finished.
  EXPECT_FALSE(std::filesystem::exists(resumed + "/policy.pt"));
  EXPECT_TRUE(std::filesystem::exists(resumed + "/policy_unfinished.pt"));
  options.stop_after_epoch = 0;
  options.resume = true;
  const TrainSummary second = train(scenario, registry, options);
  ASSERT_EQ(second.first_epoch, stop_after);
  ASSERT_EQ(second.epochs_completed, 4u);
  EXPECT_FALSE(std::filesystem::exists(resumed + "/policy_unfinished.pt"));

  ActorCritic a = load_networks(straight + "/checkpoint.pt", critic_inputs);
  ActorCritic b = load_networks(resumed + "/checkpoint.pt", critic_inputs);
  expect_same_parameters(*a, *b);
  const PolicyFile pa = load_policy_file(straight + "/policy.pt");
  const PolicyFile pb = load_policy_file(resumed + "/policy.pt");
  expect_same_parameters(*pa.actor, *pb.actor);
  EXPECT_EQ(pa.observation_mean, pb.observation_mean);
  EXPECT_EQ(pa.observation_variance, pb.observation_variance);
  EXPECT_EQ(log_rows_without_timing(straight + "/train_log.csv"), log_rows_without_timing(resumed + "/train_log.csv"));
}

TEST(Resume, StoppedBetweenReseedsThenResumedEqualsUninterrupted) {
  // Stop at epoch 2 of a reseed interval of 3: the environments are restored from their snapshot.
  expect_resume_matches_uninterrupted(3, 2);
}

TEST(Resume, StoppedOnAReseedBoundaryThenResumedEqualsUninterrupted) {
  expect_resume_matches_uninterrupted(2, 2);
}

// The privileged critic's facts are read from the environments each step, so
// a restored environment gives the critic what the uninterrupted run gave it.
TEST(Resume, WithAPrivilegedCriticEqualsUninterrupted) {
  expect_resume_matches_uninterrupted(3, 2, {"train.privileged_critic=true"}, 19 + kPrivilegedFactCount);
}

TEST(Resume, RefusesAForeignCheckpointAndAnOccupiedFolder) {
  const std::string text = test::learning_scenario_text(16, 30);
  PluginRegistry registry = test::test_registry();
  const std::string dir = test::scratch_folder("run");
  std::vector<std::string> overrides = resume_overrides(3);
  overrides.push_back("train.epochs=1");
  TrainOptions options;
  options.progress = false;
  options.out_dir = dir;
  train(test::learning_scenario(text, overrides, dir), registry, options);
  // Training again into the same folder without --resume would overwrite it.
  EXPECT_THROW(train(test::learning_scenario(text, overrides, dir), registry, options), TrainError);
  // Another network is another training.
  overrides.push_back("train.hidden_sizes=[8]");
  options.resume = true;
  try {
    train(test::learning_scenario(text, overrides, dir), registry, options);
    FAIL() << "expected a CheckpointError";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("train.hidden_sizes"), std::string::npos) << e.what();
  }
}

// The shipped training's checkpoint holds its environments' snapshot, not the
// actions since their last rebuild: it stays the same size from one epoch to
// the next (the replay log grew by 128 steps x 256 envs x 12 B = 393 KB per
// epoch) and far below 5 MB. Two epochs of the real scenario, on one thread.
TEST(Checkpoint, TheShippedTrainingsCheckpointIsUnder5MBAndDoesNotGrowWithEpochs) {
  PluginRegistry registry = test::test_registry();
  const std::string dir = test::scratch_folder("shipped");
  const Scenario scenario = load_scenario(std::string(RECOIL_SOURCE_DIR) + "/scenarios/train_it_policy.toml",
                                          {"train.epochs=2", "train.checkpoint_every=1", "scenario.threads=1", "train.threads=1"});
  TrainOptions options;
  options.progress = false;
  options.out_dir = dir;
  options.stop_after_epoch = 1;
  ASSERT_TRUE(train(scenario, registry, options).stopped);
  const auto after_1 = std::filesystem::file_size(dir + "/checkpoint.pt");
  options.stop_after_epoch = 0;
  options.resume = true;
  ASSERT_EQ(train(scenario, registry, options).epochs_completed, 2u);
  const auto after_2 = std::filesystem::file_size(dir + "/checkpoint.pt");
  std::printf("[ measured ] checkpoint.pt of scenarios/train_it_policy.toml: %ju bytes after epoch 1, %ju after epoch 2\n",
              static_cast<uintmax_t>(after_1), static_cast<uintmax_t>(after_2));
  EXPECT_LE(after_2, 5u * 1000 * 1000);
  // Same content sizes; a few bytes of archive framing may differ.
  EXPECT_NEAR(static_cast<double>(after_2), static_cast<double>(after_1), 1000.0);
}

}  // namespace
}  // namespace recoil::learning
