#include "efish/sim/simulator.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "efish/bem/step_solver.h"
#include "efish/control/cpg.h"
#include "efish/control/pd.h"
#include "efish/control/sensing.h"
#include "efish/core/error.h"
#include "efish/dynamics/integrator.h"
#include "efish/hydro/fluid.h"
#include "efish/sim/amphibot.h"
#include "efish/sim/electric_scene.h"
#include "efish/sim/free_space.h"

namespace efish {

namespace {

std::vector<std::string> Columns() {
  std::vector<std::string> c = {"t_s",    "x_m",     "y_m",     "heading_deg", "q1_deg",
                                "q2_deg", "qd1_deg", "qd2_deg", "tau1_Nm",     "tau2_Nm",
                                "A_deg",  "nu_Hz",   "k",       "alpha_deg",   "wall_distance_m"};
  for (const char* p : {"I", "Ibar", "Ic"}) {
    for (int i = 1; i <= 5; ++i) c.push_back(std::string(p) + std::to_string(i) + "_A");
  }
  c.insert(c.end(), {"c_f", "c_h", "alpha_cmd_deg"});
  return c;
}

// One persistent worker thread (so that the OpenMP team inside the electric solve is created
// once, not at every solve as a fresh std::async thread would).
class Worker {
 public:
  Worker() : thread_([this] { Loop(); }) {}
  ~Worker() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  template <class F>
  auto Submit(F f) -> std::future<decltype(f())> {
    auto task = std::make_shared<std::packaged_task<decltype(f())()>>(std::move(f));
    auto fut = task->get_future();
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_ = [task] { (*task)(); };
    }
    cv_.notify_all();
    return fut;
  }

 private:
  void Loop() {
    for (;;) {
      std::function<void()> job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [this] { return stop_ || job_; });
        if (stop_ && !job_) return;
        job = std::move(job_);
        job_ = nullptr;
      }
      job();
    }
  }
  std::mutex mu_;
  std::condition_variable cv_;
  std::function<void()> job_;
  bool stop_ = false;
  std::thread thread_;
};

control::GaitCommand CommandOf(const GaitOptions& g) {
  return {DegToRad(g.amplitude_deg), g.frequency_hz, g.wave_number, DegToRad(g.curvature_deg)};
}

}  // namespace

struct Simulator::Impl {
  Scenario sc;
  RobotGeometry geometry;
  ElectricMeshing meshing;
  dyn::Model model;
  std::unique_ptr<hydro::Fluid> fluid;
  std::unique_ptr<bem::StepSolver> electric;
  std::vector<std::vector<Vec2>> obstacles;  // scene boundaries for contact checks
  std::vector<std::string> obstacle_names;
  std::vector<Vec2> tank;  // empty = unbounded
  control::FreeSpaceTable table;
  control::PdGains pd;
  control::AvoidanceOptions avoid;

  Pose2 Nose(const dyn::State& s) const {
    const Mat3 R = s.R();
    return {Vec2(s.position.x(), s.position.y()), std::atan2(R(1, 0), R(0, 0))};
  }
};

Simulator::Simulator(const Scenario& scenario, const std::string& free_space_out)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.sc = scenario;
  m.geometry.Validate();
  m.meshing = {scenario.electric.element_size_m, scenario.electric.robot_element_size_m};
  m.model = AmphiBotChain(m.geometry, scenario.water.density_kg_m3);
  hydro::Options ho;
  ho.density = scenario.water.density_kg_m3;
  ho.skin_friction = scenario.hydro.skin_friction;
  ho.cross_flow = scenario.hydro.cross_flow;
  ho.nose_drag = scenario.hydro.nose_drag;
  ho.added_mass = scenario.hydro.added_mass;
  ho.tail_term = scenario.hydro.tail_term;
  ho.resistive = scenario.hydro.resistive;
  m.fluid = std::make_unique<hydro::Fluid>(AmphiBotHydro(m.geometry), ho);
  m.fluid->FoldAddedMass(m.model);

  bem::Mesh scene = BuildSceneMesh(scenario, m.meshing);
  for (int b = 0; b < static_cast<int>(scene.boundaries.size()); ++b) {
    if (scene.boundaries[b].outer) {
      m.tank = scene.BoundaryVertices(b);
    } else {
      m.obstacles.push_back(scene.BoundaryVertices(b));
      m.obstacle_names.push_back(scene.boundaries[b].name);
    }
  }
  const Pose2 nose{scenario.robot.start.position_m, DegToRad(scenario.robot.start.heading_deg)};
  const std::array<double, 2> q0 = {DegToRad(scenario.robot.joints_deg[0]),
                                    DegToRad(scenario.robot.joints_deg[1])};
  ValidateElectricScene(scene, BuildRobotMesh(m.geometry, nose, q0, m.meshing));
  m.electric = std::make_unique<bem::StepSolver>(std::move(scene));

  const auto& c = scenario.control;
  m.pd = {c.kp, c.kd, c.max_torque_Nm};
  m.pd.Validate();
  m.avoid.beta_f = c.beta_f;
  m.avoid.beta_h = c.beta_h;
  m.avoid.beta_alpha = c.beta_alpha;
  m.avoid.dead_zone = c.dead_zone;
  m.avoid.max_alpha_rad = DegToRad(c.max_curvature_deg);
  m.avoid.front = c.front_term == FrontTermOption::kDeviation ? control::FrontTerm::kDeviation
                  : c.front_term == FrontTermOption::kLiteral ? control::FrontTerm::kLiteral
                                                              : control::FrontTerm::kContrast;
  m.avoid.Validate();
  if (c.correction || c.mode == ControlMode::kClosedLoop) {
    if (!c.free_space_table.empty()) {
      m.table = control::FreeSpaceTable::Load(c.free_space_table);
    } else {
      FreeSpaceOptions fo;
      fo.gait = CommandOf(scenario.robot.gait);
      const double max_deg = std::max(30.0, c.max_curvature_deg);
      for (int k = -6; k <= 6; ++k) fo.alphas_deg.push_back(max_deg * k / 6.0);
      fo.samples_per_period = 20;
      fo.meshing = m.meshing;
      fo.conductivity_S_m = scenario.water.conductivity_S_m;
      fo.eta_m = scenario.electric.eta_m;
      m.table = BuildFreeSpaceTable(m.geometry, fo);
      if (!free_space_out.empty())
        m.table.Save(free_space_out, "free-space table built for this run");
    }
  }
}

Simulator::~Simulator() = default;

SimulationResult Simulator::Run(const ProgressCallback& progress) {
  Impl& m = *impl_;
  const Scenario& sc = m.sc;
  const auto wall0 = std::chrono::steady_clock::now();
  SimulationResult res;
  res.series = CsvTable(Columns());
  const double dt = sc.simulation.dt_s, T = sc.simulation.duration_s;
  const double gamma = sc.water.conductivity_S_m, eta = sc.electric.eta_m;

  control::CpgOptions co;
  co.joints = 2;
  co.a = co.b = co.c = sc.control.cpg_rate;
  co.coupling = sc.control.cpg_coupling;
  control::Cpg cpg(co, CommandOf(sc.robot.gait));
  control::GaitCommand command = cpg.command();
  std::size_t next_schedule = 0;

  dyn::State s = dyn::State::Zero(m.model);
  s.position = Vec3(sc.robot.start.position_m.x(), sc.robot.start.position_m.y(), 0.0);
  s.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(DegToRad(sc.robot.start.heading_deg), Vec3::UnitZ()));
  s.q << DegToRad(sc.robot.joints_deg[0]), DegToRad(sc.robot.joints_deg[1]);

  Eigen::VectorXd q_d(2), qdot_d(2), tau = Eigen::VectorXd::Zero(2);
  cpg.SetPoints(q_d, qdot_d);
  const dyn::ForceModel forces = [&](double, const dyn::State& st, const dyn::Data& data,
                                     Eigen::VectorXd& t, dyn::Wrenches& ext) {
    control::PdTorques(m.pd, q_d, qdot_d, st.q, st.qd, t);
    m.fluid->AddWrenches(data, ext);
  };
  dyn::Integrator integ(m.model, forces, dyn::Scheme::kRK4);

  control::PeriodMean means(static_cast<std::size_t>(sc.electric.rate_hz * 20) + 16);
  // Period mean of the body's actual curvature (minus the mean joint angle): the curvature the
  // mean currents were measured at, used by the correction.
  control::PeriodMean curvature(static_cast<std::size_t>(sc.electric.rate_hz * 20) + 16);
  bool have_baseline = false;
  control::Currents baseline{};
  const double electric_dt = 1.0 / sc.electric.rate_hz;
  const int steps_per_electric = std::max(1, static_cast<int>(std::lround(electric_dt / dt)));
  const long total_steps = static_cast<long>(std::ceil(T / dt - 1e-9));
  control::AvoidanceOutput avoid{};
  // One electric solve: its time, the body curvature then, the currents, the mesh size.
  struct Solved {
    double t, alpha_body;
    control::Currents I;
    int elements;
  };
  const int depth = sc.electric.pipeline_depth;
  std::future<Solved> pending;
  std::unique_ptr<Worker> worker = depth > 0 ? std::make_unique<Worker>() : nullptr;
  double path = 0.0;
  Vec2 last_nose(s.position.x(), s.position.y());
  res.end_reason = "time limit";
  control::Currents I{}, Ibar{}, Ic{};
  const control::Currents free0 = m.table.empty() ? control::Currents{} : m.table.At(0.0);
  // The sensory pipeline on one completed solve (its own time stamp).
  auto sense = [&](const Solved& solved) {
    res.elements = std::max(res.elements, solved.elements);
    ++res.electric_solves;
    I = solved.I;
    const double nu = cpg.command().frequency_hz;
    means.Add(solved.t, I);
    curvature.Add(solved.t, {solved.alpha_body, 0, 0, 0, 0});
    Ibar = means.Mean(nu);
    const double alpha_body = curvature.Mean(nu)[0];
    Ic = sc.control.correction ? control::CorrectCurrents(Ibar, m.table, alpha_body) : Ibar;
    if (!have_baseline && means.Full(nu)) {
      baseline = sc.control.baseline == Baseline::kStart ? Ic : free0;
      have_baseline = true;
    }
    if (sc.control.mode == ControlMode::kClosedLoop) {
      // The first period only fills the mean: no steering on partial information.
      avoid = have_baseline ? control::Avoid(m.avoid, Ic, baseline) : control::AvoidanceOutput{};
      command.curvature_rad = avoid.alpha_rad;
    }
  };

  for (long n = 0;; ++n) {
    const double t = n * dt;
    if (n % steps_per_electric == 0) {
      // Open-loop schedule.
      while (next_schedule < sc.control.schedule.size() &&
             sc.control.schedule[next_schedule].t_s <= t + 1e-12) {
        const auto& st = sc.control.schedule[next_schedule++];
        if (st.amplitude_deg) command.amplitude_rad = DegToRad(*st.amplitude_deg);
        if (st.frequency_hz) command.frequency_hz = *st.frequency_hz;
        if (st.wave_number) command.wave_number = *st.wave_number;
        if (st.curvature_deg) command.curvature_rad = DegToRad(*st.curvature_deg);
      }
      // Geometry: leave the tank / contact.
      const Pose2 nose = m.Nose(s);
      const std::array<double, 2> q = {s.q(0), s.q(1)};
      if (!m.tank.empty() && !PointInPolygon(nose.position, m.tank)) {
        res.end_reason = "left the tank";
        break;
      }
      const TaggedPolygon outline = RobotOutline(m.geometry, nose, q);
      std::string hit;
      if (!m.tank.empty() && PolygonsCross(outline.vertices, m.tank)) hit = "tank";
      for (std::size_t o = 0; o < m.obstacles.size() && hit.empty(); ++o) {
        if (PolygonsCross(outline.vertices, m.obstacles[o]) ||
            PointInPolygon(m.obstacles[o][0], outline.vertices)) {
          hit = m.obstacle_names[o];
        }
      }
      if (!hit.empty()) {
        res.end_reason = "contact with " + hit;
        if (sc.simulation.stop_on_contact) break;
      }
      // Electric solve and sensory processing. Depth 0: solve now, use now. Depth 1: the solve
      // of this tick's geometry runs in a worker thread while the dynamics integrate the next
      // electric period; its currents are used (with their own time stamp) at the next tick.
      if (pending.valid()) {
        const auto w0 = std::chrono::steady_clock::now();
        const Solved solved = pending.get();
        res.electric_wait_s +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        sense(solved);
      }
      if (hit.empty()) {
        auto solve = [&m, &res, gamma, eta, nose, q, t, alpha_now = -0.5 * (s.q(0) + s.q(1))]() {
          const auto e0 = std::chrono::steady_clock::now();
          const bem::Mesh robot = BuildRobotMesh(m.geometry, nose, q, m.meshing);
          const bem::Solution sol = m.electric->Solve(robot);
          const auto currents = bem::ElectrodeCurrents(m.electric->combined(), sol, gamma, eta);
          Solved out{t, alpha_now, {}, m.electric->combined().size()};
          for (int i = 0; i < control::kElectrodes; ++i) out.I[i] = currents[i];
          res.electric_time_s +=
              std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
          return out;
        };
        if (depth == 0) {
          sense(solve());
        } else {
          pending = worker->Submit(solve);
        }
      }
      cpg.SetCommand(command);
      path += (nose.position - last_nose).norm();
      last_nose = nose.position;
      const double wall = m.tank.empty() ? std::nan("") : DistanceToPolygon(nose.position, m.tank);
      std::vector<double> row = {t,
                                 nose.position.x(),
                                 nose.position.y(),
                                 RadToDeg(nose.theta),
                                 RadToDeg(s.q(0)),
                                 RadToDeg(s.q(1)),
                                 RadToDeg(q_d(0)),
                                 RadToDeg(q_d(1)),
                                 tau(0),
                                 tau(1),
                                 RadToDeg(cpg.command().amplitude_rad),
                                 cpg.command().frequency_hz,
                                 cpg.command().wave_number,
                                 RadToDeg(cpg.command().curvature_rad),
                                 wall};
      for (const auto* v : {&I, &Ibar, &Ic}) row.insert(row.end(), v->begin(), v->end());
      row.insert(row.end(), {avoid.c_f, avoid.c_h, RadToDeg(command.curvature_rad)});
      res.series.AddRow(row);
      if (progress) progress(t);
      if (!hit.empty() && sc.simulation.stop_on_contact) break;
    }
    if (n >= total_steps) break;
    // Control at the dynamics rate: set points held over the step, then the CPG advances.
    cpg.SetPoints(q_d, qdot_d);
    control::PdTorques(m.pd, q_d, qdot_d, s.q, s.qd, tau);
    integ.Step(t, dt, s);
    cpg.Step(dt);
    if (!s.position.allFinite() || !s.q.allFinite())
      throw InternalError("simulation diverged at t = " + std::to_string(t));
  }
  if (pending.valid()) pending.wait();  // the last solve's currents are not used
  res.sim_time_s = res.series.rows() ? res.series.at(res.series.rows() - 1, 0) : 0.0;
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.realtime_factor = res.wall_time_s > 0 ? res.sim_time_s / res.wall_time_s : 0.0;
  res.mean_speed_m_s = res.sim_time_s > 0 ? path / res.sim_time_s : 0.0;
  return res;
}

}  // namespace efish
