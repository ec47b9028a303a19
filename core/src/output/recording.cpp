// episodes.mcap: what Foxglove (and other MCAP readers) open. Per policy P
// and episode E, under /P/E/ (spaces in names become '_'):
//   pose      foxglove.FrameTransform  world → P/E/body, every policy step
//   airframe  foxglove.SceneUpdate     the airframe model in P/E/body at t = 0,
//                                      the trigger light while the warning is on,
//                                      the jet ray and recoil arrow at the shot
//   error     recoil.PositionError     e_p (m), every step
//   action    recoil.Action            the commanded thrust and body rates, every step
//   trigger   recoil.Trigger           o_t and the disturbance force, every step
// plus /set_point (a SceneUpdate in world) and /run (what made the run), once.
// Log and publish times are the simulation clock (ns from the episode's start).
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>

#include "recoil/core/json_writer.hpp"
#include "recoil/core/mcap_writer.hpp"
#include "recoil/core/provenance.hpp"
#include "recoil/core/replay.hpp"

namespace recoil {

namespace {

// The JSON Schemas of the messages. Foxglove knows its own by name; these
// list the fields recoil writes.
const char* const kTime = R"j({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})j";
const char* const kDuration = R"j({"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})j";
const char* const kVector3 = R"j({"title":"foxglove.Vector3","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]})j";
const char* const kQuaternion = R"j({"title":"foxglove.Quaternion","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}},"required":["x","y","z","w"]})j";
const char* const kColor = R"j({"title":"foxglove.Color","type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}},"required":["r","g","b","a"]})j";

std::string pose_schema() {
  return std::string(R"j({"title":"foxglove.Pose","type":"object","properties":{"position":)j") + kVector3 +
         R"j(,"orientation":)j" + kQuaternion + R"j(},"required":["position","orientation"]})j";
}

std::string frame_transform_schema() {
  return std::string(R"j({"title":"foxglove.FrameTransform","description":"A transform between two reference frames in 3D space","type":"object","properties":{"timestamp":)j") +
         kTime + R"j(,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":)j" + kVector3 +
         R"j(,"rotation":)j" + kQuaternion +
         R"j(},"required":["timestamp","parent_frame_id","child_frame_id","translation","rotation"]})j";
}

std::string scene_update_schema() {
  const std::string pose = pose_schema();
  auto primitive = [&](const char* title, const std::string& fields, const char* required) {
    return std::string(R"j({"type":"array","items":{"title":")j") + title +
           R"j(","type":"object","properties":{"pose":)j" + pose + fields + R"j(,"color":)j" + kColor +
           R"j(},"required":[)j" + required + "]}}";
  };
  const std::string arrows = primitive(
      "foxglove.ArrowPrimitive",
      R"j(,"shaft_length":{"type":"number"},"shaft_diameter":{"type":"number"},"head_length":{"type":"number"},"head_diameter":{"type":"number"})j",
      R"j("pose","shaft_length","shaft_diameter","head_length","head_diameter","color")j");
  const std::string cubes = primitive("foxglove.CubePrimitive", std::string(R"j(,"size":)j") + kVector3, R"j("pose","size","color")j");
  const std::string spheres = primitive("foxglove.SpherePrimitive", std::string(R"j(,"size":)j") + kVector3, R"j("pose","size","color")j");
  const std::string cylinders = primitive(
      "foxglove.CylinderPrimitive",
      std::string(R"j(,"size":)j") + kVector3 + R"j(,"bottom_scale":{"type":"number"},"top_scale":{"type":"number"})j",
      R"j("pose","size","bottom_scale","top_scale","color")j");
  const char* const other = R"j({"type":"array","items":{"type":"object"}})j";
  return std::string(R"j({"title":"foxglove.SceneUpdate","description":"An update to the entities displayed in a 3D scene","type":"object","properties":{"deletions":{"type":"array","items":{"title":"foxglove.SceneEntityDeletion","type":"object","properties":{"timestamp":)j") +
         kTime + R"j(,"type":{"oneOf":[{"title":"MATCHING_ID","const":0},{"title":"ALL","const":1}]},"id":{"type":"string"}},"required":["timestamp","type","id"]}},"entities":{"type":"array","items":{"title":"foxglove.SceneEntity","type":"object","properties":{"timestamp":)j" +
         kTime + R"j(,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":)j" + kDuration +
         R"j(,"frame_locked":{"type":"boolean"},"metadata":{"type":"array","items":{"type":"object","properties":{"key":{"type":"string"},"value":{"type":"string"}}}},"arrows":)j" +
         arrows + R"j(,"cubes":)j" + cubes + R"j(,"spheres":)j" + spheres + R"j(,"cylinders":)j" + cylinders +
         R"j(,"lines":)j" + other + R"j(,"triangles":)j" + other + R"j(,"texts":)j" + other + R"j(,"models":)j" + other +
         R"j(}}}},"required":["deletions","entities"]})j";
}

const char* const kErrorSchema = R"j({"title":"recoil.PositionError","description":"e_p: position relative to the set point, world frame (m)","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"norm":{"type":"number"}},"required":["x","y","z","norm"]})j";
const char* const kActionSchema = R"j({"title":"recoil.Action","description":"The policy's command: collective thrust without gravity (N) and body rates (rad/s)","type":"object","properties":{"thrust_n":{"type":"number"},"body_rate_x_rad_s":{"type":"number"},"body_rate_y_rad_s":{"type":"number"}},"required":["thrust_n","body_rate_x_rad_s","body_rate_y_rad_s"]})j";
const char* const kTriggerSchema = R"j({"title":"recoil.Trigger","description":"o_t the policy saw, and the disturbance force over the step (N, body frame)","type":"object","properties":{"value":{"type":"number"},"force_body_n":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}},"required":["value","force_body_n"]})j";
const char* const kRunSchema = R"j({"title":"recoil.Run","description":"What made the recording","type":"object","properties":{"title":{"type":"string"},"command":{"type":"string"},"policies":{"type":"array","items":{"type":"string"}},"episodes":{"type":"array","items":{"type":"string"}},"episodes_in_run":{"type":"integer"},"note":{"type":"string"}}})j";

using Json = JsonWriter;

std::string topic_part(std::string s) {
  for (char& c : s)
    if (c == ' ' || c == '/') c = '_';
  return s;
}

uint64_t nanoseconds(double t_s) { return t_s > 0 ? static_cast<uint64_t>(std::llround(t_s * 1e9)) : 0; }

// The empty primitive lists a SceneEntity carries besides the ones given.
void remaining_primitives(Json& j, std::initializer_list<const char*> given) {
  for (const char* kind : {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
    bool listed = false;
    for (const char* g : given) listed |= std::string(g) == kind;
    if (!listed) j.open_array(kind).close();
  }
}

void identity_pose(Json& j, double x, double y, double z, double qw = 1, double qx = 0, double qy = 0, double qz = 0) {
  j.open("pose").vec3("position", x, y, z).quat("orientation", qw, qx, qy, qz).close();
}

Json& entity_head(Json& j, uint64_t ns, const std::string& frame, const char* id, uint64_t lifetime_ns) {
  j.open().time("timestamp", ns).string("frame_id", frame).string("id", id);
  j.open("lifetime").integer("sec", lifetime_ns / 1000000000).integer("nsec", lifetime_ns % 1000000000).close();
  j.boolean("frame_locked", true).open_array("metadata").close();
  return j;
}

// The airframe in its body frame: hub, an arm to each rotor, the rotor discs
// where airframe.rotors puts them (front ones orange; a small ring on each,
// red for spin +1, clockwise seen from above, blue for −1, counter-clockwise),
// the cannon and its axis. The entity's metadata lists the rotors.
std::string airframe_update(uint64_t ns, const std::string& frame, const ReplayAirframe& airframe) {
  Json j;
  j.open().open_array("deletions").close().open_array("entities");
  j.open().time("timestamp", ns).string("frame_id", frame).string("id", "airframe");
  j.open("lifetime").integer("sec", 0).integer("nsec", 0).close();
  j.boolean("frame_locked", true).open_array("metadata");
  j.open().string("key", "rotors").string("value", std::to_string(airframe.rotor_count())).close();
  for (uint32_t r = 0; r < airframe.rotor_count(); ++r) {
    const double* p = &airframe.rotor_position_m[3 * r];
    char value[96];
    std::snprintf(value, sizeof value, "%.6g %.6g %.6g spin %+.0f", p[0], p[1], p[2], airframe.rotor_spin[r]);
    j.open().string("key", "rotor_" + std::to_string(r + 1)).string("value", value).close();
  }
  j.close();
  j.open_array("cubes");
  j.open();
  identity_pose(j, 0, 0, 0);
  j.vec3("size", 0.16, 0.16, 0.06).color(0.3, 0.32, 0.36, 1).close();
  for (uint32_t r = 0; r < airframe.rotor_count(); ++r) {  // the arm: hub to rotor, turned about z
    const double x = airframe.rotor_position_m[3 * r], y = airframe.rotor_position_m[3 * r + 1];
    const double half = std::atan2(y, x) / 2;
    j.open();
    identity_pose(j, x / 2, y / 2, 0, std::cos(half), 0, 0, std::sin(half));
    j.vec3("size", std::hypot(x, y), 0.025, 0.02).color(0.2, 0.2, 0.22, 1).close();
  }
  j.close();
  j.open_array("cylinders");
  for (uint32_t r = 0; r < airframe.rotor_count(); ++r) {
    const double* p = &airframe.rotor_position_m[3 * r];
    const bool front = p[0] > 1e-9;
    j.open();
    identity_pose(j, p[0], p[1], p[2] + 0.03);
    j.vec3("size", 0.22, 0.22, 0.008).number("bottom_scale", 1).number("top_scale", 1);
    j.color(front ? 0.95 : 0.6, front ? 0.55 : 0.6, front ? 0.2 : 0.65, 0.6).close();
    const bool clockwise = airframe.rotor_spin[r] > 0;
    j.open();
    identity_pose(j, p[0], p[1], p[2] + 0.036);
    j.vec3("size", 0.06, 0.06, 0.006).number("bottom_scale", 1).number("top_scale", 1);
    j.color(clockwise ? 0.9 : 0.2, 0.25, clockwise ? 0.2 : 0.9, 0.9).close();
  }
  j.open();  // the cannon barrel along body +x: a cylinder's axis is its z, turned +90° about y
  identity_pose(j, 0.14, 0, -0.03, std::sqrt(0.5), 0, std::sqrt(0.5), 0);
  j.vec3("size", 0.045, 0.045, 0.2).number("bottom_scale", 1).number("top_scale", 0.8).color(0.15, 0.35, 0.8, 1).close();
  j.close();
  j.open_array("arrows").open();
  identity_pose(j, 0.24, 0, -0.03);
  j.number("shaft_length", 0.5).number("shaft_diameter", 0.008).number("head_length", 0.06).number("head_diameter", 0.03);
  j.color(0.95, 0.85, 0.2, 0.8).close().close();
  remaining_primitives(j, {"cubes", "cylinders", "arrows"});
  j.close().close().close();
  return j.take();
}

std::string trigger_light_update(uint64_t ns, const std::string& frame, bool on) {
  Json j;
  j.open().open_array("deletions");
  if (!on) j.open().time("timestamp", ns).integer("type", 0).string("id", "trigger_light").close();
  j.close().open_array("entities");
  if (on) {
    entity_head(j, ns, frame, "trigger_light", 0);
    j.open_array("spheres").open();
    identity_pose(j, 0, 0, 0.07);
    j.vec3("size", 0.06, 0.06, 0.06).color(1, 0.1, 0.05, 1).close().close();
    remaining_primitives(j, {"spheres"});
    j.close();
  }
  j.close().close();
  return j.take();
}

// At the shot: the jet along the cannon axis (body +x) and the recoil force from the centre.
std::string shot_update(uint64_t ns, const std::string& frame, const std::array<double, 3>& f_body_n, uint64_t lifetime_ns) {
  const double f = std::hypot(f_body_n[0], f_body_n[1], f_body_n[2]);
  // The rotation taking +x onto f / |f|: about x × f by the angle between them.
  const double ux = f_body_n[0] / f, uy = f_body_n[1] / f, uz = f_body_n[2] / f;
  double qw = 1 + ux, qx = 0, qy = -uz, qz = uy;
  double norm = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  if (norm < 1e-9) {  // f along −x: half a turn about z
    qw = 0, qx = 0, qy = 0, qz = 1, norm = 1;
  }
  Json j;
  j.open().open_array("deletions").close().open_array("entities");
  entity_head(j, ns, frame, "shot", lifetime_ns);
  j.open_array("arrows");
  j.open();
  identity_pose(j, 0.24, 0, -0.03);
  j.number("shaft_length", 3.0).number("shaft_diameter", 0.03).number("head_length", 0.2).number("head_diameter", 0.08);
  j.color(0.2, 0.6, 1.0, 0.9).close();
  j.open();
  identity_pose(j, 0, 0, 0, qw / norm, qx / norm, qy / norm, qz / norm);
  const double length_m = f / 1000.0;  // 1 m per kN
  j.number("shaft_length", 0.8 * length_m).number("shaft_diameter", 0.04).number("head_length", 0.2 * length_m + 0.05);
  j.number("head_diameter", 0.1).color(1.0, 0.15, 0.1, 0.95).close();
  j.close();
  remaining_primitives(j, {"arrows"});
  j.close().close().close();
  return j.take();
}

}  // namespace

void write_episodes_mcap(const ReplayData& data, OutputFile& file) {
  try {
    write_episodes_mcap(data, file.stream());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file.path() + ": " + e.what());  // "PATH: mcap: write failed: No space left on device"
  }
}

void write_episodes_mcap(const ReplayData& data, std::ostream& out) {
  McapWriter mcap(out, "", "recoil " + recoil_version());
  const uint16_t transform_schema = mcap.add_schema("foxglove.FrameTransform", "jsonschema", frame_transform_schema());
  const uint16_t scene_schema = mcap.add_schema("foxglove.SceneUpdate", "jsonschema", scene_update_schema());
  const uint16_t error_schema = mcap.add_schema("recoil.PositionError", "jsonschema", kErrorSchema);
  const uint16_t action_schema = mcap.add_schema("recoil.Action", "jsonschema", kActionSchema);
  const uint16_t trigger_schema = mcap.add_schema("recoil.Trigger", "jsonschema", kTriggerSchema);
  const uint16_t run_schema = mcap.add_schema("recoil.Run", "jsonschema", kRunSchema);

  Json j;
  const uint16_t run = mcap.add_channel(run_schema, "/run", "json");
  j.open().string("title", data.title).string("command", data.command).open_array("policies");
  for (const auto& p : data.policies) j.string(nullptr, p);
  j.close().open_array("episodes");
  for (const auto& e : data.episodes) j.string(nullptr, e);
  j.close().integer("episodes_in_run", static_cast<long long>(data.episodes_in_run));
  j.string("note", replay_decimation_note(data)).close();
  mcap.write_message(run, 0, j.take());

  const uint16_t set_point = mcap.add_channel(scene_schema, "/set_point", "json");
  j.open().open_array("deletions").close().open_array("entities");
  entity_head(j, 0, "world", "set_point", 0);
  j.open_array("spheres").open();
  identity_pose(j, 0, 0, 0);
  j.vec3("size", 0.08, 0.08, 0.08).color(0.1, 0.8, 0.3, 0.7).close().close();
  remaining_primitives(j, {"spheres"});
  j.close().close().close();
  mcap.write_message(set_point, 0, j.take());

  const uint64_t shot_lifetime_ns = nanoseconds(0.3);
  for (const ReplayTrack& track : data.tracks) {
    const std::string policy = data.policies.at(track.policy), episode = data.episodes.at(track.episode);
    // Appended piece by piece: GCC 12 warns wrongly (-Wrestrict) about "/" + std::string.
    std::string frame = topic_part(policy);
    frame += '/';
    frame += topic_part(episode);
    std::string prefix(1, '/');
    prefix += frame;
    frame += "/body";
    const std::map<std::string, std::string> meta = {{"policy", policy}, {"episode", episode},
                                                     {"lost", track.lost || track.diverged ? "true" : "false"}};
    const uint16_t pose = mcap.add_channel(transform_schema, prefix + "/pose", "json", meta);
    const uint16_t airframe = mcap.add_channel(scene_schema, prefix + "/airframe", "json", meta);
    const uint16_t error = mcap.add_channel(error_schema, prefix + "/error", "json", meta);
    const uint16_t action = mcap.add_channel(action_schema, prefix + "/action", "json", meta);
    const uint16_t trigger = mcap.add_channel(trigger_schema, prefix + "/trigger", "json", meta);
    bool light_on = false;
    for (size_t k = 0; k < track.rows.size(); ++k) {
      const TimeseriesRow& r = track.rows[k];
      const uint64_t ns = nanoseconds(r.t_s);
      const auto& p = r.position_m;
      const auto& q = r.attitude_wxyz;
      j.open().time("timestamp", ns).string("parent_frame_id", "world").string("child_frame_id", frame);
      j.vec3("translation", p[0], p[1], p[2]).quat("rotation", q[0], q[1], q[2], q[3]).close();
      mcap.write_message(pose, ns, j.take());
      if (k == 0) mcap.write_message(airframe, ns, airframe_update(ns, frame, airframe_of_policy(data, track.policy)));
      if ((r.trigger > 0) != light_on) {
        light_on = r.trigger > 0;
        mcap.write_message(airframe, ns, trigger_light_update(ns, frame, light_on));
      }
      if (std::hypot(r.force_body_n[0], r.force_body_n[1], r.force_body_n[2]) > 1.0)
        mcap.write_message(airframe, ns, shot_update(ns, frame, r.force_body_n, shot_lifetime_ns));
      j.open().number("x", p[0]).number("y", p[1]).number("z", p[2]).number("norm", std::hypot(p[0], p[1], p[2])).close();
      mcap.write_message(error, ns, j.take());
      j.open().number("thrust_n", r.thrust_cmd_n).number("body_rate_x_rad_s", r.body_rate_cmd_rad_s[0]);
      j.number("body_rate_y_rad_s", r.body_rate_cmd_rad_s[1]).close();
      mcap.write_message(action, ns, j.take());
      j.open().number("value", r.trigger).vec3("force_body_n", r.force_body_n[0], r.force_body_n[1], r.force_body_n[2]).close();
      mcap.write_message(trigger, ns, j.take());
    }
  }
  mcap.finish();
}

}  // namespace recoil
