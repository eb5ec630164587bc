#include "efish/validation/hydro_checks.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <memory>
#include <random>
#include <sstream>

#include "efish/control/cpg.h"
#include "efish/dynamics/algorithms.h"
#include "efish/dynamics/integrator.h"
#include "efish/hydro/fluid.h"
#include "efish/model/amphibot.h"

namespace efish::validation {

using dynamics::Vec6;

namespace {

// The paper's gait (control/cpg.h): amplitude [deg], frequency [Hz], wave number.
constexpr double kA = control::kPaperAmplitudeDeg, kNu = control::kPaperFrequencyHz,
                 kK = control::kPaperWaveNumber;

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

dynamics::ForceModel FluidForces(const hydro::Fluid& fluid) {
  return [&fluid](double, const dynamics::State&, const dynamics::Data& data, Eigen::VectorXd&,
                  dynamics::Wrenches& external) { fluid.AddWrenches(data, external); };
}

// The test body of the travelling-wave checks: N equal box links of a 0.4 m x 20 mm x 40 mm
// body in a chain from the head (link 0) to the tail, each with four fluid slices, the reactive
// forces only (no drag).
constexpr double kWaveBodyLength = 0.4, kWaveBodyWidth = 0.02, kWaveBodyHeight = 0.04;
struct WaveBody {
  dynamics::Model model;
  std::unique_ptr<hydro::Fluid> fluid;
};
WaveBody MakeWaveBody(int N) {
  const double L = kWaveBodyLength, ell = L / N, width = kWaveBodyWidth, height = kWaveBodyHeight,
               rho = 1000.0;
  WaveBody out;
  dynamics::Model& model = out.model;
  hydro::Geometry geo;
  for (int i = 0; i < N; ++i) {
    dynamics::Body b;
    b.name = "link" + std::to_string(i);
    b.parent = i - 1;
    if (i > 0) b.tree = dynamics::Transform{Mat3::Identity(), Vec3(-ell, 0, 0)};
    const double m = rho * ell * width * height;
    b.inertia = dynamics::SpatialInertia(m, Vec3(-ell / 2, 0, 0),
                                         dynamics::BoxInertia(m, Vec3(ell, width, height)));
    model.bodies.push_back(b);
    hydro::LinkSlices ls{i, {}};
    for (int k = 0; k < 4; ++k) {
      ls.slices.push_back(
          {-(k + 0.5) * ell / 4, ell / 4, width / 2, height / 2, 2 * (width + height)});
    }
    geo.links.push_back(ls);
  }
  geo.tail_body = N - 1;
  geo.tail_x = -ell;
  geo.tail_half_height = height / 2;
  geo.frontal_area = width * height;
  hydro::Options opt;
  opt.resistive = false;
  out.fluid = std::make_unique<hydro::Fluid>(geo, opt);
  out.fluid->FoldAddedMass(model);
  return out;
}

// The joint trajectory of the wave h(x, t) = H e(x) sin(k x - w t) on `links` links of length
// `ell` (x from the head; the head link held straight): link angles theta = -dh/dx at each link's
// middle, q_i = theta_i - theta_{i-1}. `envelope(x, e, de)` gives e and its slope.
using Envelope = std::function<void(double x, double& e, double& de)>;
dynamics::JointTrajectory TravellingWave(int links, double ell, double H, double w, double kw,
                                         Envelope envelope) {
  const auto theta = [=](int i, double t, double& th, double& thd, double& thdd) {
    const double x = (i + 0.5) * ell;
    double e, de;
    envelope(x, e, de);
    const double ph = kw * x - w * t;
    th = -H * (de * std::sin(ph) + e * kw * std::cos(ph));
    thd = H * w * (de * std::cos(ph) - e * kw * std::sin(ph));
    thdd = -w * w * th;
  };
  return {[=](double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
    double p = 0, pd = 0, pdd = 0;
    for (int i = 1; i < links; ++i) {
      double th, thd, thdd;
      theta(i, t, th, thd, thdd);
      q(i - 1) = th - p;
      qd(i - 1) = thd - pd;
      qdd(i - 1) = thdd - pdd;
      p = th;
      pd = thd;
      pdd = thdd;
    }
  }};
}

// Towed at U with the prescribed wave h(x, t) = H (x / L)^2 sin(k x - w t) (x from the head, one
// wave, 1 Hz; the head link held straight), against the closed forms of Lighthill's
// elongated-body theory for that h (docs/hydro.md "Towed against the closed forms"): the mean
// thrust m/4 [H^2 (w^2 - U^2 k^2) - U^2 H'^2] and the mean power m U w (w - U k) H^2 / 2, with
// H = H(L), H' = 2 H / L at the tail and m the added mass per length there. Nothing of the
// model's own tail motion enters the reference.
ClosedFormPoint TowedClosedForm(int N, double Hrel, double slip) {
  const double L = kWaveBodyLength, ell = L / N, height = kWaveBodyHeight;
  WaveBody body = MakeWaveBody(N);
  const dynamics::Model& model = body.model;
  const hydro::Fluid& fluid = *body.fluid;
  const double nu = 1.0, w = 2 * kPi * nu, kw = 2 * kPi / L, H = Hrel * L;
  const double U = slip * w / kw;
  const dynamics::JointTrajectory traj =
      TravellingWave(N, ell, H, w, kw, [L](double x, double& e, double& de) {
        e = (x / L) * (x / L);
        de = 2 * x / (L * L);
      });
  dynamics::Data data(model);
  dynamics::State s = dynamics::State::Zero(model);
  Vec6 v0 = Vec6::Zero();
  v0(3) = U;
  const int samples = 400;
  double T = 0, P = 0;
  for (int j = 0; j < samples; ++j) {
    const double t = j / (nu * samples);
    const Eigen::VectorXd F = dynamics::TowForces(model, FluidForces(fluid), traj, t, v0, s, data);
    T += -F(3) / samples;
    P += F.tail(N - 1).dot(s.qd) / samples;
  }
  const double m = fluid.LateralAddedMass(height / 2), dH = 2 * H / L;
  ClosedFormPoint c;
  c.links = N;
  c.amplitude_m = H;
  c.slip = slip;
  c.thrust_N = T;
  c.power_W = P;
  c.closed_thrust_N = 0.25 * m * (H * H * (w * w - U * U * kw * kw) - U * U * dH * dH);
  c.closed_power_W = 0.5 * m * U * w * (w - U * kw) * H * H;
  c.thrust_error = std::abs(T - c.closed_thrust_N) / std::abs(c.closed_thrust_N);
  c.power_error = std::abs(P - c.closed_power_W) / std::abs(c.closed_power_W);
  return c;
}

// q_i(t) = alpha + A sin(2 pi nu t - 2 pi k i / N), i = 0..N-1.
dynamics::JointTrajectory Gait(int n, double nu, double A, double k, double alpha) {
  return {[=](double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
    const double w = 2 * kPi * nu;
    for (int i = 0; i < n; ++i) {
      const double ph = w * t - 2 * kPi * k * i / n;
      q(i) = alpha + A * std::sin(ph);
      qd(i) = A * w * std::cos(ph);
      qdd(i) = -A * w * w * std::sin(ph);
    }
  }};
}

struct Trace {
  std::vector<double> t, x, y, theta, tail_x, tail_y;
};

Trace SwimTrace(double nu, double A_deg, double k, double alpha_deg, double duration, double dt,
                const hydro::Options& opt = {}) {
  const model::RobotGeometry g;
  dynamics::Model model = model::AmphiBotChain(g, opt.density);
  const hydro::Fluid fluid(model::AmphiBotHydro(g), opt);
  fluid.FoldAddedMass(model);
  const auto gait = Gait(model.joints(), nu, DegToRad(A_deg), k, DegToRad(alpha_deg));
  dynamics::PrescribedIntegrator integ(model, FluidForces(fluid), gait);
  dynamics::State s = dynamics::State::Zero(model);
  integ.SyncJoints(0.0, s);
  dynamics::Data data(model);
  Trace tr;
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int n = 0; n <= steps; ++n) {
    if (n > 0) integ.Step((n - 1) * dt, dt, s);
    const Mat3 R = s.R();
    tr.t.push_back(n * dt);
    tr.x.push_back(s.position.x());
    tr.y.push_back(s.position.y());
    tr.theta.push_back(std::atan2(R(1, 0), R(0, 0)));
    dynamics::Kinematics(model, s, data);
    Mat3 Rt;
    Vec3 pt;
    dynamics::BodyPose(s, data, 2, Rt, pt);
    const Vec3 tail = pt + Rt * Vec3(g.joint2_m - g.length_m, 0, 0);
    tr.tail_x.push_back(tail.x());
    tr.tail_y.push_back(tail.y());
  }
  return tr;
}

// The AmphiBot with reactive forces only (added mass, optionally no tail term, no drag).
struct ReactiveBody {
  dynamics::Model model;
  hydro::Fluid fluid;
  explicit ReactiveBody(const model::RobotGeometry& g)
      : model(model::AmphiBotChain(g, 1000.0)), fluid(model::AmphiBotHydro(g), ReactiveOnly()) {
    fluid.FoldAddedMass(model);
  }
  static hydro::Options ReactiveOnly() {
    hydro::Options opt;
    opt.tail_term = false;
    opt.resistive = false;
    return opt;
  }
};

}  // namespace

SwimPoint Swim(double nu, double A_deg, double k, double duration) {
  const double dt = 1e-3;
  const Trace tr = SwimTrace(nu, A_deg, k, 0.0, duration, dt);
  const model::RobotGeometry g;
  const int per = static_cast<int>(std::lround(1.0 / (nu * dt)));
  const int n = static_cast<int>(tr.t.size()) - 1;
  auto disp = [&](int a, int b) { return std::hypot(tr.x[b] - tr.x[a], tr.y[b] - tr.y[a]); };
  SwimPoint p;
  p.frequency_hz = nu;
  p.amplitude_deg = A_deg;
  p.wave_number = k;
  p.speed_m_s = disp(n - per, n) * nu;
  const double previous = disp(n - 2 * per, n - per) * nu;
  p.periodic_change = std::abs(p.speed_m_s - previous) / p.speed_m_s;
  p.speed_bl_s = p.speed_m_s / g.length_m;
  p.wave_speed_m_s = nu * g.length_m / k;
  p.slip = p.speed_m_s / p.wave_speed_m_s;
  // Tail excursion across the mean path over the last period (peak to peak).
  const double dx = tr.x[n] - tr.x[n - per], dy = tr.y[n] - tr.y[n - per];
  const double len = std::hypot(dx, dy);
  const Vec2 normal(-dy / len, dx / len);
  double lo = 1e9, hi = -1e9;
  for (int i = n - per; i <= n; ++i) {
    // Tail position across the head's mean path.
    const double across =
        normal.dot(Vec2(tr.tail_x[i] - tr.x[n - per], tr.tail_y[i] - tr.y[n - per]));
    lo = std::min(lo, across);
    hi = std::max(hi, across);
  }
  p.strouhal = nu * (hi - lo) / p.speed_m_s;
  // Straightness: change of the cycle-averaged heading over the last 5 periods, per period.
  auto mean_heading = [&](int a) {
    return std::atan2(tr.y[a + per] - tr.y[a], tr.x[a + per] - tr.x[a]);
  };
  p.heading_drift_deg = RadToDeg(std::abs(std::remainder(
                            mean_heading(n - per) - mean_heading(n - 6 * per), 2 * kPi))) /
                        5.0;
  return p;
}

namespace {
// The strip theory's lateral added mass of the straight AmphiBot, int m_n x^power dx from the nose
// (x = 0) to the tail: the modules' section coefficient over [0, fin start], the fin's behind it
// (each C_A rho pi b^2, b half the height; C_A = 1 with section_added_mass off).
double StripIntegral(const hydro::Fluid& fluid, const model::RobotGeometry& g, int power) {
  const hydro::Geometry& h = fluid.geometry();
  const double b = 0.5 * g.height_m, s0 = g.fin_start_m, L = g.length_m;
  const double module =
      fluid.LateralAddedMass(b, h.links.front().slices.front().lateral_coefficient);
  const double fin = fluid.LateralAddedMass(b, h.tail_coefficient);
  const auto x = [power](double a) { return std::pow(a, power + 1) / (power + 1); };
  return module * x(s0) + fin * (x(L) - x(s0));
}
}  // namespace

PrescribedAccelerationErrors PrescribedAcceleration(int slices_per_module) {
  // The straight AmphiBot held rigid (no joint acceleration), from rest, reactive fluid: the
  // head wrench the chain needs (folded added mass, inverse dynamics) against the textbook: the
  // boxes' mass and yaw inertia about the nose plus the strip theory's added mass C_A rho pi b^2
  // per length (b: half the height) over the whole length, and none along the body.
  const model::RobotGeometry g;
  dynamics::Model model = model::AmphiBotChain(g, 1000.0);
  const hydro::Fluid fluid(model::AmphiBotHydro(g, slices_per_module),
                           ReactiveBody::ReactiveOnly());
  fluid.FoldAddedMass(model);
  dynamics::Data data(model);
  const dynamics::State s = dynamics::State::Zero(model);
  const double rho = 1000.0, L = g.length_m, H = g.height_m;
  const double mL = StripIntegral(fluid, g, 0), mL3 = StripIntegral(fluid, g, 2);
  const double m_box = rho * g.fin_start_m * g.width_m * H;
  const double m_fin = rho * (L - g.fin_start_m) * g.fin_thickness_m * H;
  const double s0 = g.fin_start_m, t = g.fin_thickness_m;
  const double izz = m_box * (s0 * s0 / 3 + g.width_m * g.width_m / 12) +
                     m_fin * ((L * L * L - s0 * s0 * s0) / (3 * (L - s0)) + t * t / 12);
  auto head_wrench = [&](int axis) {
    Vec6 a0 = Vec6::Zero();
    a0(axis) = 1.0;  // 1 rad/s^2 or 1 m/s^2
    return dynamics::GeneralizedForces(model, s, a0, Eigen::VectorXd::Zero(model.joints()), {},
                                       data)
        .head<6>()
        .eval();
  };
  PrescribedAccelerationErrors e;
  e.lateral = std::abs(head_wrench(4)(4) - (m_box + m_fin + mL)) / mL;
  e.axial = std::abs(head_wrench(3)(3) - (m_box + m_fin)) / mL;
  e.yaw = std::abs(head_wrench(2)(2) - (izz + mL3)) / mL3;
  return e;
}

TowedRigidErrors TowedRigid(double U) {
  const model::RobotGeometry g;
  dynamics::Model model = model::AmphiBotChain(g, 1000.0);
  const hydro::Options o;  // every term, the default coefficients
  const hydro::Fluid fluid(model::AmphiBotHydro(g), o);
  fluid.FoldAddedMass(model);
  const int joints = model.joints();
  const dynamics::JointTrajectory still{
      [joints](double, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
        q = qd = qdd = Eigen::VectorXd::Zero(joints);
      }};
  dynamics::Data data(model);
  dynamics::State s = dynamics::State::Zero(model);
  auto tow = [&](int axis) {
    Vec6 v0 = Vec6::Zero();
    v0(axis) = U;  // head coordinates: 3 forward, 4 to the left
    return dynamics::TowForces(model, FluidForces(fluid), still, 0.0, v0, s, data).head<6>().eval();
  };
  // By hand: the modules (rounded boxes w x h, taken with the sharp box's perimeter 2 (w + h),
  // as the model's sections) from the nose to the fin, the fin (thickness t) to the tail.
  const double rho = o.density, L = g.length_m, s0 = g.fin_start_m, h = g.height_m;
  const double wetted = 2 * (g.width_m + h) * s0 + 2 * (g.fin_thickness_m + h) * (L - s0);
  const double axial = 0.5 * rho * U * U * (o.skin_friction * wetted + o.nose_drag * g.width_m * h);
  const double q = 0.5 * rho * o.cross_flow * h * U * U;  // sideways drag per metre of length
  const double tail = 0.5 * fluid.TailAddedMass() * U * U;
  const Vec6 fa = tow(3), fl = tow(4);
  TowedRigidErrors e;
  e.axial = std::abs(fa(3) - axial) / axial;
  e.lateral = std::abs(fl(4) - q * L) / (q * L);
  // Sideways the load q over s = 0..L behind the nose turns the body about it by q L^2 / 2;
  // the tail term acts along the axis through the nose: no moment, and the tow holds it with
  // F_x = -1/2 m_n U^2 (the fluid pushes the body forward).
  e.moment = std::abs(std::abs(fl(2)) - 0.5 * q * L * L) / (0.5 * q * L * L);
  e.tail = std::abs(fl(3) + tail) / tail;
  return e;
}

HydroReport CheckHydro(const HydroOptions& options) {
  HydroReport r;
  const model::RobotGeometry g;
  // 1. Reactive only, no tail term, no torques: body + added-mass kinetic energy is conserved.
  {
    ReactiveBody body(g);
    const dynamics::Model& model = body.model;
    const hydro::Fluid& fluid = body.fluid;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    dynamics::State s = dynamics::State::Zero(model);
    s.v0 << 0, 0, u(rng), 0.2 * u(rng), 0.2 * u(rng), 0;
    s.q << 0.3 * u(rng), 0.3 * u(rng);
    s.qd << u(rng), u(rng);
    dynamics::Data data(model);
    const double e0 = dynamics::KineticEnergy(model, s, data);
    dynamics::Integrator integ(model, FluidForces(fluid), dynamics::Scheme::kRK4);
    for (int n = 0; n < 10000; ++n) integ.Step(n * 1e-3, 1e-3, s);
    r.energy_drift = std::abs(dynamics::KineticEnergy(model, s, data) - e0) / e0;
  }
  // 1b. Power balance with the whole fluid model over 10 s of PD-driven swimming: the joints'
  // work equals the change of the body + added-mass kinetic energy plus the work of the explicit
  // fluid wrenches (tail term and drag, negative: dissipated); the Kirchhoff forces of the added
  // mass do no net work. Powers integrated by the trapezoid rule at the steps; the joints start
  // on the gait (no start-up transient). At dt = 2 ms this PD loop is unstable under RK4 (the
  // fast joint mode), so the balance is taken at 1, 0.5 and 0.25 ms.
  for (double dt : {1e-3, 5e-4, 2.5e-4}) {
    dynamics::Model model = model::AmphiBotChain(g, 1000.0);
    const hydro::Fluid fluid(model::AmphiBotHydro(g), hydro::Options{});
    fluid.FoldAddedMass(model);
    const int n = model.joints();
    const double kp = 20.0, kd = 0.5;
    const dynamics::JointTrajectory gait = Gait(n, kNu, DegToRad(kA), kK, 0.0);
    Eigen::VectorXd q_d(n), qd_d(n), qdd_d(n);
    auto torques = [&](double t, const dynamics::State& st, Eigen::VectorXd& tau) {
      gait.at(t, q_d, qd_d, qdd_d);
      tau = kp * (q_d - st.q) + kd * (qd_d - st.qd);
    };
    dynamics::Integrator integ(
        model,
        [&](double t, const dynamics::State& st, const dynamics::Data& data, Eigen::VectorXd& tau,
            dynamics::Wrenches& external) {
          torques(t, st, tau);
          fluid.AddWrenches(data, external);
        },
        dynamics::Scheme::kRK4);
    dynamics::State s = dynamics::State::Zero(model);
    gait.at(0.0, s.q, s.qd, qdd_d);  // on the gait at t = 0 (no start-up transient)
    dynamics::Data data(model);
    Eigen::VectorXd tau(n);
    double joint_work = 0, fluid_work = 0, joint_abs = 0, p_joint = 0, p_fluid = 0;
    auto powers = [&](double t) {
      torques(t, s, tau);
      dynamics::Kinematics(model, s, data);
      p_joint = tau.dot(s.qd);
      p_fluid = fluid.Power(data);
    };
    const double e0 = dynamics::KineticEnergy(model, s, data);
    const int steps = static_cast<int>(std::lround(10.0 / dt));
    powers(0.0);
    for (int k = 0; k < steps; ++k) {
      const double pj = p_joint, pf = p_fluid;
      integ.Step(k * dt, dt, s);
      powers((k + 1) * dt);
      joint_work += 0.5 * dt * (pj + p_joint);
      fluid_work += 0.5 * dt * (pf + p_fluid);
      joint_abs += 0.5 * dt * (std::abs(pj) + std::abs(p_joint));
    }
    const double de = dynamics::KineticEnergy(model, s, data) - e0;
    r.power_balance.push_back(
        {dt, joint_work, fluid_work, de, std::abs(joint_work + fluid_work - de) / joint_abs});
  }
  // 2. Steady translation at incidence (rigid, straight), reactive only: d'Alembert and Munk.
  {
    ReactiveBody body(g);
    const dynamics::Model& model = body.model;
    const hydro::Fluid& fluid = body.fluid;
    dynamics::Data data(model);
    const double U = 0.2, alpha = DegToRad(20.0);
    dynamics::State s = dynamics::State::Zero(model);
    s.v0 << 0, 0, 0, U * std::cos(alpha), U * std::sin(alpha), 0;
    // All links move together (q = qd = 0): the wrench needed to keep the motion steady is the
    // negative of the fluid's reactive wrench.
    const Eigen::VectorXd need =
        dynamics::GeneralizedForces(model, s, Vec6::Zero(), Eigen::VectorXd::Zero(2), {}, data);
    const double m22 = StripIntegral(fluid, g, 0);  // m_11 = 0: no added mass along the body
    const double munk = -m22 * U * U * std::sin(alpha) * std::cos(alpha);
    r.dalembert_force = need.segment<3>(3).norm() / (m22 * U * U);
    r.munk_error = std::abs(-need(2) - munk) / std::abs(munk);
  }
  // 2b. Prescribed acceleration from rest against the textbook added mass.
  {
    const PrescribedAccelerationErrors e = PrescribedAcceleration();
    r.added_lateral_error = e.lateral;
    r.added_axial_error = e.axial;
    r.added_yaw_error = e.yaw;
    const TowedRigidErrors t = TowedRigid();
    r.towed_axial_error = t.axial;
    r.towed_lateral_error = t.lateral;
    r.towed_moment_error = t.moment;
    r.towed_tail_error = t.tail;
  }
  // 3. Tethered small-amplitude travelling wave on a 20-link body: Lighthill's thrust.
  {
    const int N = 20;
    const double L = kWaveBodyLength, ell = L / N, height = kWaveBodyHeight;
    WaveBody body = MakeWaveBody(N);
    dynamics::Model& model = body.model;
    const hydro::Fluid& fluid = *body.fluid;
    const double nu = 1.0, w = 2 * kPi * nu, kw = 2 * kPi / L;
    for (double Hrel : {0.1, 0.05, 0.025, 0.0125}) {
      const double H = Hrel * L;
      // h(x, t) = H e(x) sin(k x - w t), e = ((x - ell) / (L - ell))^2 behind the head link;
      // link angles theta = -dh/dx at the link's middle, q_i = theta_i - theta_{i-1}.
      dynamics::JointTrajectory traj =
          TravellingWave(N, ell, H, w, kw, [ell, L](double x, double& e, double& de) {
            e = std::pow((x - ell) / (L - ell), 2);
            de = 2 * (x - ell) / std::pow(L - ell, 2);
          });
      dynamics::Data data(model);
      dynamics::State s = dynamics::State::Zero(model);
      const int samples = 400;
      double thrust = 0.0, ymin = 1e9, ymax = -1e9;
      for (int j = 0; j < samples; ++j) {
        const double t = j / (nu * samples);
        thrust += -dynamics::TetherWrench(model, FluidForces(fluid), traj, t, s, data)(3) / samples;
        Mat3 R;
        Vec3 p;
        dynamics::BodyPose(s, data, N - 1, R, p);
        const double y = (p + R * Vec3(-ell, 0, 0)).y();
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
      const double Htail = 0.5 * (ymax - ymin);
      const double lighthill = 0.25 * fluid.LateralAddedMass(height / 2) * w * w * Htail * Htail;
      r.lighthill.push_back({Htail, thrust, lighthill, std::abs(thrust - lighthill) / lighthill});
      // Towed at U = slip x c (c = w / k): the model's thrust and joint power against
      // Lighthill's formulas on the tail's own motion (velocity by central differences).
      if (Hrel > 0.05) continue;
      const double c = w / kw, mt = fluid.LateralAddedMass(height / 2);
      for (double slip : {0.3, 0.6, 0.9}) {
        const double U = slip * c;
        Vec6 v0 = Vec6::Zero();
        v0(3) = U;
        double T = 0, P = 0, TL = 0, PL = 0, hmin = 1e9, hmax = -1e9;
        Eigen::VectorXd qdd(N - 1);
        auto tail = [&](double t, Vec3& p, Vec3& normal) {
          traj.at(t, s.q, s.qd, qdd);  // the kinematics at t
          dynamics::Kinematics(model, s, data);
          Mat3 R;
          dynamics::BodyPose(s, data, N - 1, R, p);
          p += R * Vec3(-ell, 0, 0) + Vec3(U * t, 0, 0);  // the head moves at U along x
          normal = R.col(1);
        };
        for (int j = 0; j < samples; ++j) {
          const double t = j / (nu * samples), dt = 1e-6;
          Vec3 pa, pb, p, n;
          tail(t - dt, pa, n);
          tail(t + dt, pb, n);
          tail(t, p, n);
          const Vec3 v = (pb - pa) / (2 * dt);
          const double wn = v.dot(n), ht = v.y();
          TL += mt * (wn * ht - 0.5 * wn * wn) / samples;
          PL += mt * U * wn * ht / samples;
          hmin = std::min(hmin, p.y());
          hmax = std::max(hmax, p.y());
          const Eigen::VectorXd F =
              dynamics::TowForces(model, FluidForces(fluid), traj, t, v0, s, data);
          T += -F(3) / samples;
          P += F.tail(N - 1).dot(s.qd) / samples;
        }
        r.towed.push_back({slip, 0.5 * (hmax - hmin), T, TL, P, PL, T * U / P, TL * U / PL,
                           0.5 * (1 + slip), std::abs(T - TL) / std::abs(TL),
                           std::abs(P - PL) / std::abs(PL)});
      }
    }
  }
  // 3b. Towed, against the closed forms of the prescribed wave: the body and the amplitude
  // refined together.
  for (double slip : {0.3, 0.6})
    for (int level = 0; level < 5; ++level)
      r.closed_form.push_back(TowedClosedForm(20 << level, 0.04 / (1 << level), slip));
  // 4. Mirror symmetry: (alpha, A) and (-alpha, -A) give mirror-image trajectories.
  {
    const Trace a = SwimTrace(kNu, kA, kK, 10.0, 10.0, 1e-3);
    const Trace b = SwimTrace(kNu, -kA, kK, -10.0, 10.0, 1e-3);
    for (std::size_t i = 0; i < a.t.size(); ++i) {
      r.mirror_error = std::max({r.mirror_error, std::abs(a.x[i] - b.x[i]),
                                 std::abs(a.y[i] + b.y[i]), std::abs(a.theta[i] + b.theta[i])});
    }
  }
  // 5. Free swimming with the paper's gait, and the speed curves.
  r.paper_gait = Swim(kNu, kA, kK, 30.0);
  if (options.sweeps) {
    for (double nu : {0.4, 0.6, 0.8, 1.0, 1.2, 1.5, 2.0})
      r.speed_vs_frequency.push_back(Swim(nu, kA, kK, 30.0));
    for (double A : {10.0, 15.0, 20.0, 25.0, 30.0, 40.0})
      r.speed_vs_amplitude.push_back(Swim(kNu, A, kK, 30.0));
  }
  return r;
}

namespace {
nlohmann::json SwimJson(const SwimPoint& p) {
  return {{"frequency_hz", p.frequency_hz},
          {"amplitude_deg", p.amplitude_deg},
          {"wave_number", p.wave_number},
          {"speed_m_s", p.speed_m_s},
          {"speed_bl_s", p.speed_bl_s},
          {"wave_speed_m_s", p.wave_speed_m_s},
          {"slip", p.slip},
          {"strouhal", p.strouhal},
          {"periodic_change", p.periodic_change},
          {"heading_drift_deg_per_period", p.heading_drift_deg}};
}
}  // namespace

std::vector<Verdict> Verdicts(const HydroReport& r) {
  std::vector<Verdict> v = {
      Below("reactive-only energy drift 10 s", r.energy_drift, 1e-8),
      Below("d'Alembert: net force in steady translation", r.dalembert_force, 1e-12),
      Below("Munk moment, relative", r.munk_error, 1e-8),
      Below("mirrored gait mismatch", r.mirror_error, 1e-9),
      // Constructive for the coefficients: C_A rho pi b^2 takes the model's own section
      // coefficients (verified apart: docs/hydro.md "Section added mass") and the axial added
      // mass is a modelling choice (none). The rows check the added mass's assembly through the
      // chain, not its value.
      Below("prescribed lateral acceleration: force vs the model's C_A rho pi b^2 (constructive: "
            "the assembly, not the coefficient)",
            r.added_lateral_error, 1e-9),
      Below("prescribed axial acceleration: no added mass (constructive: the model's choice)",
            r.added_axial_error, 1e-9),
      Below("prescribed yaw acceleration: moment vs textbook", r.added_yaw_error, 1e-3),
      Below("towed rigid at 0.2 m/s forward: force vs the drag integrated by hand",
            r.towed_axial_error, 1e-9),
      Below("towed rigid at 0.2 m/s sideways: force vs the drag integrated by hand",
            r.towed_lateral_error, 1e-9),
      Below("towed rigid sideways: moment about the nose vs q L^2 / 2", r.towed_moment_error, 1e-9),
      Below("towed rigid sideways: axial force vs Lighthill's tail term 1/2 m_n U^2",
            r.towed_tail_error, 1e-9)};
  // The power balance closes at the integration's accuracy. Not the trapezoid's second order:
  // the 10 s window holds whole gait periods, over which the trapezoid integrates a periodic
  // power to spectral accuracy, so the residual is RK4's, measured falling at order 5.1 then 5.8
  // (1.6e-4, 4.8e-6, 8.7e-8 at 1, 0.5, 0.25 ms): faster than RK4's fourth, pre-asymptotic. The
  // bounds ask a factor 10 per halving and 1e-6 at the finest.
  v.push_back(Above("power balance: runs", static_cast<double>(r.power_balance.size()), 1.0));
  if (r.power_balance.size() == 3) {
    v.push_back(Below("power balance residual at dt = 1 ms", r.power_balance[0].residual, 1e-3));
    v.push_back(Below("power balance residual at dt = 0.5 ms", r.power_balance[1].residual,
                      0.1 * r.power_balance[0].residual));
    v.push_back(Below("power balance residual at dt = 0.25 ms", r.power_balance[2].residual, 1e-6));
  }
  const auto& l = r.lighthill;
  v.push_back(Above("Lighthill: tethered amplitudes", static_cast<double>(l.size()), 2.0));
  for (std::size_t i = 0; i < l.size(); ++i) {
    const std::string at = "Lighthill at H = " + std::to_string(l[i].amplitude_m) + " m: ";
    v.push_back(Above(at + "thrust [N]", l[i].thrust_N, 0.0));
    if (i > 0) {  // the error falls with the amplitude
      v.push_back(Below(at + "relative error", l[i].relative_error, l[i - 1].relative_error));
      v.back().bound = "< the larger amplitude's " + v.back().bound.substr(2);
    }
  }
  if (!l.empty())
    v.push_back(Below("Lighthill: smallest amplitude's error", l.back().relative_error, 0.05));
  // Towed at U > 0: per U / c, thrust and power errors falling with the amplitude, under 1 % at
  // the smallest.
  for (double slip : {0.3, 0.6, 0.9}) {
    const TowedPoint* previous = nullptr;
    int points = 0;
    for (const TowedPoint& t : r.towed) {
      if (t.slip != slip) continue;
      ++points;
      const std::string at =
          "towed U/c = " + Number(slip) + ", H = " + Number(t.amplitude_m) + " m: ";
      if (previous) {
        v.push_back(Below(at + "thrust error", t.thrust_error, previous->thrust_error));
        v.push_back(Below(at + "power error", t.power_error, previous->power_error));
      }
      previous = &t;
    }
    v.push_back(Above("towed U/c = " + Number(slip) + ": amplitudes", points, 2.0));
    if (previous) {
      v.push_back(Below("towed U/c = " + Number(slip) + ": smallest amplitude's thrust error",
                        previous->thrust_error, 0.01));
      v.push_back(Below("towed U/c = " + Number(slip) + ": smallest amplitude's power error",
                        previous->power_error, 0.01));
    }
  }
  // Towed against the closed forms of the prescribed wave: the errors fall at the order of the
  // body's discretisation (1: the tail link's slope is that of its middle) and are under 1 % at
  // the finest level.
  for (double slip : {0.3, 0.6}) {
    std::vector<const ClosedFormPoint*> levels;
    for (const ClosedFormPoint& c : r.closed_form)
      if (c.slip == slip) levels.push_back(&c);
    const std::string at = "towed closed form U/c = " + Number(slip) + ": ";
    v.push_back(Above(at + "levels", static_cast<double>(levels.size()), 2.0));
    if (levels.size() < 2) continue;
    const ClosedFormPoint &a = *levels[levels.size() - 2], &b = *levels.back();
    const double refine = static_cast<double>(b.links) / a.links;
    v.push_back(Above(at + "thrust error's observed order in 1/N",
                      std::log(a.thrust_error / b.thrust_error) / std::log(refine), 0.9));
    v.push_back(Above(at + "power error's observed order in 1/N",
                      std::log(a.power_error / b.power_error) / std::log(refine), 0.9));
    v.push_back(Below(at + "finest thrust error", b.thrust_error, 0.01));
    v.push_back(Below(at + "finest power error", b.power_error, 0.01));
  }
  const SwimPoint& p = r.paper_gait;
  v.push_back(Above("paper gait: speed [m/s]", p.speed_m_s, 0.05));
  v.push_back(Below("paper gait: speed [m/s]", p.speed_m_s, 0.25));
  v.push_back(Below("paper gait: slip U / c", p.slip, 1.0));
  v.push_back(Below("paper gait: periodic change", p.periodic_change, 1e-3));
  v.push_back(Below("paper gait: heading drift [deg / period]", p.heading_drift_deg, 0.01));
  // The default C_f is the laminar plate's at the Reynolds number of the speed it gives (a fixed
  // point, docs/hydro.md): another gait, body or C_f default moves the speed off it.
  const double laminar = hydro::LaminarSkinFriction(p.speed_m_s, model::RobotGeometry{}.length_m);
  v.push_back(Below("paper gait: |default C_f / Blasius' laminar plate C_f at the speed's Re - 1|",
                    std::abs(hydro::Options{}.skin_friction / laminar - 1.0), 0.01));
  return v;
}

nlohmann::json ToJson(const HydroReport& r) {
  nlohmann::json j;
  const nlohmann::json verdicts = VerdictsJson(Verdicts(r));
  j["verdicts"] = verdicts["verdicts"];
  j["pass"] = verdicts["pass"];
  j["energy_drift_10s"] = r.energy_drift;
  j["dalembert_force_relative"] = r.dalembert_force;
  j["munk_moment_error"] = r.munk_error;
  j["lighthill"] = nlohmann::json::array();
  for (const auto& p : r.lighthill) {
    j["lighthill"].push_back({{"amplitude_m", p.amplitude_m},
                              {"thrust_N", p.thrust_N},
                              {"lighthill_N", p.lighthill_N},
                              {"relative_error", p.relative_error}});
  }
  j["towed"] = nlohmann::json::array();
  for (const auto& p : r.towed) {
    j["towed"].push_back({{"slip", p.slip},
                          {"amplitude_m", p.amplitude_m},
                          {"thrust_N", p.thrust_N},
                          {"lighthill_thrust_N", p.lighthill_thrust_N},
                          {"power_W", p.power_W},
                          {"lighthill_power_W", p.lighthill_power_W},
                          {"efficiency", p.efficiency},
                          {"lighthill_efficiency", p.lighthill_efficiency},
                          {"wave_efficiency", p.wave_efficiency},
                          {"thrust_error", p.thrust_error},
                          {"power_error", p.power_error}});
  }
  j["towed_closed_form"] = nlohmann::json::array();
  for (const auto& p : r.closed_form) {
    j["towed_closed_form"].push_back({{"links", p.links},
                                      {"amplitude_m", p.amplitude_m},
                                      {"slip", p.slip},
                                      {"thrust_N", p.thrust_N},
                                      {"closed_thrust_N", p.closed_thrust_N},
                                      {"power_W", p.power_W},
                                      {"closed_power_W", p.closed_power_W},
                                      {"thrust_error", p.thrust_error},
                                      {"power_error", p.power_error}});
  }
  j["power_balance"] = nlohmann::json::array();
  for (const auto& p : r.power_balance) {
    j["power_balance"].push_back({{"dt_s", p.dt_s},
                                  {"joint_work_J", p.joint_work_J},
                                  {"fluid_work_J", p.fluid_work_J},
                                  {"kinetic_energy_change_J", p.kinetic_energy_change_J},
                                  {"residual", p.residual}});
  }
  j["added_mass_prescribed_acceleration"] = {{"lateral_error", r.added_lateral_error},
                                             {"axial_error", r.added_axial_error},
                                             {"yaw_error", r.added_yaw_error}};
  j["towed_rigid_drag"] = {{"axial_error", r.towed_axial_error},
                           {"lateral_error", r.towed_lateral_error},
                           {"moment_error", r.towed_moment_error},
                           {"tail_error", r.towed_tail_error}};
  j["mirror_error"] = r.mirror_error;
  j["paper_gait"] = SwimJson(r.paper_gait);
  j["speed_vs_frequency"] = nlohmann::json::array();
  for (const auto& p : r.speed_vs_frequency) j["speed_vs_frequency"].push_back(SwimJson(p));
  j["speed_vs_amplitude"] = nlohmann::json::array();
  for (const auto& p : r.speed_vs_amplitude) j["speed_vs_amplitude"].push_back(SwimJson(p));
  return j;
}

std::string ToMarkdown(const HydroReport& r) {
  std::ostringstream os;
  os << std::setprecision(4);
  os << "# Hydrodynamics verification report\n\n"
     << "| check | target | measured |\n|---|---|---|\n"
     << "| reactive only, no tail term, no torques: body + added KE drift, 10 s | < 1e-8 | "
     << r.energy_drift << " |\n"
     << "| steady translation at 20 deg: net force / (m_n L U^2) | < 1e-12 | " << r.dalembert_force
     << " |\n"
     << "| same: moment vs Munk moment, relative | < 1e-8 | " << r.munk_error << " |\n"
     << "| (alpha, A) vs (-alpha, -A), 10 s: max mirror mismatch | < 1e-9 | " << r.mirror_error
     << " |\n";
  os << "| rigid body from rest, 1 m/s^2 sideways: force vs (M + int C_A rho pi b^2 dx) a, "
        "relative to the added part (constructive: the model's own section coefficients C_A; "
        "the assembly, not the "
        "coefficient) | < 1e-9 | "
     << r.added_lateral_error << " |\n"
     << "| same forward: force vs M a (constructive: no added mass along the body is the model's "
        "choice) | < 1e-9 | "
     << r.added_axial_error << " |\n"
     << "| same, 1 rad/s^2 about the nose: moment vs (I + int C_A rho pi b^2 x^2 dx) alpha | < "
        "1e-3 | "
     << r.added_yaw_error << " |\n";
  for (const auto& p : r.power_balance) {
    os << "| full fluid, PD gait, 10 s at dt = " << p.dt_s * 1e3
       << " ms: |joint work + fluid work - dKE| / int |P_joint| (joints " << p.joint_work_J
       << " J, fluid " << p.fluid_work_J << " J, dKE " << p.kinetic_energy_change_J << " J) | "
       << (p.dt_s > 0.9e-3   ? "< 1e-3"
           : p.dt_s > 0.4e-3 ? "< 0.1 x the 1 ms one"
                             : "< 1e-6")
       << " | " << p.residual << " |\n";
  }
  os << "\n"
     << "## Tethered travelling wave vs Lighthill (20-link body, L = 0.4 m, 1 Hz, one wave)\n\n"
     << "| tail amplitude H [m] | H/L | thrust [N] | 1/4 m w^2 H^2 [N] | relative error "
        "|\n|---|---|---|---|---|\n";
  for (const auto& p : r.lighthill) {
    os << "| " << p.amplitude_m << " | " << p.amplitude_m / 0.4 << " | " << p.thrust_N << " | "
       << p.lighthill_N << " | " << p.relative_error << " |\n";
  }
  os << "\n## Towed at U > 0 vs Lighthill's elongated-body formulas (same body, c = 0.4 m/s)\n\n"
     << "Lighthill's thrust m <w h_t - w^2/2> and power m U <w h_t> are evaluated on the model's "
        "own tail motion; the efficiency of a pure travelling wave is (1 + U/c) / 2.\n\n"
     << "| U/c | tail amplitude [m] | thrust [N] | Lighthill [N] | error | power [W] | "
        "Lighthill [W] | error | efficiency | Lighthill | (1 + U/c)/2, constant amplitude |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : r.towed) {
    os << "| " << p.slip << " | " << p.amplitude_m << " | " << p.thrust_N << " | "
       << p.lighthill_thrust_N << " | " << p.thrust_error << " | " << p.power_W << " | "
       << p.lighthill_power_W << " | " << p.power_error << " | " << p.efficiency << " | "
       << p.lighthill_efficiency << " | " << p.wave_efficiency << " |\n";
  }
  os << "\n## Towed against the closed forms of the prescribed wave\n\n"
     << "h(x, t) = H (x/L)^2 sin(k x - w t) on a body of N links (L = 0.4 m, 1 Hz, one wave), "
        "towed "
        "at U; the references come from h alone (Lighthill 1960; docs/hydro.md): thrust m/4 [H^2 "
        "(w^2 - U^2 k^2) - U^2 H'^2], power m U w (w - U k) H^2 / 2, H and H' = 2H/L at the tail. "
        "N and H/L are refined together; the errors fall as the discretisation and the "
        "amplitude's nonlinear terms vanish.\n\n"
     << "| U/c | N | H [m] | thrust [N] | closed form [N] | error | power [W] | closed form [W] "
        "| error |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : r.closed_form) {
    os << "| " << p.slip << " | " << p.links << " | " << p.amplitude_m << " | " << p.thrust_N
       << " | " << p.closed_thrust_N << " | " << p.thrust_error << " | " << p.power_W << " | "
       << p.closed_power_W << " | " << p.power_error << " |\n";
  }
  auto swim_table = [&](const std::vector<SwimPoint>& v) {
    os << "| nu [Hz] | A [deg] | U [m/s] | U [BL/s] | c [m/s] | U/c | St | periodic change | "
          "heading drift [deg/period] |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& p : v) {
      os << "| " << p.frequency_hz << " | " << p.amplitude_deg << " | " << p.speed_m_s << " | "
         << p.speed_bl_s << " | " << p.wave_speed_m_s << " | " << p.slip << " | " << p.strouhal
         << " | " << p.periodic_change << " | " << p.heading_drift_deg << " |\n";
    }
  };
  os << "\n## Free swimming, prescribed joints q_i = A sin(2 pi nu t - 2 pi k i / 2), from rest, "
        "30 s\n\n"
     << "Paper's gait (nu = " << kNu << " Hz, A = " << kA << " deg, k = " << kK << "):\n\n";
  swim_table({r.paper_gait});
  if (!r.speed_vs_frequency.empty()) {
    os << "\nSpeed vs frequency (A = " << kA << " deg, k = " << kK << "):\n\n";
    swim_table(r.speed_vs_frequency);
    os << "\nSpeed vs amplitude (nu = " << kNu << " Hz, k = " << kK << "):\n\n";
    swim_table(r.speed_vs_amplitude);
  }
  os << VerdictsMarkdown(Verdicts(r));
  return os.str();
}

}  // namespace efish::validation
