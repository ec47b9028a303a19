// The hidden-layer activation of the actor and critic MLPs, by name (the
// [train] key and the policy file store the name).
#pragma once

#include <stdexcept>
#include <string>

namespace recoil::learning {

enum class Activation { elu, relu, tanh };

inline const char* activation_name(Activation activation) {
  switch (activation) {
    case Activation::elu: return "elu";
    case Activation::relu: return "relu";
    case Activation::tanh: return "tanh";
  }
  return "unknown";
}

inline Activation parse_activation(const std::string& name) {
  if (name == "elu") return Activation::elu;
  if (name == "relu") return Activation::relu;
  if (name == "tanh") return Activation::tanh;
  throw std::invalid_argument("unknown activation \"" + name + "\" (expected \"elu\", \"relu\" or \"tanh\")");
}

}  // namespace recoil::learning
