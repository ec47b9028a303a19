// The MAVLink 2 messages recoil knows: PX4's simulator interface, the
// offboard attitude/rate set point and the named value carrying the warning.
// Transcribed from mavlink_messages.xml (a copy of the MAVLink definitions,
// with their licence); tests/px4 checks every field, type, length and
// CRC_EXTRA here against that file.
#include "recoil/px4/mavlink.hpp"

namespace recoil::px4::mavlink {

namespace {

const FieldDef kHeartbeat[] = {
    {"type", FieldType::u8, 1, false},
    {"autopilot", FieldType::u8, 1, false},
    {"base_mode", FieldType::u8, 1, false},
    {"custom_mode", FieldType::u32, 1, false},
    {"system_status", FieldType::u8, 1, false},
    {"mavlink_version", FieldType::u8, 1, false},
};

const FieldDef kSetAttitudeTarget[] = {
    {"time_boot_ms", FieldType::u32, 1, false},
    {"target_system", FieldType::u8, 1, false},
    {"target_component", FieldType::u8, 1, false},
    {"type_mask", FieldType::u8, 1, false},
    {"q", FieldType::f32, 4, false},
    {"body_roll_rate", FieldType::f32, 1, false},
    {"body_pitch_rate", FieldType::f32, 1, false},
    {"body_yaw_rate", FieldType::f32, 1, false},
    {"thrust", FieldType::f32, 1, false},
    {"thrust_body", FieldType::f32, 3, true},
};

const FieldDef kHilActuatorControls[] = {
    {"time_usec", FieldType::u64, 1, false},
    {"controls", FieldType::f32, 16, false},
    {"mode", FieldType::u8, 1, false},
    {"flags", FieldType::u64, 1, false},
};

const FieldDef kHilSensor[] = {
    {"time_usec", FieldType::u64, 1, false},
    {"xacc", FieldType::f32, 1, false},
    {"yacc", FieldType::f32, 1, false},
    {"zacc", FieldType::f32, 1, false},
    {"xgyro", FieldType::f32, 1, false},
    {"ygyro", FieldType::f32, 1, false},
    {"zgyro", FieldType::f32, 1, false},
    {"xmag", FieldType::f32, 1, false},
    {"ymag", FieldType::f32, 1, false},
    {"zmag", FieldType::f32, 1, false},
    {"abs_pressure", FieldType::f32, 1, false},
    {"diff_pressure", FieldType::f32, 1, false},
    {"pressure_alt", FieldType::f32, 1, false},
    {"temperature", FieldType::f32, 1, false},
    {"fields_updated", FieldType::u32, 1, false},
    {"id", FieldType::u8, 1, true},
};

const FieldDef kHilGps[] = {
    {"time_usec", FieldType::u64, 1, false},
    {"fix_type", FieldType::u8, 1, false},
    {"lat", FieldType::i32, 1, false},
    {"lon", FieldType::i32, 1, false},
    {"alt", FieldType::i32, 1, false},
    {"eph", FieldType::u16, 1, false},
    {"epv", FieldType::u16, 1, false},
    {"vel", FieldType::u16, 1, false},
    {"vn", FieldType::i16, 1, false},
    {"ve", FieldType::i16, 1, false},
    {"vd", FieldType::i16, 1, false},
    {"cog", FieldType::u16, 1, false},
    {"satellites_visible", FieldType::u8, 1, false},
    {"id", FieldType::u8, 1, true},
    {"yaw", FieldType::u16, 1, true},
};

const FieldDef kHilStateQuaternion[] = {
    {"time_usec", FieldType::u64, 1, false},
    {"attitude_quaternion", FieldType::f32, 4, false},
    {"rollspeed", FieldType::f32, 1, false},
    {"pitchspeed", FieldType::f32, 1, false},
    {"yawspeed", FieldType::f32, 1, false},
    {"lat", FieldType::i32, 1, false},
    {"lon", FieldType::i32, 1, false},
    {"alt", FieldType::i32, 1, false},
    {"vx", FieldType::i16, 1, false},
    {"vy", FieldType::i16, 1, false},
    {"vz", FieldType::i16, 1, false},
    {"ind_airspeed", FieldType::u16, 1, false},
    {"true_airspeed", FieldType::u16, 1, false},
    {"xacc", FieldType::i16, 1, false},
    {"yacc", FieldType::i16, 1, false},
    {"zacc", FieldType::i16, 1, false},
};

const FieldDef kNamedValueFloat[] = {
    {"time_boot_ms", FieldType::u32, 1, false},
    {"name", FieldType::ch, 10, false},
    {"value", FieldType::f32, 1, false},
};

const MessageDef kMessages[] = {
    {0, "HEARTBEAT", kHeartbeat, 50},
    {82, "SET_ATTITUDE_TARGET", kSetAttitudeTarget, 49},
    {93, "HIL_ACTUATOR_CONTROLS", kHilActuatorControls, 47},
    {107, "HIL_SENSOR", kHilSensor, 108},
    {113, "HIL_GPS", kHilGps, 124},
    {115, "HIL_STATE_QUATERNION", kHilStateQuaternion, 4},
    {251, "NAMED_VALUE_FLOAT", kNamedValueFloat, 170},
};

}  // namespace

std::span<const MessageDef> messages() { return kMessages; }

}  // namespace recoil::px4::mavlink
