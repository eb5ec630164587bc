#include "efish/sim/parts.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "efish/contact/contact.h"
#include "efish/control/pd.h"
#include "efish/core/error.h"
#include "efish/core/progress.h"
#include "efish/core/stop_signals.h"
#include "efish/dynamics/integrator.h"
#include "efish/electric/bem2d_model.h"
#include "efish/hydro/fluid.h"
#include "efish/model/amphibot.h"
#include "efish/scenario/mapping.h"

namespace efish::sim {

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

// A loaded table must have been built for this robot, gait and water: its
// "built for:" line must be this scenario's. A table that does not say (made by
// hand or by another tool) is used, with a warning that it cannot be checked.
void CheckTableRecipe(const control::FreeSpaceTable& table, const std::string& path,
                      const std::string& recipe) {
  for (const std::string& note : table.notes()) {
    if (note.rfind(electric::kRecipePrefix, 0) != 0) continue;
    if (note == recipe) return;
    const std::string diff = electric::FreeSpaceRecipeDifference(note, recipe);
    throw InputError("control.free_space_table " + path +
                     ": built for another robot, gait or water: " + diff +
                     " (make one with: efish table free-space --scenario SCENARIO.yaml)");
  }
  std::fprintf(stderr,
               "efish: warning: control.free_space_table %s has no 'built "
               "for:' line; its robot, "
               "gait and water cannot be checked against the scenario\n",
               path.c_str());
}

// A touch ends the run with contact: stop (no contact forces: the body would go on across the
// boundary, where the electric problem has no solution); with slide the run goes on.
bool StopsAtContact(const scenario::Scenario& sc) {
  return sc.simulation.contact == scenario::ContactMode::kStop;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Swimming part.

struct SwimPart::Impl {
  scenario::Scenario sc;
  model::RobotGeometry geometry;
  dynamics::Model model;
  std::unique_ptr<hydro::Fluid> fluid;
  // The scene's exact shapes for the contact checks: the tank (none: unbounded)
  // and the bodies in the water (objects and free-standing electrodes) with
  // their names.
  std::optional<model::Shape> tank;
  std::vector<model::Shape> obstacles;
  std::vector<std::string> obstacle_names;
  // contact: slide: the contact forces, and a work space to probe them at the ticks.
  std::optional<contact::Contact> contact;
  std::optional<dynamics::Data> probe;
  control::PdGains pd;

  // Run state.
  std::unique_ptr<control::Cpg> cpg;
  std::unique_ptr<dynamics::Integrator> integ;
  dynamics::State s;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(2);
  // The CPG's set points at the RK4 stages of the current step (stage 0: at its start, the
  // logged ones), and the stage the integrator is at: body and CPG advance as one RK4 step of
  // the coupled system.
  control::StageSetPoints stages;
  int stage = 0;
  long n = 0, total_steps = 0;
  int steps_per_tick = 1;
  // slide: the shape the body was in the skin of at a step since the last tick (-1: none, else
  // as contact::Touch::shape): a touch shorter than a tick's period counts too.
  int touched = -1;
  std::optional<ExplorationMeter> explored;  // contacts, coverage, the nose's path length
  SimulationResult res;

  Pose2 Nose() const {
    const Mat3 R = s.R();
    return {Vec2(s.position.x(), s.position.y()), std::atan2(R(1, 0), R(0, 0))};
  }
};

SwimPart::SwimPart(const scenario::Scenario& scenario) : impl_(std::make_unique<Impl>()) {
  if (!scenario.robot.present)
    throw InputError(scenario.name + ": robot.present: false: " + kNoRobotToSwim);
  Impl& m = *impl_;
  m.sc = scenario;
  m.geometry = scenario::RobotGeometryOf(scenario);
  m.model = model::AmphiBotChain(m.geometry, scenario.water.density_kg_m3);
  hydro::Options ho = scenario.hydro;
  ho.density = scenario.water.density_kg_m3;
  m.fluid = std::make_unique<hydro::Fluid>(model::AmphiBotHydro(m.geometry), ho);
  m.fluid->FoldAddedMass(m.model);
  const model::Scene scene = scenario::SceneOf(scenario);
  m.tank = scene.tank;
  // A sphere counts by its widest section within the body's height (it swims level).
  const double z0 = scenario::AxisHeightOf(scenario) - 0.5 * m.geometry.height_m;
  for (model::NamedShape& body : scene.SectionsBetween(z0, z0 + m.geometry.height_m)) {
    m.obstacles.push_back(std::move(body.shape));
    m.obstacle_names.push_back(std::move(body.name));
  }
  if (scenario.simulation.contact == scenario::ContactMode::kSlide) {
    m.contact.emplace(contact::OutlinePoints(m.geometry), m.tank, m.obstacles,
                      scenario.simulation.contact_forces);
    m.probe.emplace(m.model);
  }
  m.pd = scenario.control.pd;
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
  const scenario::Scenario& sc = m.sc;
  m.cpg = std::make_unique<control::Cpg>(sc.control.cpg, scenario::CommandOf(sc.robot.gait));
  m.s = dynamics::State::Zero(m.model);
  m.s.position = Vec3(sc.robot.start.position_m.x(), sc.robot.start.position_m.y(), 0.0);
  m.s.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(DegToRad(sc.robot.start.heading_deg), Vec3::UnitZ()));
  m.s.q << DegToRad(sc.robot.joints_deg[0]), DegToRad(sc.robot.joints_deg[1]);
  m.tau.setZero();
  m.cpg->SetPoints(m.stages[0].q, m.stages[0].q_dot);
  for (int k = 1; k < 4; ++k) m.stages[k] = m.stages[0];
  const dynamics::ForceModel forces = [&m](double, const dynamics::State& st,
                                           const dynamics::Data& data, Eigen::VectorXd& t,
                                           dynamics::Wrenches& ext) {
    const control::SetPoint& p = m.stages[m.stage];
    control::PdTorques(m.pd, p.q, p.q_dot, st.q, st.qd, t);
    m.fluid->AddWrenches(data, ext);
    if (m.contact) {
      const int shape = m.contact->AddWrenches(st, data, ext);
      // At a step's own state (its first stage), not at RK4's trial states.
      if (shape >= 0 && m.stage == 0 && m.touched < 0) m.touched = shape;
    }
  };
  m.integ = std::make_unique<dynamics::Integrator>(m.model, forces, dynamics::Scheme::kRK4);
  m.integ->set_stage_observer([&m](int k) { m.stage = k; });
  m.n = 0;
  m.touched = -1;
  m.res = SimulationResult{};
  m.res.series = CsvTable(Columns());
  m.explored.emplace(m.tank, m.obstacles, m.geometry.width_m);
  m.res.end_reason = "time limit";
}

SwimPart::Tick SwimPart::BeginTick() {
  Impl& m = *impl_;
  Tick tick;
  const Pose2 nose = m.Nose();
  // The nose across a wall or into an object ends the run, and is a contact: the body crossed
  // the boundary (head first, it may do so between two ticks with no contact tick before). The
  // tick has no row, so it is not one of the contact ticks.
  auto crossed = [&](const std::string& reason) {
    m.res.end_reason = reason;
    if (std::isnan(m.res.first_contact_s)) m.res.first_contact_s = time();
    m.explored->Add(time(), nose.position, true);
    tick.run_ended = true;
    return tick;
  };
  if (m.tank && !m.tank->Contains(nose.position)) return crossed("left the tank");
  for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
    if (m.obstacles[o].Contains(nose.position))  // the head ran into an object
      return crossed("head inside " + m.obstacle_names[o]);
  }
  // Beyond the joint range the outline is tested for, its currents would not be trusted.
  if (const std::string why = model::JointRangeProblem({m.s.q(0), m.s.q(1)}); !why.empty()) {
    m.res.end_reason = "joint range: " + why;
    tick.run_ended = true;
    return tick;
  }
  const TaggedPolygon outline = model::RobotOutline(m.geometry, nose, {m.s.q(0), m.s.q(1)});
  if (m.tank && m.tank->Crosses(outline.vertices)) tick.contact = "tank";
  for (std::size_t o = 0; o < m.obstacles.size() && tick.contact.empty(); ++o) {
    if (m.obstacles[o].Crosses(outline.vertices) ||
        PointInPolygon(m.obstacles[o].BoundaryPoint(), outline.vertices)) {
      tick.contact = m.obstacle_names[o];
    }
  }
  // The outline across a wall or an object: the electric problem has no solution there (the
  // boundaries would cross), so the run ends at this tick, with no row and no held currents. With
  // stop that is the first touch; with slide the contact skin keeps the body out, and a crossing
  // means an impact broke through it.
  if (!tick.contact.empty()) {
    ++m.res.crossing_ticks;
    return crossed(StopsAtContact(m.sc)
                       ? "contact with " + tick.contact
                       : "crossed " + tick.contact +
                             " through the contact skin (the contact forces, "
                             "simulation.contact_stiffness_N_m2, did not hold the body out)");
  }
  if (m.contact) {  // slide: touching is pressing on a wall's skin
    dynamics::Kinematics(m.model, m.s, *m.probe);
    const contact::Touch touch = m.contact->Probe(m.s, *m.probe);
    if (std::isfinite(touch.clearance_m) &&
        !(touch.clearance_m >= m.res.min_clearance_m))  // NaN until the first
      m.res.min_clearance_m = touch.clearance_m;
    // In the skin now, or at a step since the last tick (a brush shorter than a tick's period).
    const int shape = touch.shape >= 0 ? touch.shape : m.touched;
    m.touched = -1;
    if (shape == 0) tick.contact = "tank";
    if (shape > 0) tick.contact = m.obstacle_names[shape - 1];
  }
  if (!tick.contact.empty()) {  // slide: the body on a wall's skin
    ++m.res.contact_ticks;
    if (std::isnan(m.res.first_contact_s)) m.res.first_contact_s = time();
  }
  return tick;
}

BodySample SwimPart::Body() const {
  const Impl& m = *impl_;
  return {m.n * m.sc.simulation.dt_s, m.Nose(), {m.s.q(0), m.s.q(1)}, -0.5 * (m.s.q(0) + m.s.q(1))};
}

void SwimPart::EndTick(const Tick& tick, const ControlReport& r) {
  Impl& m = *impl_;
  m.cpg->SetCommand(r.command);
  const Pose2 nose = m.Nose();
  m.explored->Add(time(), nose.position, !tick.contact.empty());
  if (!tick.contact.empty()) m.res.contact_times_s.push_back(time());
  const double wall = m.tank ? m.tank->DistanceToBoundary(nose.position) : std::nan("");
  const control::GaitCommand& c = m.cpg->command();
  std::vector<double> row = {time(),
                             nose.position.x(),
                             nose.position.y(),
                             RadToDeg(nose.theta),
                             RadToDeg(m.s.q(0)),
                             RadToDeg(m.s.q(1)),
                             RadToDeg(m.stages[0].q(0)),
                             RadToDeg(m.stages[0].q(1)),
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
}

bool SwimPart::Advance() {
  Impl& m = *impl_;
  if (m.n >= m.total_steps) return false;
  const double dt = m.sc.simulation.dt_s;
  do {
    const double t = m.n * dt;
    // The CPG steps first and hands the body its set points at each RK4 stage;
    // the logged set points and torques are those at the step's start.
    m.cpg->Step(dt, m.stages);
    control::PdTorques(m.pd, m.stages[0].q, m.stages[0].q_dot, m.s.q, m.s.qd, m.tau);
    m.integ->Step(t, dt, m.s);
    if (!m.s.position.allFinite() || !m.s.q.allFinite())
      throw InternalError("simulation diverged at t = " + std::to_string(t));
    ++m.n;
  } while (m.n % m.steps_per_tick != 0 && m.n < m.total_steps);
  return m.n % m.steps_per_tick == 0;
}

void SwimPart::CopyMotionFrom(const SwimPart& other) {
  Impl& m = *impl_;
  const Impl& o = *other.impl_;
  *m.cpg = *o.cpg;
  m.s = o.s;
  m.stages = o.stages;
  m.stage = o.stage;
  m.tau = o.tau;
  m.n = o.n;
  m.touched = o.touched;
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

const CsvTable& SwimPart::series() const {
  return impl_->res.series;
}

SimulationResult SwimPart::Result() const {
  const Impl& m = *impl_;
  SimulationResult r = m.res;
  r.sim_time_s = r.series.rows() ? r.series.at(r.series.rows() - 1, 0) : 0.0;
  r.exploration = m.explored->Result();
  // Exploring safely asks for the whole duration: a run that ended early does not pass.
  if (r.end_reason != "time limit") r.exploration.safe_explore = false;
  r.mean_speed_m_s = r.sim_time_s > 0 ? r.exploration.path_length_m / r.sim_time_s : 0.0;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Electric part.

struct ElectricPart::Impl {
  std::unique_ptr<electric::ElectricModel> model;
};

ElectricPart::ElectricPart(const scenario::Scenario& sc) : impl_(std::make_unique<Impl>()) {
  impl_->model = scenario::ElectricModelOf(sc, /*dense=*/false);
  impl_->model->Check(electric::RobotPose{scenario::StartPoseOf(sc), scenario::StartJointsOf(sc)});
  impl_->model->Prepare();  // the scene factored here, not at the loop's first tick
}

ElectricPart::~ElectricPart() = default;

ElectricSample ElectricPart::Solve(const BodySample& body, const CoresFree& cores_free) {
  const auto e0 = std::chrono::steady_clock::now();
  const electric::ElectricSolution sol =
      impl_->model->Solve(electric::RobotPose{body.nose, body.q_rad}, cores_free);
  ElectricSample out{body.t_s, body.alpha_body_rad, {}, sol.elements, 0.0};
  for (int i = 0; i < control::kElectrodes; ++i) out.I[i] = sol.currents_A[i];
  out.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Sensorimotor part.

namespace {
// The run reads the free-space table: the closed loop's law or the correction of the currents.
bool UsesFreeSpaceTable(const scenario::ControlOptions& c) {
  return c.correction || c.mode == scenario::ControlMode::kClosedLoop;
}
}  // namespace

std::optional<control::FreeSpaceTable> LoadFreeSpaceTableOf(const scenario::Scenario& sc) {
  const auto& c = sc.control;
  if (c.free_space_table.empty() || !UsesFreeSpaceTable(c)) return std::nullopt;
  control::FreeSpaceTable table = control::FreeSpaceTable::Load(c.free_space_table);
  CheckTableRecipe(
      table, c.free_space_table,
      electric::FreeSpaceRecipe(scenario::RobotGeometryOf(sc), scenario::FreeSpaceOptionsOf(sc)));
  // Beyond its curvatures the table would hold its end values: a correction that looks
  // right and is not. It must span the curvatures the run can command.
  const double lo = RadToDeg(table.alphas().front()), hi = RadToDeg(table.alphas().back());
  const double need = c.avoidance.max_curvature_deg;
  if (lo > -need + 1e-9 || hi < need - 1e-9) {
    std::ostringstream os;
    os << "control.free_space_table " << c.free_space_table << ": its curvatures span [" << lo
       << ", " << hi << "] deg, and the run can command +-" << need
       << " deg (control.max_curvature_deg): beyond the table the correction would hold its "
          "end values (make one with: efish table free-space --scenario SCENARIO.yaml "
          "--alphas "
       << -need << ":" << need << ":13)";
    throw InputError(os.str());
  }
  return table;
}

void CheckElectricModelOf(const scenario::Scenario& sc, const std::string& source) {
  try {
    const std::unique_ptr<electric::ElectricModel> model =
        scenario::ElectricModelOf(sc, /*dense=*/true);
    if (sc.robot.present)
      model->Check(electric::RobotPose{scenario::StartPoseOf(sc), scenario::StartJointsOf(sc)});
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

struct ControlPart::Impl {
  std::unique_ptr<control::Sensorimotor> controller;
};

ControlPart::ControlPart(const scenario::Scenario& sc, const std::string& free_space_out)
    : impl_(std::make_unique<Impl>()) {
  const auto& c = sc.control;
  control::SensorimotorOptions o;
  o.closed_loop = c.mode == scenario::ControlMode::kClosedLoop;
  for (const scenario::ScheduleStep& st : c.schedule) {
    control::GaitChange g{st.t_s, {}, st.frequency_hz, st.wave_number, {}};
    if (st.amplitude_deg) g.amplitude_rad = DegToRad(*st.amplitude_deg);
    if (st.curvature_deg) g.curvature_rad = DegToRad(*st.curvature_deg);
    o.schedule.push_back(g);
  }
  o.correction = c.correction;
  o.baseline = c.baseline;
  o.hold_turn_periods = c.hold_turn_periods;
  o.avoidance = c.avoidance;
  o.capacity = static_cast<std::size_t>(sc.electric.rate_hz * 20) + 16;
  o.avoidance.Validate();  // before the table is built
  control::FreeSpaceTable table;
  if (UsesFreeSpaceTable(c)) {
    const model::RobotGeometry geometry = scenario::RobotGeometryOf(sc);
    electric::FreeSpaceOptions fo = scenario::FreeSpaceOptionsOf(sc);
    const std::string recipe = electric::FreeSpaceRecipe(geometry, fo);
    if (auto loaded = LoadFreeSpaceTableOf(sc)) {
      table = std::move(*loaded);
    } else {
      const double max_deg = std::max(30.0, c.avoidance.max_curvature_deg);
      for (int k = -6; k <= 6; ++k) fo.alphas_deg.push_back(max_deg * k / 6.0);
      fo.samples_per_period = 20;
      // A 3-D table is minutes of solves (13 x 20 at these defaults): say so as it goes.
      std::optional<Progress> progress;
      if (fo.model_3d) progress.emplace("free-space table (3-D model)", 1.0);
      table = electric::SharedFreeSpaceTable(geometry, fo, [&](double f) {
        if (progress) progress->Update(f);
        // Ctrl-C / SIGTERM (caught by the command's StopSignals) between two solves: a 3-D
        // table would otherwise finish first, minutes later. Nothing has been written yet.
        if (const int signal = StopSignals::Caught())
          throw Interrupted(signal, std::string("interrupted by ") + StopSignals::Name(signal) +
                                        " while building the free-space table (" +
                                        std::to_string(static_cast<int>(100 * f)) +
                                        " % done); nothing written");
      });
      if (progress) progress->Finish();
      if (!free_space_out.empty())
        table.Save(free_space_out, "free-space table built for this run\n" + recipe);
    }
  }
  impl_->controller = std::make_unique<control::Sensorimotor>(std::move(o), std::move(table),
                                                              scenario::CommandOf(sc.robot.gait));
}

ControlPart::~ControlPart() = default;

const control::FreeSpaceTable& ControlPart::table() const {
  return impl_->controller->table();
}

void ControlPart::Reset() {
  impl_->controller->Reset();
}

ControlReport ControlPart::Update(double t, const ElectricSample* solved) {
  if (!solved) return impl_->controller->Update(t, nullptr);
  const control::SensedCurrents sensed{solved->t_s, solved->alpha_body_rad, solved->I};
  return impl_->controller->Update(t, &sensed);
}

}  // namespace efish::sim
