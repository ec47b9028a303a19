#include "recoil/deploy/onnx_export.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <string_view>
#include <vector>

#include "recoil/core/number_text.hpp"
#include "recoil/deploy/c_export.hpp"
#include "recoil/deploy/protobuf_writer.hpp"

namespace recoil::deploy {

namespace {

static_assert(std::endian::native == std::endian::little, "TensorProto.raw_data is little-endian");

// Field numbers of onnx/onnx.proto (proto2, package onnx).
namespace model {  // ModelProto
constexpr uint32_t ir_version = 1, producer_name = 2, producer_version = 3, doc_string = 6, graph = 7,
                   opset_import = 8, metadata_props = 14;
}
namespace opset {  // OperatorSetIdProto
constexpr uint32_t domain = 1, version = 2;
}
namespace entry {  // StringStringEntryProto
constexpr uint32_t key = 1, value = 2;
}
namespace graph {  // GraphProto
constexpr uint32_t node = 1, name = 2, initializer = 5, doc_string = 10, input = 11, output = 12;
}
namespace node {  // NodeProto
constexpr uint32_t input = 1, output = 2, name = 3, op_type = 4, attribute = 5;
}
namespace attribute {  // AttributeProto; type: AttributeType FLOAT = 1, INT = 2
constexpr uint32_t name = 1, f = 2, i = 3, type = 20;
constexpr uint64_t type_float = 1, type_int = 2;
}
namespace tensor {  // TensorProto; data_type: DataType FLOAT = 1
constexpr uint32_t dims = 1, data_type = 2, name = 8, raw_data = 9;
constexpr uint64_t type_float = 1;
}
namespace value_info {  // ValueInfoProto
constexpr uint32_t name = 1, type = 2;
}
namespace type {  // TypeProto.tensor_type, TypeProto.Tensor {elem_type, shape}
constexpr uint32_t tensor_type = 1, elem_type = 1, shape = 2;
}
namespace shape {  // TensorShapeProto.dim, Dimension {dim_value, dim_param}
constexpr uint32_t dim = 1, dim_value = 1, dim_param = 2;
}

std::string number(double value) { return number_text(value); }

ProtoWriter float_tensor(const std::string& name, const std::vector<int64_t>& dims, const float* values,
                         size_t count) {
  ProtoWriter t;
  for (int64_t d : dims) t.int64(tensor::dims, d);
  t.varint(tensor::data_type, tensor::type_float);
  t.bytes(tensor::name, name);
  t.bytes(tensor::raw_data, std::string_view(reinterpret_cast<const char*>(values), count * sizeof(float)));
  return t;
}

// A float32 tensor [batch, columns], batch a symbolic dimension.
ProtoWriter batch_value(const std::string& name, int64_t columns) {
  ProtoWriter batch, width, dims, tensor_type, value_type, value;
  batch.bytes(shape::dim_param, "batch");
  width.int64(shape::dim_value, columns);
  dims.message(shape::dim, batch);
  dims.message(shape::dim, width);
  tensor_type.varint(type::elem_type, tensor::type_float);
  tensor_type.message(type::shape, dims);
  value_type.message(type::tensor_type, tensor_type);
  value.bytes(value_info::name, name);
  value.message(value_info::type, value_type);
  return value;
}

ProtoWriter float_attribute(const std::string& name, float value) {
  ProtoWriter a;
  a.bytes(attribute::name, name);
  a.float32(attribute::f, value);
  a.varint(attribute::type, attribute::type_float);
  return a;
}

ProtoWriter int_attribute(const std::string& name, int64_t value) {
  ProtoWriter a;
  a.bytes(attribute::name, name);
  a.int64(attribute::i, value);
  a.varint(attribute::type, attribute::type_int);
  return a;
}

// The "#define NAME value" lines of a C header, one per line.
std::string header_constants(const std::string& header) {
  std::string constants;
  for (size_t start = 0; start < header.size();) {
    const size_t end = std::min(header.find('\n', start), header.size());
    const std::string_view line(header.data() + start, end - start);
    if (line.starts_with("#define ") && line != "#define RECOIL_POLICY_H")  // not the include guard
      constants.append(header, start, end - start + 1);
    start = end + 1;
  }
  return constants;
}

ProtoWriter metadata(const std::string& key, const std::string& value) {
  ProtoWriter e;
  e.bytes(entry::key, key);
  e.bytes(entry::value, value);
  return e;
}

std::string layout_doc(const DensePolicy& p) {
  std::string doc =
      "A recoil policy exported by `recoil export` from " + p.source_file + ". Trained on: " + p.trained_on +
      ".\nInput 'observation' [batch, " + std::to_string(p.observation_size) + "]: " +
      std::to_string(p.history_steps + 1) +
      " frame(s) of 19 floats, frame 0 the current policy step, frame k the step k policy steps earlier: "
      "e_p = position - set point (3, m, world z up), velocity (3, m/s, world), R body to world (9, row-major), "
      "body rate (3, rad/s, body x forward, z up), o_t the trigger warning (1; " +
      (p.observes_trigger ? std::string("1 from the press of fire until the expected shot, else 0")
                          : std::string("ignored: trained without a trigger")) +
      ").\nOutput 'action' [batch, 3] in [-1, 1]: collective thrust f_a = action[0] * " +
      number(p.max_collective_thrust_n) + " N added to m g, body-rate set points about x and y = action[1..2] * " +
      number(p.max_body_rate_rad_s) + " rad/s. One call every " + number(p.policy_dt_s) + " s.";
  return doc;
}

}  // namespace

std::string onnx_model(const DensePolicy& p, const TrainingSetup* training) {
  std::vector<ProtoWriter> initializers, nodes;
  auto add_tensor = [&](const std::string& name, const std::vector<int64_t>& dims, const float* values,
                        size_t count) { initializers.push_back(float_tensor(name, dims, values, count)); };
  auto add_node = [&](const std::string& op_type, const std::vector<std::string>& inputs, const std::string& output,
                      const std::vector<ProtoWriter>& attributes = {}) {
    ProtoWriter n;
    for (const auto& input : inputs) n.bytes(node::input, input);
    n.bytes(node::output, output);
    n.bytes(node::name, output);
    n.bytes(node::op_type, op_type);
    for (const auto& a : attributes) n.message(node::attribute, a);
    nodes.push_back(std::move(n));
  };

  const int64_t n = p.observation_size;
  // The normaliser, as the `mlp` plugin applies it: (o - mean) * inv_std, clamped.
  add_tensor("observation_mean", {n}, p.input_mean.data(), p.input_mean.size());
  add_tensor("observation_inv_std", {n}, p.input_inv_std.data(), p.input_inv_std.size());
  add_node("Sub", {"observation", "observation_mean"}, "centred");
  std::string x = "normalised";
  if (std::isfinite(p.clip)) {
    const float lo = -p.clip, hi = p.clip;
    add_tensor("observation_clip_min", {}, &lo, 1);
    add_tensor("observation_clip_max", {}, &hi, 1);
    add_node("Mul", {"centred", "observation_inv_std"}, "scaled");
    add_node("Clip", {"scaled", "observation_clip_min", "observation_clip_max"}, x);
  } else {
    add_node("Mul", {"centred", "observation_inv_std"}, x);
  }
  for (size_t layer = 0; layer < p.layers.size(); ++layer) {
    const DenseLayer& d = p.layers[layer];
    const std::string k = std::to_string(layer);
    add_tensor("weight" + k, {d.outputs, d.inputs}, d.weight.data(), d.weight.size());  // [out, in]
    add_tensor("bias" + k, {d.outputs}, d.bias.data(), d.bias.size());
    const bool last = layer + 1 == p.layers.size();
    const std::string linear = last ? "mean_action" : "linear" + k;
    add_node("Gemm", {x, "weight" + k, "bias" + k}, linear, {int_attribute("transB", 1)});
    if (!last) {
      x = "hidden" + k;
      switch (p.activation) {
        case HiddenActivation::elu: add_node("Elu", {linear}, x, {float_attribute("alpha", 1.0f)}); break;
        case HiddenActivation::relu: add_node("Relu", {linear}, x); break;
        case HiddenActivation::tanh: add_node("Tanh", {linear}, x); break;
      }
    }
  }
  const float action_min = -1.0f, action_max = 1.0f;
  add_tensor("action_min", {}, &action_min, 1);
  add_tensor("action_max", {}, &action_max, 1);
  add_node("Clip", {"mean_action", "action_min", "action_max"}, "action");

  ProtoWriter g;
  for (const auto& node_message : nodes) g.message(graph::node, node_message);
  g.bytes(graph::name, "recoil_policy");
  for (const auto& t : initializers) g.message(graph::initializer, t);
  g.bytes(graph::doc_string, layout_doc(p));
  g.message(graph::input, batch_value("observation", n));
  g.message(graph::output, batch_value("action", 3));

  ProtoWriter onnx_opset;
  onnx_opset.bytes(opset::domain, "");
  onnx_opset.int64(opset::version, kOnnxOpset);

  ProtoWriter m;
  m.int64(model::ir_version, kOnnxIrVersion);
  m.bytes(model::producer_name, "recoil");
  m.bytes(model::producer_version, RECOIL_PROJECT_VERSION);  // set by core/deploy/CMakeLists.txt
  m.bytes(model::doc_string, layout_doc(p));
  m.message(model::graph, g);
  m.message(model::opset_import, onnx_opset);
  m.message(model::metadata_props, metadata("observation_size", std::to_string(p.observation_size)));
  m.message(model::metadata_props, metadata("history_steps", std::to_string(p.history_steps)));
  m.message(model::metadata_props, metadata("observes_trigger", p.observes_trigger ? "true" : "false"));
  m.message(model::metadata_props, metadata("policy_dt_s", number(p.policy_dt_s)));
  m.message(model::metadata_props, metadata("max_collective_thrust_n", number(p.max_collective_thrust_n)));
  m.message(model::metadata_props, metadata("max_body_rate_rad_s", number(p.max_body_rate_rad_s)));
  m.message(model::metadata_props, metadata("trained_on", p.trained_on));
  m.message(model::metadata_props, metadata("recoil_constants", header_constants(c_header(p, training))));
  return m.data();
}

}  // namespace recoil::deploy
