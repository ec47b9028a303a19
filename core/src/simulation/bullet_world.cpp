#include "recoil/core/bullet_world.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <stdexcept>

namespace recoil {

struct BulletWorld::Impl {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btMultiBody>> bodies;
};

BulletWorld::BulletWorld(int body_count, double mass_kg, const std::array<double, 3>& inertia, double gravity_m_s2)
    : impl_(std::make_unique<Impl>()) {
  btDefaultCollisionConstructionInfo pools;  // the defaults reserve ~7 MB per world; nothing collides here
  pools.m_defaultMaxPersistentManifoldPoolSize = 16;
  pools.m_defaultMaxCollisionAlgorithmPoolSize = 16;
  impl_->collision_config = std::make_unique<btDefaultCollisionConfiguration>(pools);
  impl_->dispatcher = std::make_unique<btCollisionDispatcher>(impl_->collision_config.get());
  impl_->broadphase = std::make_unique<btDbvtBroadphase>();
  impl_->solver = std::make_unique<btMultiBodyConstraintSolver>();
  impl_->world = std::make_unique<btMultiBodyDynamicsWorld>(impl_->dispatcher.get(), impl_->broadphase.get(),
                                                           impl_->solver.get(), impl_->collision_config.get());
  impl_->world->setGravity(btVector3(0, 0, -gravity_m_s2));
  for (int i = 0; i < body_count; ++i) {
    auto body = std::make_unique<btMultiBody>(0, mass_kg, btVector3(inertia[0], inertia[1], inertia[2]),
                                              /*fixedBase=*/false, /*canSleep=*/false);
    body->setLinearDamping(0);
    body->setAngularDamping(0);
    body->setMaxCoordinateVelocity(1e30);  // Bullet clamps base speed to 100 by default
    body->setUseGyroTerm(true);
    body->setCanSleep(false);
    body->finalizeMultiDof();
    if (body->getNumDofs() != 0) throw std::logic_error("BulletWorld: an airframe is a floating base without joints");
    impl_->world->addMultiBody(body.get());
    impl_->bodies.push_back(std::move(body));
  }
}

BulletWorld::~BulletWorld() {
  for (auto& body : impl_->bodies) impl_->world->removeMultiBody(body.get());
}

int BulletWorld::body_count() const { return static_cast<int>(impl_->bodies.size()); }

void BulletWorld::set_state(int i, const RigidBodyState& s) {
  btMultiBody& body = *impl_->bodies[i];
  const btQuaternion body_to_world(s.attitude_wxyz[1], s.attitude_wxyz[2], s.attitude_wxyz[3], s.attitude_wxyz[0]);
  body.setBasePos(btVector3(s.position_m[0], s.position_m[1], s.position_m[2]));
  body.setWorldToBaseRot(body_to_world.inverse());
  body.setBaseVel(btVector3(s.velocity_m_s[0], s.velocity_m_s[1], s.velocity_m_s[2]));
  const btVector3 omega_world =
      quatRotate(body_to_world, btVector3(s.body_rate_rad_s[0], s.body_rate_rad_s[1], s.body_rate_rad_s[2]));
  body.setBaseOmega(omega_world);  // Bullet keeps the base rate in the world frame
  body.clearForcesAndTorques();
}

void BulletWorld::set_mass_properties(int i, double mass_kg, const double* inertia) {
  btMultiBody& body = *impl_->bodies[i];
  body.setBaseMass(mass_kg);
  body.setBaseInertia(btVector3(inertia[0], inertia[1], inertia[2]));
}

namespace {
// One body's state as RigidBodyState holds it; state() and read_states() share it.
inline void read_body(const btMultiBody& body, double* p_out, double* v_out, double* q_out, double* w_out) {
  const btVector3& p = body.getBasePos();
  const btVector3 v = body.getBaseVel();
  const btQuaternion body_to_world = body.getWorldToBaseRot().inverse();
  const btVector3 omega_body = quatRotate(body.getWorldToBaseRot(), body.getBaseOmega());
  p_out[0] = p.x(), p_out[1] = p.y(), p_out[2] = p.z();
  v_out[0] = v.x(), v_out[1] = v.y(), v_out[2] = v.z();
  q_out[0] = body_to_world.w(), q_out[1] = body_to_world.x(), q_out[2] = body_to_world.y(), q_out[3] = body_to_world.z();
  w_out[0] = omega_body.x(), w_out[1] = omega_body.y(), w_out[2] = omega_body.z();
}
}  // namespace

RigidBodyState BulletWorld::state(int i) const {
  RigidBodyState s;
  read_body(*impl_->bodies[i], s.position_m.data(), s.velocity_m_s.data(), s.attitude_wxyz.data(),
            s.body_rate_rad_s.data());
  return s;
}

void BulletWorld::read_states(int first, int count, double* position_m, double* velocity_m_s, double* attitude_wxyz,
                              double* body_rate_rad_s) const {
  const auto& bodies = impl_->bodies;
  for (int i = 0; i < count; ++i)
    read_body(*bodies[first + i], position_m + 3 * i, velocity_m_s + 3 * i, attitude_wxyz + 4 * i,
              body_rate_rad_s + 3 * i);
}

void BulletWorld::apply(int i, const std::array<double, 3>& f, const std::array<double, 3>& t) {
  btMultiBody& body = *impl_->bodies[i];
  body.addBaseForce(btVector3(f[0], f[1], f[2]));
  body.addBaseTorque(btVector3(t[0], t[1], t[2]));
}

void BulletWorld::apply_all(int first, int count, const double* f, const double* t) {
  const auto& bodies = impl_->bodies;
  for (int i = 0; i < count; ++i) {
    btMultiBody& body = *bodies[first + i];
    body.addBaseForce(btVector3(f[3 * i], f[3 * i + 1], f[3 * i + 2]));
    body.addBaseTorque(btVector3(t[3 * i], t[3 * i + 1], t[3 * i + 2]));
  }
}

void BulletWorld::step(double dt_s) { impl_->world->stepSimulation(dt_s, 0); }

// What a floating base without joints keeps across steps (Bullet 3.24,
// btMultiBody): m_basePos and m_baseQuat (world to body, as stored: not its
// inverse), their "interpolate" copies, and m_realBuf, of 6 + 2 n + n² + 6 =
// 12 values for n = 0 dofs (angular then linear velocity, world frame, then
// the position-correction vector). The rest is cleared at the end of every
// step (forces and torques, constraint forces, m_deltaV, m_splitV),
// recomputed from the airframe before it is read (m_matrixBuf,
// m_vectorBuf, the cached inertia), set per episode by set_mass_properties
// (mass, inertia: the environment keeps and restores them), or fixed in the
// constructor (damping, sleeping off, gyro term). The world keeps nothing across
// steps either: stepSimulation(dt, 0) takes one variable step, no
// interpolation clock.
namespace {
constexpr int kVelocityBufferSize = 12;
static_assert(3 + 4 + 3 + 4 + kVelocityBufferSize == BulletWorld::kBodyStateDoubles);
}  // namespace

void BulletWorld::save_body(int i, double* out) const {
  const btMultiBody& body = *impl_->bodies[i];
  auto put3 = [&](const btVector3& v) {
    for (int k = 0; k < 3; ++k) *out++ = v[k];
  };
  auto put4 = [&](const btQuaternion& q) {
    for (int k = 0; k < 4; ++k) *out++ = q[k];  // x, y, z, w
  };
  put3(body.getBasePos());
  put4(body.getWorldToBaseRot());
  put3(body.getInterpolateBasePos());
  put4(body.getInterpolateWorldToBaseRot());
  const btScalar* velocity = body.getVelocityVector();
  for (int k = 0; k < kVelocityBufferSize; ++k) *out++ = velocity[k];
}

void BulletWorld::load_body(int i, const double* in) {
  btMultiBody& body = *impl_->bodies[i];
  auto get3 = [&] {
    const btVector3 v(in[0], in[1], in[2]);
    in += 3;
    return v;
  };
  auto get4 = [&] {
    const btQuaternion q(in[0], in[1], in[2], in[3]);
    in += 4;
    return q;
  };
  body.setBasePos(get3());
  body.setWorldToBaseRot(get4());
  body.setInterpolateBasePos(get3());
  body.setInterpolateWorldToBaseRot(get4());
  // No setter for the whole buffer; Bullet's own world writes it the same way.
  btScalar* velocity = const_cast<btScalar*>(body.getVelocityVector());
  for (int k = 0; k < kVelocityBufferSize; ++k) velocity[k] = in[k];
  body.clearForcesAndTorques();
  body.clearConstraintForces();
}

}  // namespace recoil
