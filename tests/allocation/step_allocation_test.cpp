// A policy step that ends no episode allocates nothing on the heap: this
// executable replaces the global operator new with one that counts, and steps
// the vector environment with the first-party plugins of the paper's set-up
// (recoil_impulse, pulse, rate_pid, position_hold), the shot included, on one
// and on two threads. A step that ends episodes may allocate (their summaries).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "recoil/core/vec_env.hpp"
#include "test_support.hpp"

namespace {

std::atomic<bool> g_counting{false};
std::atomic<uint64_t> g_allocations{0};

void* counted_allocation(std::size_t size, std::size_t alignment = 0) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  void* p = alignment > alignof(std::max_align_t) ? std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment)
                                                  : std::malloc(size);
  return p;
}

}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_allocation(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_allocation(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, std::align_val_t a) {
  if (void* p = counted_allocation(size, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t a) {
  if (void* p = counted_allocation(size, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_allocation(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_allocation(size); }
// These free what counted_allocation() took from malloc; with inlining (the
// sanitizer build) GCC 12 takes free() here for a mismatch with operator new.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

class CountAllocations {
 public:
  CountAllocations() {
    g_allocations.store(0);
    g_counting.store(true);
  }
  ~CountAllocations() { g_counting.store(false); }
  uint64_t count() const { return g_allocations.load(); }
};

// The paper's airframe and plugins; shots fire between 0.1 and 0.4 s so that
// every counted run goes through the warning, the shot and the recovery.
recoil::Scenario paper_like(uint32_t threads, uint32_t substeps, uint32_t history, std::vector<std::string> extra = {}) {
  std::vector<std::string> overrides = {"scenario.envs=64", "scenario.threads=" + std::to_string(threads),
                                        "timing.physics_substeps=" + std::to_string(substeps),
                                        "observation.history_steps=" + std::to_string(history),
                                        "observation.position_noise_m=0.01", "shot.fire_time_min_s=0.1",
                                        "shot.fire_time_max_s=0.4", "initial.position_m=[0.5, 0.5, 0.5]",
                                        "initial.attitude_rad=[0.2, 0.2, 0.2]"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return recoil::load_scenario(recoil::test::source_path("scenarios/hover_one_shot.toml"), overrides);
}

// Steps 300 times (3 s: warning, shot, recovery, no time limit) and returns
// the largest number of allocations in a step that ended no episode.
uint64_t worst_step_allocations(const recoil::Scenario& scenario, bool with_policy, uint32_t* steps_counted) {
  auto registry = recoil::test::registry();
  recoil::VecEnv env(scenario, registry, with_policy);
  env.reset_all();
  for (float& a : env.buffers().action) a = 0.0f;  // without a policy: hover thrust, zero rates
  uint64_t worst = 0;
  *steps_counted = 0;
  for (int k = 0; k < 300; ++k) {
    uint64_t allocations;
    {
      CountAllocations counter;
      if (with_policy) env.act();
      env.step();
      allocations = counter.count();
    }
    if (!env.ended_episodes().empty()) continue;
    ++*steps_counted;
    worst = std::max(worst, allocations);
  }
  return worst;
}

TEST(StepAllocation, TheCounterSeesAnAllocation) {
  CountAllocations counter;
  auto* v = new std::vector<int>(100);
  const uint64_t seen = counter.count();
  delete v;
  EXPECT_EQ(seen, 2u);  // the vector and its elements
}

TEST(StepAllocation, AStepThatEndsNoEpisodeAllocatesNothingOnOneThread) {
  uint32_t counted = 0;
  EXPECT_EQ(worst_step_allocations(paper_like(1, 1, 0), true, &counted), 0u);
  EXPECT_EQ(counted, 300u);
}

TEST(StepAllocation, AStepThatEndsNoEpisodeAllocatesNothingOnTwoThreads) {
  uint32_t counted = 0;
  EXPECT_EQ(worst_step_allocations(paper_like(2, 1, 0), true, &counted), 0u);
  EXPECT_EQ(counted, 300u);
}

TEST(StepAllocation, SubStepsAndHistoryAllocateNothingEither) {
  uint32_t counted = 0;
  EXPECT_EQ(worst_step_allocations(paper_like(2, 4, 3), true, &counted), 0u);
  EXPECT_EQ(counted, 300u);
}

TEST(StepAllocation, AStepWithTrainerActionsAllocatesNothing) {
  // The trainer's way: no policy plugin, actions written into the buffer. Held
  // at zero, the airframes drift after the shot: a wide error sphere keeps them flying.
  uint32_t counted = 0;
  EXPECT_EQ(worst_step_allocations(paper_like(2, 1, 0, {"reward.max_error_m=100"}), false, &counted), 0u);
  EXPECT_EQ(counted, 300u);
}

TEST(StepAllocation, AStepThatEndsEpisodesStillEndsThem) {
  // Not allocation-free (the summaries), but it must still work under the
  // counting allocator: a 0.5 m error limit ends episodes at once.
  const auto scenario = recoil::load_scenario(recoil::test::source_path("scenarios/hover_one_shot.toml"),
                                   {"scenario.envs=64", "scenario.threads=2", "reward.max_error_m=0.05",
                                    "initial.position_m=[0.5, 0.5, 0.5]"});
  auto registry = recoil::test::registry();
  recoil::VecEnv env(scenario, registry, true);
  env.reset_all();
  env.act();
  env.step();
  EXPECT_FALSE(env.ended_episodes().empty());
}

}  // namespace

namespace {

TEST(StepAllocation, AMissionOfSeveralShotsAndADrainingTankAllocateNothing) {
  // Three announced shots 0.7 s apart from 0.1–0.4 s and a tank: every counted
  // step moves the shot views on and drains the tank at each shot.
  uint32_t counted = 0;
  EXPECT_EQ(worst_step_allocations(paper_like(2, 2, 0,
                                              {"shot.shots_min=3", "shot.shots_max=3", "shot.gap_min_s=0.7",
                                               "shot.lead_time_s=0.3", "payload.water_mass_kg=0.2", "reward.max_error_m=100.0"}),
                                   true, &counted),
            0u);
  EXPECT_EQ(counted, 300u);
}

}  // namespace
