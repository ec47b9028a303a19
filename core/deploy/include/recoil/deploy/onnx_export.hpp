// The ONNX export: policy.onnx, IR version 7, opset 13 (ai.onnx), float32.
// Input "observation" [batch, observation_size], output "action" [batch, 3]
// in [-1, 1]; the graph holds the normaliser (Sub, Mul, Clip), the actor
// (Gemm with transB, then Elu / Relu / Tanh) and the final Clip, so it
// computes exactly what the `mlp` plugin and the C export compute. Written
// with recoil's own minimal protobuf encoder (protobuf_writer.hpp).
#pragma once

#include <string>

#include "recoil/deploy/dense_policy.hpp"
#include "recoil/deploy/training_setup.hpp"

namespace recoil::deploy {

inline constexpr int64_t kOnnxIrVersion = 7;
inline constexpr int64_t kOnnxOpset = 13;

// The serialised ModelProto. Its metadata_props hold the sizes and scaling,
// and "recoil_constants": every "#define NAME value" line of the C header
// (c_header(policy, training)), the training values included when given.
std::string onnx_model(const DensePolicy& policy, const TrainingSetup* training = nullptr);

}  // namespace recoil::deploy
