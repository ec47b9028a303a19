// Errors found while reading a scenario, each "file:line: key: what is wrong".
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace recoil {

class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

class Diagnostics {
 public:
  void error(std::string message) { messages_.push_back(std::move(message)); }
  bool empty() const { return messages_.empty(); }
  const std::vector<std::string>& messages() const { return messages_; }
  // Throws ScenarioError if any error was recorded.
  void throw_if_any() const;

 private:
  std::vector<std::string> messages_;
};

// The closest candidate within a small edit distance, or "" if none is close.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace recoil
