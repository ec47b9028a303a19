// The population's pure parts: the members' seeds and which member is chosen.
// The command itself: population_command.sh.
#include "recoil/learning/population.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace recoil::learning {
namespace {

PopulationMember member(uint32_t k, MemberOutcome outcome, uint32_t lost, double p_x, bool off_aim = false,
                        double p_norm = NAN) {
  PopulationMember m;
  m.member = k;
  m.outcome = outcome;
  QualityScore s;
  s.epoch = 10 * k;
  s.lost = lost;
  s.p_x_m = p_x;
  s.off_aim = off_aim;
  s.p_norm_m = p_norm;
  m.best = s;
  return m;
}

TEST(Population, MemberOneTrainsOnTheCommandsSeedAndTheOthersAThousandApart) {
  EXPECT_EQ(population_member_seed(7, 1), 7u);
  EXPECT_EQ(population_member_seed(7, 2), 1007u);
  EXPECT_EQ(population_member_seed(7, 4), 3007u);
}

TEST(Population, ChoosesTheMemberWithTheFewestLostThenOnAimThenTheLowestPx) {
  // Fewest lost wins over a lower p_x.
  EXPECT_EQ(choose_population_member({member(1, MemberOutcome::trained, 2, 0.03),
                                      member(2, MemberOutcome::trained, 0, 0.09)},
                                     QualityMetric::p_x),
            2u);
  // On aim wins over a lower p_x off aim.
  EXPECT_EQ(choose_population_member({member(1, MemberOutcome::trained, 0, 0.03, true),
                                      member(2, MemberOutcome::trained, 0, 0.09)},
                                     QualityMetric::p_x),
            2u);
  // Then the lower p_x; a member kept from before counts as one trained now.
  EXPECT_EQ(choose_population_member({member(1, MemberOutcome::trained, 0, 0.09),
                                      member(2, MemberOutcome::kept, 0, 0.05),
                                      member(3, MemberOutcome::trained, 0, 0.07)},
                                     QualityMetric::p_x),
            2u);
  // ‖p‖ ranks with train.quality_metric = "p_norm".
  EXPECT_EQ(choose_population_member({member(1, MemberOutcome::trained, 0, 0.05, false, 0.30),
                                      member(2, MemberOutcome::trained, 0, 0.09, false, 0.10)},
                                     QualityMetric::p_norm),
            2u);
}

TEST(Population, ATieKeepsTheLowerMemberAndFailedOrInterruptedMembersAreNeverChosen) {
  EXPECT_EQ(choose_population_member({member(1, MemberOutcome::trained, 0, 0.05),
                                      member(2, MemberOutcome::trained, 0, 0.05)},
                                     QualityMetric::p_x),
            1u);
  EXPECT_EQ(choose_population_member({member(1, MemberOutcome::failed, 0, 0.01),
                                      member(2, MemberOutcome::interrupted, 0, 0.01),
                                      member(3, MemberOutcome::trained, 5, 0.50)},
                                     QualityMetric::p_x),
            3u);
  EXPECT_FALSE(choose_population_member({member(1, MemberOutcome::failed, 0, 0.01)}, QualityMetric::p_x));
  PopulationMember no_check;
  no_check.member = 1;
  no_check.outcome = MemberOutcome::trained;
  EXPECT_FALSE(choose_population_member({no_check}, QualityMetric::p_x));
}

TEST(Population, MembersFlownAgainRankOnThoseFlightsNotOnTheirBestChecks) {
  // Member 1's best check ranks first (p_x 0.04 against 0.05) but flown again
  // it loses an airframe, and member 2 does not: member 2 is chosen.
  std::vector<PopulationMember> members = {member(1, MemberOutcome::trained, 0, 0.04),
                                           member(2, MemberOutcome::trained, 0, 0.05)};
  EXPECT_EQ(choose_population_member(members, QualityMetric::p_x), 1u);
  members[0].again = members[0].best;
  members[0].again->lost = 2;
  members[1].again = members[1].best;
  EXPECT_EQ(choose_population_member(members, QualityMetric::p_x), 2u);
  // The same on the target ratio.
  members[0].again->lost = 0;
  members[0].best->target_ratio = 0.83;
  members[0].again->target_ratio = 0.98;
  members[1].best->target_ratio = 0.91;
  members[1].again->target_ratio = 0.87;
  EXPECT_EQ(choose_population_member(members, QualityMetric::target_ratio), 2u);
  // A member without flights is not compared with flown ones (its flights failed).
  members[1].again.reset();
  EXPECT_EQ(choose_population_member(members, QualityMetric::target_ratio), 1u);
}

}  // namespace
}  // namespace recoil::learning
