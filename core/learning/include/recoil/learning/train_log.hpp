// What a training reports: train_log.csv, one row per epoch (kTrainLogColumns,
// the columns documented in the run folder's data dictionary), and the
// progress lines on stderr. No libtorch here.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

#include "recoil/learning/best_quality_policy.hpp"
#include "recoil/learning/trainer.hpp"

namespace recoil::learning {

// A number as the log and the best-policy record write it: %.9g, "nan" when not finite.
std::string train_log_number(double value);

// One epoch's row, newline included, in kTrainLogColumns' order; a quality
// check's lost episodes are "nan" when there was no check (quality_lost < 0).
std::string train_log_row(const EpochReport& report);

// train_log.csv in a training's folder, appended to epoch by epoch.
class TrainLog {
 public:
  // Rewrites `path` to the header and the rows of epochs <= `kept_epochs`
  // (0: the header alone; rows past a checkpoint were written by a run that
  // did not reach its next checkpoint), then opens it for appending.
  // Throws TrainError naming the file.
  TrainLog(std::string path, uint32_t kept_epochs);
  // Writes and flushes the row; throws TrainError when the write fails.
  void append(const EpochReport& report);

 private:
  std::string path_;
  std::ofstream stream_;
};

// h:mm:ss, "?" for a negative or non-finite duration.
std::string format_duration(double seconds);

// The progress line of an epoch (no newline): return and length ("-" before
// any episode was counted), samples per second over the epoch, the time
// split, learning rate, KL and the time left at this run's mean epoch time.
std::string progress_line(const EpochReport& report, uint32_t epochs, int64_t samples_per_epoch, double epoch_s,
                          double run_s, size_t run_epochs);

// A check's score in words: "p_x 0.0625 m, |p| 0.1250 m, 2 lost, aim 3.50 deg
// (off aim)", ‖p‖ when finite, the aim when it has one ("off aim" beyond
// train.quality_max_aim_error_deg).
std::string describe_quality_score(const QualityScore& check);

// A quality check's line: its score and the best check's epoch (no newline).
std::string quality_progress_line(const QualityScore& check, uint32_t best_epoch);

// With a teacher: the share of the last update's samples inside its range, and its weight (no newline).
std::string teacher_progress_line(double inside_share, double weight);

}  // namespace recoil::learning
