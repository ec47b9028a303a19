#include "recoil/core/data_dictionary.hpp"

#include <map>
#include <stdexcept>

#include "recoil/core/output_file.hpp"

namespace recoil {

namespace {

using Columns = std::vector<ColumnDefinition>;

const std::string kSpread = "sample standard deviation (n − 1) over the episodes of the column before";

Columns with_spread(const std::vector<ColumnDefinition>& means) {
  Columns out;
  for (const auto& c : means) {
    out.push_back(c);
    out.push_back({c.column + "_std", c.unit, kSpread});
  }
  return out;
}

Columns timeseries_columns() {
  return {
      {"policy", "", "`eval` only: the policy's name"},
      {"env", "", "environment index (in `eval`, the episode)"},
      {"episode", "", "episode of that environment, from 0"},
      {"step", "", "policy step within the episode, from 0"},
      {"t", "s", "time at the start of the step"},
      {"px", "m", "position error e_p = p − p_r along world x (the set point is the origin)"},
      {"py", "m", "the same along world y"},
      {"pz", "m", "the same along world z (up)"},
      {"vx", "m/s", "velocity, world x"},
      {"vy", "m/s", "velocity, world y"},
      {"vz", "m/s", "velocity, world z"},
      {"qw", "", "attitude quaternion body → world, scalar part (body x: the cannon's axis)"},
      {"qx", "", "attitude quaternion, x"},
      {"qy", "", "attitude quaternion, y"},
      {"qz", "", "attitude quaternion, z"},
      {"wx", "rad/s", "body rate about body x (roll)"},
      {"wy", "rad/s", "body rate about body y (pitch)"},
      {"wz", "rad/s", "body rate about body z (yaw)"},
      {"u_thrust", "N", "commanded collective thrust without gravity (the controller adds m g)"},
      {"u_wx", "rad/s", "commanded roll-rate reference"},
      {"u_wy", "rad/s", "commanded pitch-rate reference"},
      {"trigger", "", "the warning o_t the policy saw, 0 … 1"},
      {"fd_x", "N", "disturbance force along body x, averaged over the step (the recoil pushes: fd_x < 0)"},
      {"fd_y", "N", "the same along body y"},
      {"fd_z", "N", "the same along body z"},
  };
}

// rotor_1..rotor_N after the columns above.
Columns timeseries_columns(uint32_t rotor_count) {
  Columns c = timeseries_columns();
  for (uint32_t k = 1; k <= rotor_count; ++k)
    c.push_back({"rotor_" + std::to_string(k), "rad/s",
                 k == 1 ? "speed of rotor 1 at the end of the step; rotors numbered as `airframe.rotors` lists them "
                          "(quad_x: 1 front left (+x, +y), 2 rear left, 3 rear right, 4 front right; hex_x: k at "
                          "30° + 60° (k − 1) from body x). In `eval`, a policy flying fewer rotors than the file's "
                          "columns leaves the extra cells empty"
                        : "the same for rotor " + std::to_string(k)});
  return c;
}

Columns metrics_columns() {
  Columns c = {{"policy", "", "the policy's name"}, {"episodes", "", "episodes flown"}};
  const Columns means = with_spread({
      {"p_x", "m", "RMSE of e_p,x over an episode, sqrt(mean_k e_x(k)²); mean over episodes"},
      {"p_y", "m", "the same for y"},
      {"p_z", "m", "the same for z"},
      {"p_norm", "m", "‖(p_x, p_y, p_z)‖ per episode; mean over episodes"},
      {"effort", "", "Σ_u = Σ_k ‖u(k)‖, u the normalised action in [−1, 1]³; mean over episodes"},
      {"peak_m", "m", "max_k ‖e_p(k)‖ after the shot; mean over the episodes with a shot (nan: none had one)"},
      {"recovery_s", "s", "from the shot until ‖e_p‖ stays within 0.1 m; mean over the episodes that settled (inf, std 0: none did; nan: no episode had a shot)"},
      {"pitch_at_shot_deg", "deg", "pitch at the start of the policy step in which the shot lands, > 0 nose down (thrust tilted towards +x); mean over the episodes with a shot (nan: none had one)"},
  });
  c.insert(c.end(), means.begin(), means.end());
  c.push_back({"lost", "", "episodes that left the reward.max_error_m sphere (3 m in the training scenarios, 20 m in "
                           "scenarios/paper.toml; see the resolved scenario.*.toml), scored over the steps they flew"});
  c.push_back({"not_settled", "", "episodes that never settled after the shot (left out of recovery_s)"});
  const std::string over_shots = "; mean over the episodes with a shot (aim_episodes: an episode without one, or lost "
                                 "before it, has NaN and is left out; nan: no episode had one)";
  const Columns aim = with_spread({
      {"aim_error_deg", "deg", "angle between body x (the cannon's axis) and `aim.direction` (world frame) at the instant the shot lands: attitude slerped between the states at the start and the end of the policy step containing shot_time_s (that step's start if the episode ended in it)" + over_shots},
      {"aim_elevation_deg", "deg", "its vertical part: elevation of body x above the world horizontal minus that of `aim.direction`; > 0 the cannon points above the aim (a nose-down pitch gives < 0)" + over_shots},
      {"aim_azimuth_deg", "deg", "its horizontal part: heading of body x about world z minus that of `aim.direction`, in (−180, 180]; > 0 counter-clockwise seen from above (towards +y for an aim along +x)" + over_shots},
      {"miss_m", "m", "miss of a straight jet: where the ray along body x from the airframe's position at the shot crosses the plane perpendicular to `aim.direction` through the target (set point + `aim.target_distance_m` · `aim.direction`), its distance from the target; D tan(aim_error) for an airframe at the set point; inf if the ray never reaches that plane" + over_shots},
  });
  c.insert(c.end(), aim.begin(), aim.end());
  c.push_back({"aim_episodes", "", "episodes with a shot, over which the aim columns are averaged"});
  return c;
}

Columns episodes_columns() {
  return {
      {"policy", "", "the policy's name"},
      {"episode", "", "episode, from 0: the same conditions for every policy"},
      {"p_x", "m", "RMSE of e_p,x over the episode, sqrt(mean_k e_x(k)²)"},
      {"p_y", "m", "the same for y"},
      {"p_z", "m", "the same for z"},
      {"p_norm", "m", "‖(p_x, p_y, p_z)‖"},
      {"effort", "", "Σ_u = Σ_k ‖u(k)‖ of the normalised action"},
      {"peak_m", "m", "max ‖e_p‖ after the shot; nan: no shot landed"},
      {"recovery_s", "s", "from the shot until ‖e_p‖ stays within 0.1 m; inf: never settled; nan: no shot landed"},
      {"pitch_at_shot_deg", "deg", "pitch just before the shot lands, > 0 nose down; nan: no shot landed"},
      {"fire_time_s", "s", "when the operator pressed fire (the warning opens)"},
      {"shot_time_s", "s", "when the shot landed; inf: no shot"},
      {"impulse_body_x_n_s", "N s", "Σ fd_x dt: the recoil as delivered (0 if the episode ended before the shot)"},
      {"steps", "", "policy steps flown"},
      {"lost", "", "1 if the episode left the reward.max_error_m sphere (its value: the resolved scenario.*.toml)"},
      {"aim_error_deg", "deg", "angle between body x (the cannon's axis) and `aim.direction` (world frame) at the instant the shot lands: attitude slerped between the states at the start and the end of the policy step containing shot_time_s (that step's start if the episode ended in it); nan: no shot landed in the episode (none, or lost before it)"},
      {"aim_elevation_deg", "deg", "its vertical part: elevation of body x above the world horizontal minus that of `aim.direction`; > 0 the cannon points above the aim (a nose-down pitch gives < 0); nan: no shot"},
      {"aim_azimuth_deg", "deg", "its horizontal part: heading of body x about world z minus that of `aim.direction`, in (−180, 180]; > 0 counter-clockwise seen from above (towards +y for an aim along +x); nan: no shot"},
      {"miss_m", "m", "miss of a straight jet: where the ray along body x from the airframe's position at the shot crosses the plane perpendicular to `aim.direction` through the target (set point + `aim.target_distance_m` · `aim.direction`), its distance from the target; D tan(aim_error) for an airframe at the set point; inf if the ray never reaches that plane; nan: no shot"},
  };
}

Columns train_log_columns() {
  return {
      {"epoch", "", "training epoch, from 1"},
      {"samples", "", "environment steps so far"},
      {"wall_s", "s", "wall-clock time since the start (or the resume)"},
      {"mean_return", "", "mean return of the episodes that ended in this epoch (nan: none ended)"},
      {"mean_episode_length", "steps", "mean length of those episodes"},
      {"episodes", "", "episodes that ended in this epoch"},
      {"policy_loss", "", "PPO's clipped surrogate loss, mean over the epoch's minibatches"},
      {"value_loss", "", "the critic's loss (normalised returns), mean over minibatches"},
      {"entropy", "nats", "entropy of the Gaussian policy"},
      {"kl", "nats", "mean KL divergence between the old and the updated policy"},
      {"learning_rate", "", "Adam's learning rate after this epoch (the adaptive schedule's)"},
      {"sim_s", "s", "time spent stepping the environments this epoch"},
      {"inference_s", "s", "time spent in the networks during the rollout"},
      {"update_s", "s", "time spent in the PPO update"},
      {"eval_return", "", "mean return of the mean action on train.eval_episodes fixed episodes (nan: no evaluation)"},
      {"quality_p_x_m", "m",
       "quality check: mean p_x of the mean action on train.quality_episodes episodes of train.quality_scenario "
       "(nan: no check this epoch)"},
      {"quality_lost", "", "quality check: its episodes that lost the airframe (nan: no check this epoch)"},
      {"quality_aim_error_deg", "deg",
       "quality check: mean aim error at the shot over the protocol's episodes (nan: no check, or no aim)"},
      {"quality_p_norm_m", "m", "quality check: mean ‖p‖ over the protocol's episodes (nan: no check this epoch)"},
      {"quality_worst_aim_error_deg", "deg",
       "quality check: the largest aim error at the shot of the protocol's episodes (nan: no check, or no aim)"},
      {"quality_target_ratio", "",
       "quality check: the largest measured / target over train.quality_targets, at most 1 when it meets them all "
       "(nan: no check, or no target)"},
  };
}

Columns summary_columns() {
  return {
      {"<axis keys>", "", "one column per sweep axis but the seed: the group's value"},
      {"seeds", "", "seeds (trainings) in the group"},
      {"p_x … pitch_at_shot_deg", "as in metrics.csv", "mean over seeds of each seed's mean over episodes"},
      {"<metric>_std", "as the metric", "sample standard deviation (n − 1) over seeds"},
      {"episodes", "", "episodes, summed over seeds"},
      {"lost", "", "lost episodes, summed over seeds"},
  };
}

Columns robustness_columns() {
  return {
      {"policy", "", "the policy's name"},
      {"condition", "", "the condition's name in the suite file (quoted when it holds a comma)"},
      {"episodes", "", "episodes flown in this condition (the suite's episodes)"},
      {"p_x_m", "m", "mean over episodes of the RMSE of e_x (as p_x in metrics.csv)"},
      {"p_y_m", "m", "the same for e_y"},
      {"p_z_m", "m", "the same for e_z"},
      {"p_norm_m", "m", "mean over episodes of ‖(p_x, p_y, p_z)‖"},
      {"p_norm_std_m", "m", "its sample standard deviation (n − 1) over episodes"},
      {"peak_m", "m", "mean of the largest ‖e_p‖ after the shot (0 in an episode without one)"},
      {"recovery_s", "s", "mean time back within 0.1 m for good, over the episodes that settled (inf: none did)"},
      {"pitch_at_shot_deg", "deg", "mean pitch just before the shot (0 in an episode without one)"},
      {"aim_error_deg", "deg", "mean aim error at the shot, over the episodes with a shot (nan: none)"},
      {"lost_episodes", "", "episodes that left the reward.max_error_m sphere"},
      {"not_settled", "", "episodes whose recovery_s is inf"},
  };
}

}  // namespace

const std::vector<ColumnDefinition>& csv_columns(const std::string& file_name) {
  static const std::map<std::string, Columns> all = {{"timeseries.csv", timeseries_columns(4)},
                                                     {"metrics.csv", metrics_columns()},
                                                     {"episodes.csv", episodes_columns()},
                                                     {"train_log.csv", train_log_columns()},
                                                     {"summary.csv", summary_columns()},
                                                     {"robustness.csv", robustness_columns()}};
  const auto it = all.find(file_name);
  if (it == all.end()) throw std::invalid_argument("no data dictionary for " + file_name);
  return it->second;
}

void write_data_dictionary(const std::string& out_dir, const std::vector<std::string>& file_names,
                           uint32_t rotor_count) {
  OutputFile file(out_dir + "/columns.md");
  std::ostream& out = file.stream();
  out << "# The columns of the CSV files in this folder\n\n"
         "SI units; frames: world z up, body x forward along the cannon, z up along the thrust.\n";
  for (const auto& name : file_names) {
    out << "\n## " << name << "\n\n| column | unit | meaning |\n|---|---|---|\n";
    for (const auto& c : name == "timeseries.csv" ? timeseries_columns(rotor_count) : csv_columns(name))
      out << "| `" << c.column << "` | " << (c.unit.empty() ? "—" : c.unit) << " | " << c.meaning << " |\n";
  }
  file.commit();
}

}  // namespace recoil
