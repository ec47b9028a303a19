#include "recoil/learning/train_log.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "recoil/core/input_file.hpp"
#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"

namespace recoil::learning {

const char* const kTrainLogColumns =
    "epoch,samples,wall_s,mean_return,mean_episode_length,episodes,policy_loss,value_loss,entropy,kl,learning_rate,"
    "sim_s,inference_s,update_s,eval_return,quality_p_x_m,quality_lost,quality_aim_error_deg,quality_p_norm_m,"
    "quality_worst_aim_error_deg,quality_target_ratio";

std::string train_log_number(double value) {
  if (!std::isfinite(value)) return "nan";
  return number_text(value, NumberFormat::significant(9));
}

std::string train_log_row(const EpochReport& r) {
  const auto n = train_log_number;
  return std::to_string(r.epoch) + ',' + std::to_string(r.samples) + ',' + n(r.wall_s) + ',' + n(r.mean_return) +
         ',' + n(r.mean_episode_length) + ',' + std::to_string(r.episodes) + ',' + n(r.policy_loss) + ',' +
         n(r.value_loss) + ',' + n(r.entropy) + ',' + n(r.kl) + ',' + n(r.learning_rate) + ',' + n(r.sim_s) + ',' +
         n(r.inference_s) + ',' + n(r.update_s) + ',' + n(r.eval_return) + ',' + n(r.quality_p_x_m) + ',' +
         (r.quality_lost < 0 ? std::string("nan") : std::to_string(r.quality_lost)) + ',' +
         n(r.quality_aim_error_deg) + ',' + n(r.quality_p_norm_m) + ',' + n(r.quality_worst_aim_error_deg) + ',' +
         n(r.quality_target_ratio) + '\n';
}

TrainLog::TrainLog(std::string path, uint32_t kept_epochs) : path_(std::move(path)) {
  std::string kept = std::string(kTrainLogColumns) + "\n";
  if (kept_epochs > 0 && std::filesystem::exists(path_)) {
    std::ifstream in = open_input_file(path_, "training log", kMaxRunTableBytes);
    std::string line;
    bool header = true;
    std::string padding;  // a log of an earlier version (fewer trailing columns): theirs "nan"
    while (std::getline(in, line)) {
      if (header) {
        header = false;
        const std::string columns = kTrainLogColumns;
        if (line != columns && columns.rfind(line + ",", 0) == 0)
          for (char c : columns.substr(line.size())) padding += c == ',' ? ",nan" : "";
        continue;
      }
      if (!line.empty() && std::stoul(line.substr(0, line.find(','))) <= kept_epochs) kept += line + padding + "\n";
    }
  }
  OutputFile file(path_);
  file.stream() << kept;
  file.commit();
  stream_.open(path_, std::ios::app);
  if (!stream_) throw TrainError(path_ + ": cannot write");
}

void TrainLog::append(const EpochReport& report) {
  stream_ << train_log_row(report);
  stream_.flush();
  if (!stream_) throw TrainError(path_ + ": write failed (is the disk full?)");
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return text;
}

std::string progress_line(const EpochReport& r, uint32_t epochs, int64_t samples_per_epoch, double epoch_s,
                          double run_s, size_t run_epochs) {
  const double remaining = (epochs - r.epoch) * run_s / static_cast<double>(run_epochs);
  const double total = r.sim_s + r.inference_s + r.update_s;
  // No episode counted yet (staggered first episodes are partial): "-".
  char episode_text[64] = "return        -  length      -";
  if (std::isfinite(r.mean_return))
    std::snprintf(episode_text, sizeof episode_text, "return %8.2f  length %6.1f", r.mean_return,
                  r.mean_episode_length);
  char line[512];
  std::snprintf(line, sizeof line,
                "recoil train: epoch %u/%u  %s  %7.0f samples/s "
                "(sim %2.0f%%, inference %2.0f%%, update %2.0f%%)  lr %.2e  kl %.4f  ETA %s",
                r.epoch, epochs, episode_text, samples_per_epoch / epoch_s, 100 * r.sim_s / total,
                100 * r.inference_s / total, 100 * r.update_s / total, r.learning_rate, r.kl,
                format_duration(remaining).c_str());
  return line;
}

std::string describe_quality_score(const QualityScore& check) {
  char norm[48] = "";
  if (std::isfinite(check.p_norm_m)) std::snprintf(norm, sizeof norm, ", |p| %.4f m", check.p_norm_m);
  char aim[64] = "";
  if (std::isfinite(check.aim_error_deg))
    std::snprintf(aim, sizeof aim, ", aim %.2f deg (worst %.2f)%s", check.aim_error_deg, check.worst_aim_error_deg,
                  check.off_aim ? " (off aim)" : "");
  std::string ratio;
  if (std::isfinite(check.target_ratio)) {
    char text[48];
    std::snprintf(text, sizeof text, ", target ratio %.3f", check.target_ratio);
    ratio = text + (check.binding_target.empty() ? std::string() : " (" + check.binding_target + ")");
  }
  char line[200];
  std::snprintf(line, sizeof line, "p_x %.4f m%s, %u lost%s", check.p_x_m, norm, check.lost, aim);
  return line + ratio;
}

std::string quality_progress_line(const QualityScore& check, uint32_t best_epoch) {
  return "recoil train:   quality check: " + describe_quality_score(check) + "; the best so far: epoch " +
         std::to_string(best_epoch);
}

std::string teacher_progress_line(double inside_share, double weight) {
  char line[160];
  std::snprintf(line, sizeof line, "recoil train:   teacher: %.0f%% of the samples inside its range, weight %.3g",
                100 * inside_share, weight);
  return line;
}

}  // namespace recoil::learning
