#include "mission_keys.hpp"

#include <algorithm>
#include <sstream>

namespace recoil {

void read_mission_keys(TableReader& r, Scenario& s, Diagnostics& diagnostics) {
  ShotParams& sh = s.shot;
  const double most = kMaxMissionShots;
  sh.shots_min = static_cast<uint32_t>(r.integer("shots_min", sh.shots_min, Range::between(1, most)));
  sh.shots_max = static_cast<uint32_t>(r.integer("shots_max", sh.shots_min, Range::between(1, most)));
  sh.gap_min_s = r.number("gap_min_s", sh.gap_min_s, Range::positive());
  sh.gap_max_s = r.number("gap_max_s", sh.gap_min_s, Range::positive());
  if (sh.shots_max < sh.shots_min)
    diagnostics.error(r.location("shots_max") + ": must be >= shots_min = " + std::to_string(sh.shots_min));
  if (sh.gap_max_s < sh.gap_min_s) diagnostics.error(r.location("gap_max_s") + ": must be >= gap_min_s");
  if (sh.shots_max <= 1) return;
  // Each shot lands before the next warning opens: the warnings of a mission
  // never overlap, and its shots land in order.
  const double latest_landing_s = sh.lead_time_s + sh.jitter_s + std::max(0.0, sh.lead_error_s.max);
  if (sh.gap_min_s <= latest_landing_s) {
    std::ostringstream m;
    m << r.location("gap_min_s") << ": a gap of " << sh.gap_min_s << " s lets a shot land after the next warning opens"
      << " (it must exceed lead_time_s + jitter_s + lead_error_s max = " << latest_landing_s << " s)";
    diagnostics.error(m.str());
  }
  const double episode_s = s.timing.episode_steps * s.timing.policy_dt_s;
  const double last_fire_s = sh.fire_time_max_s + (sh.shots_max - 1) * sh.gap_max_s;
  if (sh.enabled && last_fire_s + latest_landing_s >= episode_s) {
    std::ostringstream w;
    w << r.location("shots_max") << ": the last of " << sh.shots_max << " shots can land up to "
      << last_fire_s + latest_landing_s << " s, after the episode ends at " << episode_s
      << " s (timing.episode_steps): some episodes fly fewer shots";
    s.warnings.push_back(w.str());
  }
}

void read_payload(TableReader& r, Scenario& s, Diagnostics& diagnostics) {
  PayloadParams& p = s.payload;
  p.water_mass_kg = r.number("water_mass_kg", p.water_mass_kg, Range::non_negative());
  p.jet_speed_m_s = r.number("jet_speed_m_s", p.jet_speed_m_s, Range::positive());
  if (p.water_mass_kg >= s.airframe.mass_kg) {
    std::ostringstream m;
    m << r.location("water_mass_kg") << ": " << p.water_mass_kg << " kg of water is not less than airframe.mass_kg = "
      << s.airframe.mass_kg << " kg, the take-off mass that includes it";
    diagnostics.error(m.str());
  }
}

}  // namespace recoil
