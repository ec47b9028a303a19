// One Bullet multibody world holding several free-flying airframes.
//
// Each airframe is a btMultiBody with no links (a floating base) and no
// collider: environments never touch, so the world only integrates. The
// Bullet traps are handled here: stepSimulation(dt, 0) (no hidden
// 1/60 s sub-stepping), coordinate-velocity clamp raised, damping zeroed,
// sleeping off, small collision pools. Forces are cleared by Bullet after
// every step, so they are applied before each one.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

namespace recoil {

struct RigidBodyState {
  std::array<double, 3> position_m{};        // world
  std::array<double, 3> velocity_m_s{};      // world
  std::array<double, 4> attitude_wxyz{1, 0, 0, 0};  // body → world
  std::array<double, 3> body_rate_rad_s{};   // body frame
};

class BulletWorld {
 public:
  BulletWorld(int body_count, double mass_kg, const std::array<double, 3>& inertia_kg_m2, double gravity_m_s2);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  int body_count() const;
  void set_state(int body, const RigidBodyState& state);
  // The body's mass (kg) and principal inertia (kg m², body frame): the real
  // airframe of an episode. Gravity follows the mass.
  void set_mass_properties(int body, double mass_kg, const double* inertia_kg_m2);
  RigidBodyState state(int body) const;
  // The states of bodies [first, first + count) written straight into
  // structure-of-arrays buffers (3, 3, 4 w x y z and 3 doubles per body), the
  // same numbers as state(): the hot loop's copy without a struct per body.
  void read_states(int first, int count, double* position_m, double* velocity_m_s, double* attitude_wxyz,
                   double* body_rate_rad_s) const;
  // Force and torque in the WORLD frame at the centre of mass, for the next step only.
  void apply(int body, const std::array<double, 3>& force_world_n, const std::array<double, 3>& torque_world_nm);
  // The same for bodies [first, first + count): 3 doubles of force and of torque per body.
  void apply_all(int first, int count, const double* force_world_n, const double* torque_world_nm);
  void step(double dt_s);

  // Everything Bullet keeps of one body from one step to the next, exactly as
  // it stores it (bullet_world.cpp lists it), so that a body loaded into any
  // world of the same airframe continues bit-identically. set_state() cannot
  // do that: it rotates the body rate into the world frame, which rounds.
  static constexpr size_t kBodyStateDoubles = 26;
  void save_body(int body, double* out) const;  // kBodyStateDoubles values
  void load_body(int body, const double* in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace recoil
