#include "efish/sim/parts.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>

#include "efish/bem/step_solver.h"
#include "efish/control/pd.h"
#include "efish/core/error.h"
#include "efish/dynamics/integrator.h"
#include "efish/hydro/fluid.h"
#include "efish/sim/amphibot.h"
#include "efish/sim/electric_scene.h"
#include "efish/sim/free_space.h"
#include "efish/sim/robot_geometry.h"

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

// A loaded table must have been built for this robot, gait and water: its "built for:" line must
// be this scenario's. A table that does not say (made by hand or by another tool) is used, with a
// warning that it cannot be checked.
void CheckTableRecipe(const control::FreeSpaceTable& table, const std::string& path,
                      const std::string& recipe) {
  for (const std::string& note : table.notes()) {
    if (note.rfind(kRecipePrefix, 0) != 0) continue;
    if (note == recipe) return;
    // Name the parts that differ ("; "-separated: robot, electrodes, gait, mesh, water, eta).
    auto parts = [](const std::string& line) {
      std::vector<std::string> out;
      std::size_t from = 0;
      for (std::size_t at; (at = line.find("; ", from)) != std::string::npos; from = at + 2)
        out.push_back(line.substr(from, at - from));
      out.push_back(line.substr(from));
      return out;
    };
    const auto theirs = parts(note.substr(kRecipePrefix.size()));
    const auto ours = parts(recipe.substr(kRecipePrefix.size()));
    std::string diff;
    for (std::size_t i = 0; i < std::max(theirs.size(), ours.size()); ++i) {
      const std::string a = i < theirs.size() ? theirs[i] : "(nothing)";
      const std::string b = i < ours.size() ? ours[i] : "(nothing)";
      if (a != b)
        diff += (diff.empty() ? "" : ", ") + ("'" + a + "' where this run has '" + b + "'");
    }
    throw InputError("control.free_space_table " + path +
                     ": built for another robot, gait or water: " + diff +
                     " (make one with: efish table free-space --scenario SCENARIO.yaml)");
  }
  std::fprintf(stderr,
               "efish: warning: control.free_space_table %s has no 'built for:' line; its robot, "
               "gait and water cannot be checked against the scenario\n",
               path.c_str());
}

}  // namespace

ElectricMeshing MeshingOf(const Scenario& s) {
  return {s.electric.element_size_m, s.electric.robot_element_size_m};
}

control::GaitCommand CommandOf(const GaitOptions& g) {
  return {DegToRad(g.amplitude_deg), g.frequency_hz, g.wave_number, DegToRad(g.curvature_deg)};
}

FreeSpaceOptions FreeSpaceOptionsOf(const Scenario& sc) {
  FreeSpaceOptions fo;
  fo.gait = CommandOf(sc.robot.gait);
  fo.gait.curvature_rad = 0.0;  // swept
  fo.meshing = MeshingOf(sc);
  fo.conductivity_S_m = sc.water.conductivity_S_m;
  fo.eta_m = sc.electric.eta_m;
  return fo;
}

// ---------------------------------------------------------------------------------------------
// Swimming part.

struct SwimPart::Impl {
  Scenario sc;
  RobotGeometry geometry;
  dyn::Model model;
  std::unique_ptr<hydro::Fluid> fluid;
  std::vector<std::vector<Vec2>> obstacles;  // scene boundaries for contact checks
  std::vector<std::string> obstacle_names;
  std::vector<Vec2> tank;  // empty = unbounded
  control::PdGains pd;

  // Run state.
  std::unique_ptr<control::Cpg> cpg;
  std::unique_ptr<dyn::Integrator> integ;
  dyn::State s;
  Eigen::VectorXd q_d = Eigen::VectorXd::Zero(2), qdot_d = Eigen::VectorXd::Zero(2),
                  tau = Eigen::VectorXd::Zero(2);
  long n = 0, total_steps = 0;
  int steps_per_tick = 1;
  double path = 0.0;
  Vec2 last_nose = Vec2::Zero();
  SimulationResult res;

  Pose2 Nose() const {
    const Mat3 R = s.R();
    return {Vec2(s.position.x(), s.position.y()), std::atan2(R(1, 0), R(0, 0))};
  }
};

SwimPart::SwimPart(const Scenario& scenario) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.sc = scenario;
  m.geometry = RobotGeometryOf(scenario);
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
  const bem::Mesh scene = BuildSceneMesh(scenario, MeshingOf(scenario));
  for (int b = 0; b < static_cast<int>(scene.boundaries.size()); ++b) {
    if (scene.boundaries[b].outer) {
      m.tank = scene.BoundaryVertices(b);
    } else {
      m.obstacles.push_back(scene.BoundaryVertices(b));
      m.obstacle_names.push_back(scene.boundaries[b].name);
    }
  }
  m.pd = {scenario.control.kp, scenario.control.kd, scenario.control.max_torque_Nm};
  m.pd.Validate();
  const double dt = scenario.simulation.dt_s;
  m.steps_per_tick =
      std::max(1, static_cast<int>(std::lround(1.0 / scenario.electric.rate_hz / dt)));
  m.total_steps = static_cast<long>(std::ceil(scenario.simulation.duration_s / dt - 1e-9));
  Reset();
}

SwimPart::~SwimPart() = default;

void SwimPart::Reset() {
  Impl& m = *impl_;
  const Scenario& sc = m.sc;
  control::CpgOptions co;
  co.joints = 2;
  co.a = co.b = co.c = sc.control.cpg_rate;
  co.coupling = sc.control.cpg_coupling;
  m.cpg = std::make_unique<control::Cpg>(co, CommandOf(sc.robot.gait));
  m.s = dyn::State::Zero(m.model);
  m.s.position = Vec3(sc.robot.start.position_m.x(), sc.robot.start.position_m.y(), 0.0);
  m.s.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(DegToRad(sc.robot.start.heading_deg), Vec3::UnitZ()));
  m.s.q << DegToRad(sc.robot.joints_deg[0]), DegToRad(sc.robot.joints_deg[1]);
  m.tau.setZero();
  m.cpg->SetPoints(m.q_d, m.qdot_d);
  const dyn::ForceModel forces = [&m](double, const dyn::State& st, const dyn::Data& data,
                                      Eigen::VectorXd& t, dyn::Wrenches& ext) {
    control::PdTorques(m.pd, m.q_d, m.qdot_d, st.q, st.qd, t);
    m.fluid->AddWrenches(data, ext);
  };
  m.integ = std::make_unique<dyn::Integrator>(m.model, forces, dyn::Scheme::kRK4);
  m.n = 0;
  m.path = 0.0;
  m.last_nose = Vec2(m.s.position.x(), m.s.position.y());
  m.res = SimulationResult{};
  m.res.series = CsvTable(Columns());
  m.res.end_reason = "time limit";
}

SwimPart::Tick SwimPart::BeginTick() {
  Impl& m = *impl_;
  Tick tick;
  const Pose2 nose = m.Nose();
  if (!m.tank.empty() && !PointInPolygon(nose.position, m.tank)) {
    m.res.end_reason = "left the tank";
    tick.left_tank = true;
    return tick;
  }
  for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
    if (PointInPolygon(nose.position, m.obstacles[o])) {  // the head ran into an object
      m.res.end_reason = "head inside " + m.obstacle_names[o];
      tick.left_tank = true;
      return tick;
    }
  }
  const TaggedPolygon outline = RobotOutline(m.geometry, nose, {m.s.q(0), m.s.q(1)});
  if (!m.tank.empty() && PolygonsCross(outline.vertices, m.tank)) tick.contact = "tank";
  for (std::size_t o = 0; o < m.obstacles.size() && tick.contact.empty(); ++o) {
    if (PolygonsCross(outline.vertices, m.obstacles[o]) ||
        PointInPolygon(m.obstacles[o][0], outline.vertices)) {
      tick.contact = m.obstacle_names[o];
    }
  }
  if (!tick.contact.empty()) {
    ++m.res.contact_ticks;
    if (std::isnan(m.res.first_contact_s)) m.res.first_contact_s = time();
    if (m.sc.simulation.stop_on_contact) m.res.end_reason = "contact with " + tick.contact;
  }
  return tick;
}

BodySample SwimPart::Body() const {
  const Impl& m = *impl_;
  return {m.n * m.sc.simulation.dt_s, m.Nose(), {m.s.q(0), m.s.q(1)}, -0.5 * (m.s.q(0) + m.s.q(1))};
}

bool SwimPart::EndTick(const Tick& tick, const ControlReport& r) {
  Impl& m = *impl_;
  m.cpg->SetCommand(r.command);
  const Pose2 nose = m.Nose();
  m.path += (nose.position - m.last_nose).norm();
  m.last_nose = nose.position;
  const double wall = m.tank.empty() ? std::nan("") : DistanceToPolygon(nose.position, m.tank);
  const control::GaitCommand& c = m.cpg->command();
  std::vector<double> row = {time(),
                             nose.position.x(),
                             nose.position.y(),
                             RadToDeg(nose.theta),
                             RadToDeg(m.s.q(0)),
                             RadToDeg(m.s.q(1)),
                             RadToDeg(m.q_d(0)),
                             RadToDeg(m.q_d(1)),
                             m.tau(0),
                             m.tau(1),
                             RadToDeg(c.amplitude_rad),
                             c.frequency_hz,
                             c.wave_number,
                             RadToDeg(c.curvature_rad),
                             wall};
  for (const auto* v : {&r.I, &r.Ibar, &r.Ic}) row.insert(row.end(), v->begin(), v->end());
  row.insert(row.end(), {r.c_f, r.c_h, RadToDeg(r.command.curvature_rad)});
  m.res.series.AddRow(row);
  return !tick.contact.empty() && m.sc.simulation.stop_on_contact;
}

bool SwimPart::Advance() {
  Impl& m = *impl_;
  if (m.n >= m.total_steps) return false;
  const double dt = m.sc.simulation.dt_s;
  do {
    const double t = m.n * dt;
    // Control at the dynamics rate: set points held over the step, then the CPG advances.
    m.cpg->SetPoints(m.q_d, m.qdot_d);
    control::PdTorques(m.pd, m.q_d, m.qdot_d, m.s.q, m.s.qd, m.tau);
    m.integ->Step(t, dt, m.s);
    m.cpg->Step(dt);
    if (!m.s.position.allFinite() || !m.s.q.allFinite())
      throw InternalError("simulation diverged at t = " + std::to_string(t));
    ++m.n;
  } while (m.n % m.steps_per_tick != 0 && m.n < m.total_steps);
  return m.n % m.steps_per_tick == 0;
}

double SwimPart::time() const {
  return impl_->n * impl_->sc.simulation.dt_s;
}
int SwimPart::steps_per_tick() const {
  return impl_->steps_per_tick;
}
const control::GaitCommand& SwimPart::command() const {
  return impl_->cpg->command();
}

SimulationResult SwimPart::Result() const {
  const Impl& m = *impl_;
  SimulationResult r = m.res;
  r.sim_time_s = r.series.rows() ? r.series.at(r.series.rows() - 1, 0) : 0.0;
  r.mean_speed_m_s = r.sim_time_s > 0 ? m.path / r.sim_time_s : 0.0;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Electric part.

struct ElectricPart::Impl {
  RobotGeometry geometry;
  ElectricMeshing meshing;
  double gamma = 0.0, eta = 0.0;
  std::unique_ptr<bem::StepSolver> solver;
};

ElectricPart::ElectricPart(const Scenario& sc) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.geometry = RobotGeometryOf(sc);
  m.meshing = MeshingOf(sc);
  m.gamma = sc.water.conductivity_S_m;
  m.eta = sc.electric.eta_m;
  bem::Mesh scene = BuildSceneMesh(sc, m.meshing);
  const Pose2 nose{sc.robot.start.position_m, DegToRad(sc.robot.start.heading_deg)};
  const std::array<double, 2> q0 = {DegToRad(sc.robot.joints_deg[0]),
                                    DegToRad(sc.robot.joints_deg[1])};
  ValidateElectricScene(scene, BuildRobotMesh(m.geometry, nose, q0, m.meshing));
  m.solver = std::make_unique<bem::StepSolver>(std::move(scene));
}

ElectricPart::~ElectricPart() = default;

ElectricSample ElectricPart::Solve(const BodySample& body) {
  Impl& m = *impl_;
  const auto e0 = std::chrono::steady_clock::now();
  const bem::Mesh robot = BuildRobotMesh(m.geometry, body.nose, body.q_rad, m.meshing);
  const bem::Solution sol = m.solver->Solve(robot);
  const auto currents = bem::ElectrodeCurrents(m.solver->combined(), sol, m.gamma, m.eta);
  ElectricSample out{body.t_s, body.alpha_body_rad, {}, m.solver->combined().size(), 0.0};
  for (int i = 0; i < control::kElectrodes; ++i) out.I[i] = currents[i];
  out.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Sensorimotor part.

struct ControlPart::Impl {
  Scenario sc;
  control::FreeSpaceTable table;
  control::AvoidanceOptions avoid;
  std::size_t capacity = 0;
  // Run state.
  control::PeriodMean means, curvature;
  bool have_baseline = false;
  control::Currents baseline{}, free0{};
  std::deque<std::pair<double, control::Currents>> history;  // corrected means (lagged)
  int turn_sign = 0;                                         // latched turn (hold_turn_periods)
  double held_alpha = 0.0, last_active_t = 0.0;
  std::size_t next_schedule = 0;
  control::GaitCommand command, in_effect;  // being built / last sent to the CPG
  ControlReport report;
};

ControlPart::ControlPart(const Scenario& sc, const std::string& free_space_out)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.sc = sc;
  const auto& c = sc.control;
  m.avoid.beta_f = c.beta_f;
  m.avoid.beta_h = c.beta_h;
  m.avoid.beta_alpha = c.beta_alpha;
  m.avoid.dead_zone = c.dead_zone;
  m.avoid.max_alpha_rad = DegToRad(c.max_curvature_deg);
  m.avoid.front = c.front_term == FrontTermOption::kDeviation ? control::FrontTerm::kDeviation
                  : c.front_term == FrontTermOption::kLiteral ? control::FrontTerm::kLiteral
                                                              : control::FrontTerm::kContrast;
  m.avoid.approach_only = c.baseline == Baseline::kLagged;
  m.avoid.Validate();
  if (c.correction || c.mode == ControlMode::kClosedLoop) {
    const RobotGeometry geometry = RobotGeometryOf(sc);
    FreeSpaceOptions fo = FreeSpaceOptionsOf(sc);
    const std::string recipe = FreeSpaceRecipe(geometry, fo);
    if (!c.free_space_table.empty()) {
      m.table = control::FreeSpaceTable::Load(c.free_space_table);
      CheckTableRecipe(m.table, c.free_space_table, recipe);
    } else {
      const double max_deg = std::max(30.0, c.max_curvature_deg);
      for (int k = -6; k <= 6; ++k) fo.alphas_deg.push_back(max_deg * k / 6.0);
      fo.samples_per_period = 20;
      m.table = BuildFreeSpaceTable(geometry, fo);
      if (!free_space_out.empty())
        m.table.Save(free_space_out, "free-space table built for this run\n" + recipe);
    }
  }
  m.capacity = static_cast<std::size_t>(sc.electric.rate_hz * 20) + 16;
  Reset();
}

ControlPart::~ControlPart() = default;

const control::FreeSpaceTable& ControlPart::table() const {
  return impl_->table;
}

void ControlPart::Reset() {
  Impl& m = *impl_;
  m.means = control::PeriodMean(m.capacity);
  // Period mean of the body's actual curvature (minus the mean joint angle): the curvature the
  // mean currents were measured at, used by the correction.
  m.curvature = control::PeriodMean(m.capacity);
  m.have_baseline = false;
  m.history.clear();
  m.turn_sign = 0;
  m.held_alpha = m.last_active_t = 0.0;
  m.free0 = m.table.empty() ? control::Currents{} : m.table.At(0.0);
  m.next_schedule = 0;
  m.command = m.in_effect = CommandOf(m.sc.robot.gait);
  m.report = ControlReport{};
  m.report.command = m.command;
}

ControlReport ControlPart::Update(double t, const ElectricSample* solved) {
  Impl& m = *impl_;
  const Scenario& sc = m.sc;
  while (m.next_schedule < sc.control.schedule.size() &&
         sc.control.schedule[m.next_schedule].t_s <= t + 1e-12) {
    const auto& st = sc.control.schedule[m.next_schedule++];
    if (st.amplitude_deg) m.command.amplitude_rad = DegToRad(*st.amplitude_deg);
    if (st.frequency_hz) m.command.frequency_hz = *st.frequency_hz;
    if (st.wave_number) m.command.wave_number = *st.wave_number;
    if (st.curvature_deg) m.command.curvature_rad = DegToRad(*st.curvature_deg);
  }
  ControlReport& r = m.report;
  if (solved) {
    r.I = solved->I;
    // The means follow the frequency the CPG is running at (the last command sent).
    const double nu = m.in_effect.frequency_hz;
    m.means.Add(solved->t_s, r.I);
    m.curvature.Add(solved->t_s, {solved->alpha_body_rad, 0, 0, 0, 0});
    r.Ibar = m.means.Mean(nu);
    const double alpha_body = m.curvature.Mean(nu)[0];
    r.Ic = sc.control.correction ? control::CorrectCurrents(r.Ibar, m.table, alpha_body) : r.Ibar;
    if (!m.have_baseline && m.means.Full(nu)) {
      m.baseline = sc.control.baseline == Baseline::kStart ? r.Ic : m.free0;
      m.have_baseline = true;
    }
    if (sc.control.baseline == Baseline::kLagged) {
      // The reference is the latest full-period corrected mean at least one period old (none
      // during the first two periods).
      m.have_baseline = false;
      if (m.means.Full(nu)) {
        m.history.emplace_back(solved->t_s, r.Ic);
        const double t_ref = solved->t_s - 1.0 / nu + 1e-9;
        while (m.history.size() > 1 && m.history[1].first <= t_ref) m.history.pop_front();
        if (m.history.front().first <= t_ref) {
          m.baseline = m.history.front().second;
          m.have_baseline = true;
        }
      }
    }
    if (sc.control.mode == ControlMode::kClosedLoop) {
      // The first period only fills the mean: no steering on partial information.
      control::AvoidanceOutput a =
          m.have_baseline ? control::Avoid(m.avoid, r.Ic, m.baseline) : control::AvoidanceOutput{};
      if (sc.control.hold_turn_periods > 0) {
        if (a.alpha_rad != 0.0) {
          if (m.turn_sign == 0) m.turn_sign = a.alpha_rad > 0 ? 1 : -1;
          a.alpha_rad = m.turn_sign * std::abs(a.alpha_rad);
          m.held_alpha = a.alpha_rad;
          m.last_active_t = solved->t_s;
        } else if (m.turn_sign != 0 &&
                   solved->t_s - m.last_active_t < sc.control.hold_turn_periods / nu) {
          a.alpha_rad = m.held_alpha;
        } else {
          m.turn_sign = 0;
        }
      }
      r.c_f = a.c_f;
      r.c_h = a.c_h;
      m.command.curvature_rad = a.alpha_rad;
    }
  }
  m.in_effect = m.command;
  r.command = m.command;
  return r;
}

}  // namespace efish
