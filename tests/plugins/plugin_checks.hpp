// Checks the disturbance tests share: what create() refuses, and whether a
// plugin's draws follow its seed.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/testing/plugin_fixture.hpp"

namespace recoil::test {

// What create() throws for one environment of `library` after configure(fx),
// or "no error".
template <class Configure>
std::string create_error(const std::string& library, Configure&& configure) {
  testing::PluginFixture fx(library, 1);
  configure(fx);
  try {
    fx.create();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

// Three fixtures configured alike, the third with another seed: the first two
// draw the same states, the third others, and a new episode draws anew from
// the advanced stream.
template <class Configure>
void expect_draws_follow_the_seed(const std::string& library, uint32_t envs, Configure&& configure) {
  testing::PluginFixture first(library, envs), second(library, envs), other(library, envs);
  other.seed_rng(987654321);
  for (testing::PluginFixture* fx : {&first, &second, &other}) {
    configure(*fx);
    fx->create();
    fx->reset_all();
  }
  EXPECT_EQ(first.state, second.state);
  EXPECT_NE(first.state, other.state);
  const std::vector<double> first_episode = first.state;
  first.reset_all();
  EXPECT_NE(first.state, first_episode);
}

}  // namespace recoil::test
