// The compiled part of the Python module `efish` (docs/python.md). It holds the calls; the
// package (python/efish/__init__.py) turns their JSON texts into dicts. Every efish InputError
// becomes efish.InputError (a ValueError) with efish's message; long calls release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "efish/calibration/fit.h"
#include "efish/calibration/lab_data.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/progress.h"
#include "efish/dynamics/algorithms.h"
#include "efish/electric/bem2d_model.h"
#include "efish/electric/bem3d_model.h"
#include "efish/model/amphibot.h"
#include "efish/scenario/mapping.h"
#include "efish/scenario/scenario.h"
#include "efish/sim/simulator.h"
#include "efish/studies/currents.h"
#include "efish/studies/field_map.h"
#include "efish/studies/run_outputs.h"
#include "efish/validation/convergence_report.h"

namespace py = pybind11;

namespace {

using efish::scenario::Scenario;

py::array_t<double> Array(const std::vector<double>& v, std::vector<py::ssize_t> shape = {}) {
  if (shape.empty()) shape = {static_cast<py::ssize_t>(v.size())};
  py::array_t<double> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<int> IntArray(const std::vector<int>& v, std::vector<py::ssize_t> shape = {}) {
  if (shape.empty()) shape = {static_cast<py::ssize_t>(v.size())};
  py::array_t<int> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A CSV table as {column: array}.
py::dict Columns(const efish::CsvTable& t) {
  py::dict d;
  for (std::size_t c = 0; c < t.columns().size(); ++c) {
    std::vector<double> v(t.rows());
    for (std::size_t r = 0; r < t.rows(); ++r) v[r] = t.at(r, c);
    d[py::str(t.columns()[c])] = Array(v);
  }
  return d;
}

std::vector<double> Values(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                           const char* name, py::ssize_t size) {
  if (a.ndim() != 1 || (size >= 0 && a.shape(0) != size))
    throw efish::InputError(std::string(name) + ": expected a 1-D array of " +
                            (size >= 0 ? std::to_string(size) : std::string("n")) +
                            " numbers, got shape " +
                            py::str(py::make_tuple(a.request().shape)).cast<std::string>());
  std::vector<double> v(a.data(), a.data() + a.shape(0));
  for (double x : v) {
    if (!std::isfinite(x)) throw efish::InputError(std::string(name) + ": expected finite numbers");
  }
  return v;
}

// The mesh of the last solve as arrays.
py::dict MeshOf(const efish::electric::ElectricModel& model) {
  py::dict d;
  if (const auto* m2 = dynamic_cast<const efish::electric::Bem2dModel*>(&model)) {
    const efish::bem::Mesh& mesh = m2->last_mesh();
    std::vector<double> seg;
    std::vector<int> boundary, electrode;
    for (const auto& e : mesh.elements) {
      seg.insert(seg.end(), {e.a.x(), e.a.y(), e.b.x(), e.b.y()});
      boundary.push_back(e.boundary);
      electrode.push_back(e.bc.electrode);
    }
    const auto n = static_cast<py::ssize_t>(mesh.elements.size());
    d["segments_m"] = Array(seg, {n, 2, 2});
    d["boundary"] = IntArray(boundary);
    d["electrode"] = IntArray(electrode);
    py::list names;
    for (const auto& b : mesh.boundaries) names.append(b.name);
    d["boundary_names"] = names;
  } else if (const auto* m3 = dynamic_cast<const efish::electric::Bem3dModel*>(&model)) {
    const efish::bem3d::Mesh& mesh = m3->last_mesh();
    std::vector<double> vertices;
    for (const auto& p : mesh.vertices) vertices.insert(vertices.end(), {p.x(), p.y(), p.z()});
    std::vector<int> tri, boundary, electrode;
    for (const auto& t : mesh.triangles) {
      tri.insert(tri.end(), t.v.begin(), t.v.end());
      boundary.push_back(t.boundary);
      electrode.push_back(t.bc.electrode);
    }
    d["vertices_m"] = Array(vertices, {static_cast<py::ssize_t>(mesh.vertices.size()), 3});
    d["triangles"] = IntArray(tri, {static_cast<py::ssize_t>(mesh.triangles.size()), 3});
    d["boundary"] = IntArray(boundary);
    d["electrode"] = IntArray(electrode);
    py::list names;
    for (const auto& b : mesh.boundaries) names.append(b.name);
    d["boundary_names"] = names;
  }
  return d;
}

// The floating-base chain of a scenario's robot (docs/dynamics.md), with a state built from
// arrays: q, qd [rad, rad/s], the head's twist v0 (head coordinates, [angular; linear]), its
// position [m] and orientation (unit quaternion w, x, y, z).
class Dynamics {
 public:
  explicit Dynamics(const Scenario& s)
      : model_(efish::model::AmphiBotChain(efish::scenario::RobotGeometryOf(s),
                                           s.water.density_kg_m3)),
        data_(model_) {}

  int joints() const { return model_.joints(); }

  py::dict Forward(const py::array_t<double>& q, const py::array_t<double>& qd,
                   const py::array_t<double>& tau, const py::object& v0, const py::object& position,
                   const py::object& orientation) {
    const efish::dynamics::State s = StateOf(q, qd, v0, position, orientation);
    const std::vector<double> t = Values(tau, "tau", joints());
    efish::dynamics::ForwardDynamics(
        model_, s, Eigen::Map<const Eigen::VectorXd>(t.data(), joints()), {}, data_);
    py::dict d;
    d["a0"] = Array(std::vector<double>(data_.a0.data(), data_.a0.data() + 6));
    d["qdd"] = Array(std::vector<double>(data_.qdd.data(), data_.qdd.data() + joints()));
    return d;
  }

  py::dict Inverse(const py::array_t<double>& q, const py::array_t<double>& qd,
                   const py::array_t<double>& qdd, const py::object& v0, const py::object& position,
                   const py::object& orientation) {
    const efish::dynamics::State s = StateOf(q, qd, v0, position, orientation);
    const std::vector<double> a = Values(qdd, "qdd", joints());
    efish::dynamics::Vec6 a0;
    Eigen::VectorXd tau;
    efish::dynamics::InverseDynamics(
        model_, s, Eigen::Map<const Eigen::VectorXd>(a.data(), joints()), {}, data_, a0, tau);
    py::dict d;
    d["a0"] = Array(std::vector<double>(a0.data(), a0.data() + 6));
    d["tau"] = Array(std::vector<double>(tau.data(), tau.data() + joints()));
    return d;
  }

  py::array_t<double> MassMatrix(const py::array_t<double>& q) {
    const efish::dynamics::State s = StateOf(q, py::none(), py::none(), py::none(), py::none());
    const Eigen::MatrixXd h = efish::dynamics::MassMatrix(model_, s, data_);
    const auto n = static_cast<py::ssize_t>(h.rows());
    py::array_t<double> a({n, n});
    for (py::ssize_t i = 0; i < n; ++i)
      for (py::ssize_t j = 0; j < n; ++j) a.mutable_at(i, j) = h(i, j);
    return a;
  }

  double KineticEnergy(const py::array_t<double>& q, const py::array_t<double>& qd,
                       const py::object& v0) {
    const efish::dynamics::State s = StateOf(q, qd, v0, py::none(), py::none());
    return efish::dynamics::KineticEnergy(model_, s, data_);
  }

 private:
  efish::dynamics::State StateOf(const py::array_t<double>& q, const py::object& qd,
                                 const py::object& v0, const py::object& position,
                                 const py::object& orientation) const {
    efish::dynamics::State s = efish::dynamics::State::Zero(model_);
    const std::vector<double> qv = Values(q, "q", joints());
    s.q = Eigen::Map<const Eigen::VectorXd>(qv.data(), joints());
    if (!qd.is_none()) {
      const std::vector<double> v = Values(qd.cast<py::array_t<double>>(), "qd", joints());
      s.qd = Eigen::Map<const Eigen::VectorXd>(v.data(), joints());
    }
    if (!v0.is_none()) {
      const std::vector<double> v = Values(v0.cast<py::array_t<double>>(), "v0", 6);
      s.v0 = Eigen::Map<const efish::dynamics::Vec6>(v.data());
    }
    if (!position.is_none()) {
      const std::vector<double> v = Values(position.cast<py::array_t<double>>(), "position", 3);
      s.position = efish::Vec3(v[0], v[1], v[2]);
    }
    if (!orientation.is_none()) {
      const std::vector<double> v =
          Values(orientation.cast<py::array_t<double>>(), "orientation", 4);
      const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
      if (std::abs(norm - 1.0) > 1e-9)
        throw efish::InputError("orientation: expected a unit quaternion (w, x, y, z), norm " +
                                std::to_string(norm));
      s.orientation = Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
    }
    return s;
  }

  efish::dynamics::Model model_;
  efish::dynamics::Data data_;
};

}  // namespace

PYBIND11_MODULE(_efish, m) {
  m.doc() = "efish: the compiled calls behind the efish package (see help(efish))";
  static py::exception<efish::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const efish::InputError& e) {
      input_error(e.what());
    }
  });

  py::class_<Scenario>(m, "Scenario", "A parsed, validated scenario (docs/scenario.md)")
      .def_property_readonly("name", [](const Scenario& s) { return s.name; })
      .def("yaml", &efish::scenario::ScenarioToYaml,
           "The resolved scenario as YAML (every default visible)")
      .def("__repr__", [](const Scenario& s) { return "<efish.Scenario '" + s.name + "'>"; });

  m.def(
      "load_scenario",
      [](const std::string& path, const std::vector<std::string>& set) {
        return efish::scenario::LoadScenario(path, set);
      },
      py::arg("path"), py::arg("set") = std::vector<std::string>{});
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& source, const std::vector<std::string>& set) {
        return efish::scenario::ParseScenario(text, source, set);
      },
      py::arg("text"), py::arg("source") = "<string>", py::arg("set") = std::vector<std::string>{});

  m.def(
      "run",
      [](const Scenario& s, bool progress) {
        efish::scenario::CheckModelKeys(s, s.name);  // as efish run
        efish::sim::SimulationResult r;
        nlohmann::json estimate;
        bool interrupted = false;
        {
          py::gil_scoped_release release;
          efish::sim::Simulator sim(s);
          efish::Progress line("efish run " + s.name, s.simulation.duration_s,
                               progress && efish::Progress::StderrIsTerminal());
          // Ctrl-C: Python's handler only runs with the GIL, so the loop asks for it at most
          // every 0.1 s of wall time before a tick; a KeyboardInterrupt stops the run there.
          auto asked = std::chrono::steady_clock::now();
          r = sim.Run([&](double t) { line.Update(t); },
                      [&] {
                        const auto now = std::chrono::steady_clock::now();
                        if (now - asked < std::chrono::milliseconds(100)) return false;
                        asked = now;
                        py::gil_scoped_acquire acquire;
                        return interrupted = PyErr_CheckSignals() != 0;
                      });
          if (!interrupted) estimate = efish::studies::CurrentsErrorEstimateJson(s);
        }
        if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt
        py::dict d;
        d["summary_json"] = efish::studies::RunSummaryJson(s, r, estimate).dump();
        d["timeseries"] = Columns(r.series);
        return d;
      },
      py::arg("scenario"), py::arg("progress") = false);

  m.def(
      "currents",
      [](const Scenario& s, const std::vector<double>& field, double field_z) {
        std::unique_ptr<efish::studies::CurrentsSolve> solve;
        std::optional<efish::CsvTable> grid;
        if (!field.empty() && field.size() != 6)
          throw efish::InputError("field: expected (x0, x1, nx, y0, y1, ny)");
        efish::scenario::CheckStartBody(
            s, s.name);  // as efish currents: the body's place, with its key
        efish::scenario::CheckModelKeys(s, s.name);
        {
          py::gil_scoped_release release;
          solve = std::make_unique<efish::studies::CurrentsSolve>(
              efish::studies::SolveCurrents(s, s.name));
          if (!field.empty()) {
            const int nx = static_cast<int>(field[2]), ny = static_cast<int>(field[5]);
            if (!(field[1] > field[0]) || !(field[4] > field[3]) || nx < 2 || ny < 2 || nx > 2000 ||
                ny > 2000 || nx != field[2] || ny != field[5])
              throw efish::InputError(
                  "field: expected x1 > x0, y1 > y0 and 2 <= nx, ny <= 2000 (integers)");
            const double z = efish::scenario::FieldPlaneHeightOf(s, field_z);
            grid = efish::studies::FieldOnGrid(*solve->model, {field[0], field[1] - field[0], nx},
                                               {field[3], field[4] - field[3], ny}, z);
          }
        }
        py::dict d;
        d["report_json"] = solve->report.dump();
        d["mesh"] = MeshOf(*solve->model);
        if (grid) d["field"] = Columns(*grid);
        return d;
      },
      py::arg("scenario"), py::arg("field") = std::vector<double>{},
      py::arg("field_z") = std::nan(""));

  py::class_<Dynamics>(m, "Dynamics", "The robot's floating-base chain (docs/dynamics.md)")
      .def(py::init<const Scenario&>(), py::arg("scenario"))
      .def_property_readonly("joints", &Dynamics::joints)
      .def("forward", &Dynamics::Forward, py::arg("q"), py::arg("qd"), py::arg("tau"),
           py::arg("v0") = py::none(), py::arg("position") = py::none(),
           py::arg("orientation") = py::none())
      .def("inverse", &Dynamics::Inverse, py::arg("q"), py::arg("qd"), py::arg("qdd"),
           py::arg("v0") = py::none(), py::arg("position") = py::none(),
           py::arg("orientation") = py::none())
      .def("mass_matrix", &Dynamics::MassMatrix, py::arg("q"))
      .def("kinetic_energy", &Dynamics::KineticEnergy, py::arg("q"), py::arg("qd"),
           py::arg("v0") = py::none());

  m.def(
      "convergence",
      [](const std::string& what, bool quick) {
        py::gil_scoped_release release;
        return efish::validation::RunConvergenceReport(what, quick).json.dump();
      },
      py::arg("what"), py::arg("quick") = false);

  m.def(
      "calibrate",
      [](const std::string& data_path, const std::string& config_path) {
        py::gil_scoped_release release;
        const auto cfg = config_path.empty()
                             ? efish::calibration::CalibrationConfig{}
                             : efish::calibration::CalibrationConfig::Load(config_path);
        const auto data = efish::calibration::LoadLabData(data_path);
        const auto c = efish::calibration::Calibrate(data, cfg);
        return efish::calibration::ToJson(c.result, data, c.laws).dump();
      },
      py::arg("data"), py::arg("config") = "");
}
