// SPDX-License-Identifier: MIT
// Rigid floes without contact: inertia from the particles, uniform motion, and a torque-free
// tumble that keeps its angular momentum (the gyroscopic term) — the DualSPHysics #72/#74
// failure modes, as cheap tests.
#include "engine/store/body_store.hpp"
#include "engine/store/core_components.hpp"
#include "systems/register_builtin.hpp"
#include "tests/support/scene_runner.hpp"
#include "systems/components/particle_kind.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <Eigen/LU>

using namespace engine;
using systems::ParticleKind;

namespace {
std::string floe_scene(const std::string& floes, const std::string& gravity = "[0.0, 0.0, 0.0]") {
  return fmt::format(R"(
dimension = 3
spacing = 0.005
end_time = 1.0
gravity = {}
systems = ["mps/time_step", "dem/rigid_integrate"]
[domain]
min = [-5.0, -5.0, -5.0]
max = [5.0, 5.0, 5.0]
[time]
max_velocity = 1.0
dt = 1e-4
{}
)",
                     gravity, floes);
}

const char* kTwoFloes = R"(
[[floe]]
label = "A"
size = [0.04, 0.02, 0.015]
centre = [0.0, 0.0, 0.0]
density = 868.0
material = "polypropylene"
velocity = [0.3, -0.2, 0.1]
[[floe]]
label = "B"
size = [0.04, 0.02, 0.015]
centre = [0.2, 0.1, 0.0]
rotation_deg = [10.0, 35.0, -20.0]
density = 868.0
material = "polypropylene"
angular_velocity = [3.0, 1.0, 10.0]
)";
}  // namespace

TEST_CASE("RigidBody.inertia_from_particles_is_the_cuboid_s_and_identical_floes_get_identical_inertia") {
  auto sim = floe_test::load_text(floe_scene(kTwoFloes));
  const auto& b = sim->resources().get<BodyStore>().bodies;
  REQUIRE(b.size() == 2);
  const double m = 868.0 * 0.04 * 0.02 * 0.015;
  CHECK(b[0].mass == doctest::Approx(m).epsilon(1e-12));
  const double a = 0.04, w = 0.02, h = 0.015;
  CHECK(b[0].inertia_body(0, 0) == doctest::Approx(m / 12 * (w * w + h * h)).epsilon(1e-12));
  CHECK(b[0].inertia_body(1, 1) == doctest::Approx(m / 12 * (a * a + h * h)).epsilon(1e-12));
  CHECK(b[0].inertia_body(2, 2) == doctest::Approx(m / 12 * (a * a + w * w)).epsilon(1e-12));
  CHECK(std::abs(b[0].inertia_body(0, 1)) < 1e-15);
  CHECK((b[0].inertia_body - b[1].inertia_body).norm() < 1e-15);  // the rotated twin: same body inertia
  // Kinds: an 8 x 4 x 3 lattice has 96 particles, 6 x 2 x 1 = 12 of them inside the shell.
  CHECK(sim->store().range(ParticleKind::FloeWall).size() == 2 * 84);
  CHECK(sim->store().range(ParticleKind::FloeInner).size() == 2 * 12);
}

TEST_CASE("RigidBody.free_body_without_forces_moves_uniformly_and_stays_rigid") {
  auto sim = floe_test::load_text(floe_scene(kTwoFloes));
  const auto& bodies = sim->resources().get<BodyStore>().bodies;
  const Vec3 c0 = bodies[0].com, v0 = bodies[0].velocity;
  const auto& pos = sim->store().column<Position>();
  const auto& parts = bodies[0].particles;
  const double d01 = (pos[static_cast<std::size_t>(parts[0])] - pos[static_cast<std::size_t>(parts.back())]).norm();
  for (int i = 0; i < 2000; ++i) sim->step();
  const double t = sim->resources().get<Clock>().time;
  CHECK((bodies[0].velocity - v0).norm() < 1e-15);
  CHECK((bodies[0].com - (c0 + v0 * t)).norm() < 1e-12);
  CHECK((pos[static_cast<std::size_t>(parts[0])] - pos[static_cast<std::size_t>(parts.back())]).norm() ==
        doctest::Approx(d01).epsilon(1e-12));
}

TEST_CASE("RigidBody.torque_free_tumble_keeps_angular_momentum_over_1e4_steps") {
  auto sim = floe_test::load_text(floe_scene(kTwoFloes));
  const auto& bodies = sim->resources().get<BodyStore>().bodies;
  const auto& b = bodies[1];  // spinning about no principal axis: w precesses
  const Vec3 L0 = b.angular_momentum, w0 = b.angular_velocity;
  const double e0 = 0.5 * w0.dot(L0);
  for (int i = 0; i < 10000; ++i) sim->step();
  // Angular momentum recomputed from where the particles are: I from their positions (each
  // particle's cell included), times the body's angular velocity.
  const auto& pos = sim->store().column<Position>();
  const double mp = b.mass / static_cast<double>(b.particles.size()), l0 = 0.005;
  Mat3 inertia = Mat3::Zero();
  for (Index k : b.particles) {
    const Vec3 d = pos[static_cast<std::size_t>(k)] - b.com;
    inertia += mp * ((d.squaredNorm() + l0 * l0 / 6.0) * Mat3::Identity() - d * d.transpose());
  }
  const Vec3 L = inertia * b.angular_velocity;
  CHECK((L - L0).norm() < 1e-6 * L0.norm());
  CHECK(std::acos(w0.normalized().dot(b.angular_velocity.normalized())) > 0.1);  // it really tumbled
  CHECK(std::abs(0.5 * b.angular_velocity.dot(L) / e0 - 1.0) < 1e-3);            // energy kept too
}

// The torque-free symmetric top, against its closed form (an independent reference: the test
// above checks L against I w recomputed from the particles). A floe with a square section
// (I1 = I2 about its x and y axes, I3 about z) spinning at w = (w_perp, 0, w3) in its own frame:
// Euler's equations give w3 = const and (w1, w2) turning about the symmetry axis at
//   Omega = (I3 - I1) / I1 w3,   w1 = w_perp cos(Omega t), w2 = w_perp sin(Omega t)
// in the body frame. Here Omega = -6 rad/s: one turn in ~1 s, 1e4 steps. The integrator is
// first order (w from L at the start of the step, then an exact rotation): the phase error after
// time t is about |w| |Omega| dt t / 2 = 3e-3 rad at dt = 1e-4 s, t = 1 s; it must stay under
// 5e-3 and halve (ratio 0.4-0.6) at dt/2. A wrong gyroscopic term would not precess at Omega.
TEST_CASE("RigidBody.symmetric_top_precesses_at_the_rate_of_eulers_equations") {
  auto top_error = [](double dt) {
    auto sim = floe_test::load_text(floe_scene(R"(
[[floe]]
label = "top"
size = [0.02, 0.02, 0.04]
centre = [0.0, 0.0, 0.0]
density = 868.0
material = "polypropylene"
angular_velocity = [2.0, 0.0, 10.0]
)") + "", {fmt::format("time.dt={}", dt)});
    const auto& b = sim->resources().get<BodyStore>().bodies[0];
    const double i1 = b.inertia_body(0, 0), i2 = b.inertia_body(1, 1), i3 = b.inertia_body(2, 2);
    REQUIRE(i1 == doctest::Approx(i2).epsilon(1e-12));
    const double omega = (i3 - i1) / i1 * 10.0;
    auto& clock = sim->resources().get<Clock>();
    const int steps = static_cast<int>(std::lround(1.0 / dt));
    double worst = 0.0;
    for (int n = 1; n <= steps; ++n) {
      sim->step();
      const Vec3 w = b.orientation.toRotationMatrix().transpose() * b.angular_velocity;  // body frame
      const double t = clock.time;
      const Vec3 exact(2.0 * std::cos(omega * t), 2.0 * std::sin(omega * t), 10.0);
      worst = std::max(worst, (w - exact).norm() / 2.0);  // ~ the phase error [rad] of w_perp
    }
    return std::pair{worst, omega};
  };
  const auto [coarse, omega] = top_error(1e-4);
  const auto [fine, omega2] = top_error(5e-5);
  MESSAGE(fmt::format("Omega = {:.4f} rad/s; largest error of the body-frame w over 1 s: {:.3e} (dt = 1e-4 s), {:.3e} (5e-5 s)", omega,
                      coarse, fine));
  CHECK(omega == doctest::Approx(-6.0).epsilon(0.05));  // the closed-form rate of this box
  CHECK(coarse < 5e-3);
  CHECK(fine / coarse > 0.4);
  CHECK(fine / coarse < 0.6);
}

TEST_CASE("RigidBody.floe_falls_freely_under_gravity") {
  auto sim = floe_test::load_text(floe_scene(kTwoFloes, "[0.0, 0.0, -9.81]"));
  const auto& b = sim->resources().get<BodyStore>().bodies[0];
  const Vec3 c0 = b.com, v0 = b.velocity;
  for (int i = 0; i < 1000; ++i) sim->step();
  const double t = sim->resources().get<Clock>().time;
  // Semi-implicit Euler: exact velocity, position off by g t dt / 2.
  CHECK(b.velocity.z() == doctest::Approx(v0.z() - 9.81 * t).epsilon(1e-12));
  CHECK(b.com.z() == doctest::Approx(c0.z() + v0.z() * t - 0.5 * 9.81 * t * t - 0.5 * 9.81 * t * 1e-4).epsilon(1e-9));
}

// A method developer's force on the floes is one system and one registered body load: here a
// constant push of 0.2 N along x, registered as load "push" (bodies.csv columns fpx, fpy, fpz).
// dem/rigid_integrate sums every registered load, so the floe accelerates at F / m (exactly, in
// the semi-implicit Euler velocity), and the load's columns are written with the others.
namespace {
class ConstantPush final : public engine::SystemBase<ConstantPush> {
 public:
  static constexpr std::string_view kName = "test/constant_push";
  static constexpr engine::Phase kPhase = engine::Phase::Rigid;
  explicit ConstantPush(engine::SystemArgs&) {}
  void declare(engine::AccessList& a) const override { a.write<BodyStore>(); }
  void run(engine::StepContext& ctx) override {
    auto& store = ctx.resource_mut<BodyStore>();
    const std::size_t push = store.channel("push");
    for (auto& b : store.bodies)
      if (b.motion == BodyMotion::Free) b.loads[push].force = Vec3(0.2, 0.0, 0.0);
  }
};
}  // namespace

TEST_CASE("RigidBody.a_registered_body_load_from_a_new_system_moves_the_floe_and_is_written") {
  engine::SystemRegistry registry;
  systems::register_builtin(registry);
  registry.add<ConstantPush>("constant push on every free body (test)");
  registry.add_body_load("push", "fp", "a constant push (test)");
  std::string scene = floe_scene(kTwoFloes);
  scene.replace(scene.find(R"(systems = ["mps/time_step", "dem/rigid_integrate"])"), 50,
                R"(systems = ["mps/time_step", "test/constant_push", "dem/rigid_integrate"])");
  auto sim = engine::Simulation::from_string(scene, "push.toml", {"end_time=0.01"}, registry, {});
  const auto& b = sim->resources().get<BodyStore>().bodies[0];
  const Vec3 v0 = b.velocity;
  engine::RunOptions opt;
  opt.out_dir = floe_test::fresh_dir("push_run");
  sim->run(opt);
  const double t = sim->resources().get<Clock>().time;
  CHECK(t == doctest::Approx(0.01).epsilon(1e-12));
  CHECK(b.velocity.x() == doctest::Approx(v0.x() + 0.2 / b.mass * t).epsilon(1e-12));
  CHECK(b.velocity.y() == doctest::Approx(v0.y()).epsilon(1e-12));
  const std::string csv = floe_test::read_file(opt.out_dir + "/bodies.csv");
  CHECK(csv.substr(0, csv.find('\n')) ==
        "t,body,label,x,y,z,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,fhx,fhy,fhz,fcx,fcy,fcz,fpx,fpy,fpz");
  CHECK(csv.find(",0.2,0,0\n") != std::string::npos);  // the push, as written
}
