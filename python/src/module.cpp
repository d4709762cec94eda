// biodyn's Python bindings (issue 16): the C++ extension `biodyn._biodyn`
// under the package python/biodyn (whose __init__.py adds the dict forms of
// schedules and problems and the study wrapper). Thin over the C++ API:
// every check that the CLI makes is the runtime's, so messages are the same
// one lines; biodyn::Error becomes biodyn.Error (a ValueError). Nothing a
// Python caller passes reaches C++ unchecked: shapes, types, names and
// finiteness are checked here first. Long work (simulate, eval_many,
// optimize, studies) runs with the GIL released; a Python input callable
// takes it back for each call.
//
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <ctime>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/load_model.hpp"
#include "biodyn/model.hpp"
#include "biodyn/optimal_control.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/schedule_file.hpp"
#include "biodyn/simulate.hpp"
#include "biodyn/replay.hpp"
#include "biodyn/analysis/study.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace biodyn::python {
namespace {

using Array = py::array_t<double, py::array::c_style>;

// ---------------------------------------------------------------------------
// Arguments from Python, checked.

std::string type_name(py::handle h) { return py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>(); }

double number(py::handle h, const std::string& what) {
  if (PyBool_Check(h.ptr()) || !(PyFloat_Check(h.ptr()) || PyLong_Check(h.ptr()) || PyObject_HasAttrString(h.ptr(), "__float__")) ||
      PyUnicode_Check(h.ptr()))
    throw Error(what + ": expected a number, got " + type_name(h));
  const double v = PyFloat_AsDouble(h.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw Error(what + ": expected a number, got " + type_name(h));
  }
  if (!std::isfinite(v)) throw Error(what + ": expected a finite number, got " + std::to_string(v));
  return v;
}

std::string text(py::handle h, const std::string& what) {
  if (!PyUnicode_Check(h.ptr())) throw Error(what + ": expected a string, got " + type_name(h));
  return h.cast<std::string>();
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// An array of doubles from any sequence or array (a copy when its type or
// layout differ); Error for what NumPy cannot read as numbers.
Array as_array(py::handle h, const std::string& what) {
  if (PyUnicode_Check(h.ptr()) || PyBytes_Check(h.ptr()) || PyDict_Check(h.ptr()))
    throw Error(what + ": expected numbers (a sequence or an array), got " + type_name(h));
  Array a = Array::ensure(h);
  if (!a) {
    PyErr_Clear();
    throw Error(what + ": expected numbers (a sequence or an array), got " + type_name(h));
  }
  return a;
}

void check_finite(const double* v, py::ssize_t n, const std::string& what) {
  for (py::ssize_t k = 0; k < n; ++k)
    if (!std::isfinite(v[k]))
      throw Error(what + ": expected finite numbers, got " + std::to_string(v[k]) + " at index " + std::to_string(k));
}

// What a vector argument holds: the independent coordinates or their rates
// (ni values) or the inputs (nu values).
enum class Kind { kQ, kQd, kU };

std::string names_text(const Model& model, Kind kind) {
  const ModelInfo& info = model.info();
  std::string list;
  if (kind == Kind::kU) {
    for (int j = 0; j < info.num_inputs; ++j) list += (j ? ", " : "") + std::string(info.inputs[j].name);
  } else {
    for (int k = 0; k < info.num_independent; ++k)
      list += (k ? ", " : "") + std::string(info.coordinates[info.independent_index[k]].name);
  }
  return list.empty() ? "none" : list;
}

Eigen::VectorXd default_vector(const Model& model, Kind kind) {
  const ModelInfo& info = model.info();
  if (kind == Kind::kU) return Eigen::VectorXd::Zero(info.num_inputs);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(info.num_independent);
  if (kind == Kind::kQ)
    for (int k = 0; k < info.num_independent; ++k) v[k] = info.coordinates[info.independent_index[k]].guess;
  return v;
}

// None: the default (reference configuration, at rest, zero inputs); a dict
// by name (others keep their default); or an array in model order.
Eigen::VectorXd vector_arg(const Model& model, py::handle h, Kind kind, const std::string& what) {
  Eigen::VectorXd v = default_vector(model, kind);
  if (h.is_none()) return v;
  if (PyDict_Check(h.ptr())) {
    for (auto item : py::reinterpret_borrow<py::dict>(h)) {
      const std::string name = text(item.first, what + " key");
      const int k = kind == Kind::kU ? model.input_index(name) : model.independent_position(name);
      v[k] = number(item.second, what + "[" + quote(name) + "]");
    }
    return v;
  }
  const Array a = as_array(h, what);
  const auto n = static_cast<py::ssize_t>(v.size());
  if (!((a.ndim() == 1 && a.shape(0) == n) || (a.ndim() == 0 && n == 1)))
    throw Error(what + ": expected " + std::to_string(n) + " value(s) (" + names_text(model, kind) + "), got shape " +
                shape_text(a));
  check_finite(a.data(), n, what);
  for (py::ssize_t k = 0; k < n; ++k) v[k] = a.data()[k];
  return v;
}

// Rows of a 2-D argument of eval_many: (N, n), or (N,) when n is 1; None
// gives N rows of the default.
Eigen::MatrixXd rows_arg(const Model& model, py::handle h, Kind kind, const std::string& what, py::ssize_t rows) {
  const Eigen::VectorXd d = default_vector(model, kind);
  const auto n = static_cast<py::ssize_t>(d.size());
  Eigen::MatrixXd out(n, rows < 0 ? 0 : rows);  // one column per row of the argument
  if (h.is_none()) {
    for (py::ssize_t r = 0; r < rows; ++r) out.col(r) = d;
    return out;
  }
  const Array a = as_array(h, what);
  const bool ok = (a.ndim() == 2 && a.shape(1) == n) || (a.ndim() == 1 && n == 1);
  if (!ok || (rows >= 0 && a.shape(0) != rows))
    throw Error(what + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : std::string("N")) + ", " +
                std::to_string(n) + ") (" + names_text(model, kind) + "), got shape " + shape_text(a));
  check_finite(a.data(), a.size(), what);
  out.resize(n, a.shape(0));
  for (py::ssize_t r = 0; r < a.shape(0); ++r)
    for (py::ssize_t k = 0; k < n; ++k) out(k, r) = a.data()[r * n + k];
  return out;
}

// ---------------------------------------------------------------------------
// Arrays to Python (copies).

Array vector_out(const Eigen::Ref<const Eigen::VectorXd>& v) {
  Array a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

Array matrix_out(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  Array a({m.rows(), m.cols()});
  double* p = a.mutable_data();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) *p++ = m(i, j);
  return a;
}

template <typename Item>
py::list names(const Item* items, int n) {
  py::list out;
  for (int k = 0; k < n; ++k) out.append(items[k].name);
  return out;
}

py::list named_list(const NamedInfo* items, int n) {
  py::list out;
  for (int k = 0; k < n; ++k) out.append(py::dict("name"_a = items[k].name, "unit"_a = items[k].unit, "doc"_a = items[k].doc));
  return out;
}

// ---------------------------------------------------------------------------
// The model.

// A Model with an evaluation workspace of its own (used with the GIL held).
struct PyModel {
  Model model;
  std::shared_ptr<Data> scratch;
  explicit PyModel(Model m) : model(std::move(m)) {}
  Data& data() {
    if (!scratch) scratch = std::make_shared<Data>(model);
    return *scratch;
  }
};

Model configured(const std::string& name, py::handle preset, py::handle parameters) {
  Model model(find_model(name));
  if (!preset.is_none()) {
    std::vector<std::string> list;
    if (PyUnicode_Check(preset.ptr())) {
      const std::string s = preset.cast<std::string>();
      for (size_t start = 0; start <= s.size();) {  // "recumbent,seed_compatible", applied in order
        const size_t comma = s.find(',', start);
        list.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (PyList_Check(preset.ptr()) || PyTuple_Check(preset.ptr())) {
      for (auto item : preset) list.push_back(text(item, "preset"));
    } else {
      throw Error("preset: expected a preset name or a list of names, got " + type_name(preset));
    }
    for (const auto& p : list) model = model.with_preset(p);
  }
  if (!parameters.is_none()) {
    if (!PyDict_Check(parameters.ptr()))
      throw Error("parameters: expected a dict of parameter names and values (SI), got " + type_name(parameters));
    std::vector<std::pair<std::string, double>> values;
    for (auto item : py::reinterpret_borrow<py::dict>(parameters)) {
      const std::string name = text(item.first, "parameters key");
      model.parameter_index(name);  // an unknown name: Error listing the parameters
      values.emplace_back(name, number(item.second, "parameters[" + quote(name) + "]"));
    }
    model = model.with_parameters(values);
  }
  return model;
}

void assemble_state(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                    const Eigen::VectorXd& u) {
  biodyn::assemble_state(model, data, {q.data(), static_cast<size_t>(q.size())}, {qd.data(), static_cast<size_t>(qd.size())});
  data.u = u;
}

// One evaluation, as `biodyn eval`: the loops closed from the reference
// configuration, forward dynamics, G, energies, outputs, residual.
double evaluate(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                const Eigen::VectorXd& u) {
  assemble_state(model, data, q, qd, u);
  forward_dynamics(model, data);
  compute_g_matrix(model, data);
  compute_energy(model, data);
  compute_outputs(model, data);
  return constraint_residual(model, data);
}

// The result of eval: what Data holds, copied into one buffer (one
// allocation), as NumPy arrays on access.
struct EvalResult {
  enum Part { kQ, kQd, kQdd, kU, kReducedForcing, kEnergy, kOutputs, kReducedMass, kReducedInput, kG, kVelocityMap, kParts };
  const ModelInfo* info = nullptr;
  std::vector<double> values;
  double constraint_residual = 0;

  // Rows and columns of a part (a vector: rows x 1), in the order above.
  std::pair<int, int> shape(int part) const {
    const int nq = info->num_coordinates, ni = info->num_independent, nu = info->num_inputs;
    switch (part) {
      case kQ: case kQd: case kQdd: return {nq, 1};
      case kU: return {nu, 1};
      case kReducedForcing: return {ni, 1};
      case kEnergy: return {2 * info->num_segments + 3, 1};
      case kOutputs: return {info->num_outputs, 1};
      case kReducedMass: return {ni, ni};
      case kReducedInput: case kG: return {ni, nu};
      default: return {info->num_dependent, ni};
    }
  }
  const double* at(int part) const {
    size_t offset = 0;
    for (int k = 0; k < part; ++k) offset += static_cast<size_t>(shape(k).first) * shape(k).second;
    return values.data() + offset;
  }
  Eigen::Map<const Eigen::MatrixXd> matrix(int part) const { return {at(part), shape(part).first, shape(part).second}; }
  Eigen::Map<const Eigen::VectorXd> vector(int part) const { return {at(part), shape(part).first}; }

  void fill(const ModelInfo& model, const Data& d) {
    info = &model;
    size_t total = 0;
    for (int k = 0; k < kParts; ++k) total += static_cast<size_t>(shape(k).first) * shape(k).second;
    size_t held = 0;  // what Data holds: the same sizes, checked (never written past the buffer)
    for (const Eigen::VectorXd* v : {&d.q, &d.qd, &d.qdd, &d.u, &d.reduced_forcing, &d.energy, &d.outputs}) held += v->size();
    for (const Eigen::MatrixXd* m : {&d.reduced_mass_matrix, &d.reduced_input_matrix, &d.g_matrix, &d.velocity_map})
      held += m->size();
    if (held != total) throw Error(std::string(model.name) + ": the evaluation's sizes do not match the model's");
    values.resize(total);
    double* p = values.data();
    for (const Eigen::VectorXd* v : {&d.q, &d.qd, &d.qdd, &d.u, &d.reduced_forcing, &d.energy, &d.outputs})
      p = std::copy(v->data(), v->data() + v->size(), p);
    for (const Eigen::MatrixXd* m : {&d.reduced_mass_matrix, &d.reduced_input_matrix, &d.g_matrix, &d.velocity_map})
      p = std::copy(m->data(), m->data() + m->size(), p);
  }
};

py::dict energy_dict(const ModelInfo& info, const Eigen::Ref<const Eigen::VectorXd>& e) {
  const int ns = info.num_segments;
  py::dict segments;
  for (int s = 0; s < ns; ++s) segments[info.segments[s].name] = py::dict("kinetic"_a = e[s], "potential"_a = e[ns + s]);
  return py::dict("kinetic"_a = e[2 * ns], "potential"_a = e[2 * ns + 1], "total"_a = e[2 * ns + 2],
                  "segments"_a = segments);
}

py::dict outputs_dict(const ModelInfo& info, const Eigen::Ref<const Eigen::VectorXd>& y) {
  py::dict out;
  for (int k = 0; k < info.num_outputs; ++k) out[info.outputs[k].name] = y[k];
  return out;
}

// ---------------------------------------------------------------------------
// Inputs of a simulation.

// The one place the schedule-file reader (the runtime's) is called.
ScheduledInputs read_schedule(const std::string& path, const Model& model) { return biodyn::read_schedule_file(path, model); }

// u(t, q, qd) from a Python callable: q, qd are the full coordinates and
// rates (model order); it returns nu numbers or a dict by input name. The
// first Python exception stops the run and is raised again afterwards.
class PythonInputs : public InputSchedule {
 public:
  explicit PythonInputs(py::object f) : f_(std::move(f)) {}
  void evaluate(double t, const Model& model, const Data& data, double* u) const override {
    // After a Python exception the integration is stopping: CVODE may still
    // retry the step (many times, with smaller steps); Python is not called.
    if (failed_) throw Error("the input callable raised an exception");
    py::gil_scoped_acquire gil;
    try {
      py::object r = f_(t, vector_out(data.q), vector_out(data.qd));
      const Eigen::VectorXd v = vector_arg(model, r, Kind::kU, "the inputs returned by the callable");
      std::copy(v.data(), v.data() + v.size(), u);
    } catch (py::error_already_set& e) {
      if (!raised_) raised_ = e;
      failed_ = true;
      throw Error("the input callable raised " + std::string(e.what()));
    }
  }
  void raise_if_failed() const {
    if (raised_) throw *raised_;
  }

 private:
  py::object f_;
  mutable std::optional<py::error_already_set> raised_;
  mutable std::atomic<bool> failed_{false};
};

std::vector<Event> until_events(const Model& model, py::handle until) {
  std::vector<Event> events;
  if (until.is_none()) return events;
  if (!PyDict_Check(until.ptr()))
    throw Error("until: expected a dict of coordinate or output names and values (SI), got " + type_name(until));
  const ModelInfo& info = model.info();
  for (auto item : py::reinterpret_borrow<py::dict>(until)) {
    Event e;
    e.name = text(item.first, "until key");
    e.value = number(item.second, "until[" + quote(e.name) + "]");
    e.source = Event::Source::kOutput;
    for (int i = 0; i < info.num_coordinates; ++i)
      if (e.name == info.coordinates[i].name) e.source = Event::Source::kCoordinate, e.index = i;
    if (e.source == Event::Source::kOutput) e.index = model.output_index(e.name);  // Error listing the outputs
    events.push_back(e);
  }
  return events;
}

// Rows collected during a run.
struct Rows {
  std::vector<double> t, q, qd, qdd, u, energy, work, outputs, residual;
};

Array rows_out(const std::vector<double>& v, size_t rows, int cols) {
  Array a({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}
Array column_out(const std::vector<double>& v, size_t rows, int cols, int col) {
  Array a(static_cast<py::ssize_t>(rows));
  for (size_t r = 0; r < rows; ++r) a.mutable_data()[r] = v[r * cols + col];
  return a;
}

py::object simulate(PyModel& self, py::handle t_end_arg, py::handle until, py::handle q0, py::handle qd0,
                    py::handle inputs_arg, py::handle interval_arg, double rtol, double atol, double max_step,
                    double max_rows) {
  const Model& model = self.model;
  const ModelInfo& info = model.info();
  const std::vector<Event> events = until_events(model, until);
  const double t_end = t_end_arg.is_none() ? 0.0 : number(t_end_arg, "t_end");
  if (!t_end_arg.is_none() && !(t_end > 0)) throw Error("t_end must be positive, got " + std::to_string(t_end));
  if (t_end_arg.is_none() && events.empty()) throw Error("give t_end (s) or until={NAME: VALUE}");
  const double horizon = t_end > 0 ? t_end : 10.0;  // as the CLI: until alone stops after 10 s
  const double interval = number(interval_arg, "interval");
  if (!(interval >= 0)) throw Error("interval must be >= 0 (0: every integrator step), got " + std::to_string(interval));
  if (!(max_rows >= 1)) throw Error("max_rows must be >= 1");
  if (interval > 0 && horizon / interval + 1 > max_rows)
    throw Error("a run to t = " + std::to_string(horizon) + " s at interval " + std::to_string(interval) +
                " s would give over max_rows = " + std::to_string(static_cast<long>(max_rows)) + " rows");
  const Eigen::VectorXd q = vector_arg(model, q0, Kind::kQ, "q0");
  const Eigen::VectorXd qd = vector_arg(model, qd0, Kind::kQd, "qd0");

  // Inputs: constants (an array in model order; none: zero), a schedule
  // file (a path; the package turns a dict into one) or a callable.
  std::unique_ptr<InputSchedule> inputs;
  const PythonInputs* callable = nullptr;
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(info.num_inputs);
  if (PyUnicode_Check(inputs_arg.ptr()) || py::isinstance(inputs_arg, py::module_::import("os").attr("PathLike"))) {
    inputs = std::make_unique<ScheduledInputs>(
        read_schedule(py::str(py::module_::import("os").attr("fspath")(inputs_arg)).cast<std::string>(), model));
  } else if (!inputs_arg.is_none() && PyCallable_Check(inputs_arg.ptr())) {
    auto p = std::make_unique<PythonInputs>(py::reinterpret_borrow<py::object>(inputs_arg));
    callable = p.get();
    inputs = std::move(p);
  } else {
    u0 = vector_arg(model, inputs_arg, Kind::kU, "inputs");
    inputs = std::make_unique<ConstantInputs>(u0);
  }
  SimulationOptions options;
  options.rtol = rtol, options.atol = atol, options.max_step = max_step;
  Data start(model);
  assemble_state(model, start, q, qd, u0);

  Rows rows;
  const int nq = info.num_coordinates, nu = info.num_inputs, ny = info.num_outputs, ns = info.num_segments;
  std::string failure;
  std::unique_ptr<Simulator> sim;
  {
    py::gil_scoped_release release;
    try {
      sim = std::make_unique<Simulator>(model, *inputs, options);
      sim->set_events(events);
      sim->data() = start;
      sim->reset_from_data(0.0);
      sim->run(horizon, interval, [&](double t, Data& data) {
        if (static_cast<double>(rows.t.size()) + 1 > max_rows)
          throw Error("at t = " + std::to_string(t) + " s: over max_rows = " + std::to_string(static_cast<long>(max_rows)) +
                      " rows");
        compute_energy(model, data);
        compute_outputs(model, data);
        rows.t.push_back(t);
        rows.q.insert(rows.q.end(), data.q.data(), data.q.data() + nq);
        rows.qd.insert(rows.qd.end(), data.qd.data(), data.qd.data() + nq);
        rows.qdd.insert(rows.qdd.end(), data.qdd.data(), data.qdd.data() + nq);
        rows.u.insert(rows.u.end(), data.u.data(), data.u.data() + nu);
        for (int k = 0; k < 3; ++k) rows.energy.push_back(data.energy[2 * ns + k]);
        rows.work.push_back(sim->work());
        rows.outputs.insert(rows.outputs.end(), data.outputs.data(), data.outputs.data() + ny);
        rows.residual.push_back(constraint_residual(model, data));
      });
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  if (callable) callable->raise_if_failed();
  if (!failure.empty()) throw Error(failure);

  const size_t n = rows.t.size();
  py::dict outputs;
  for (int k = 0; k < ny; ++k) outputs[info.outputs[k].name] = column_out(rows.outputs, n, ny, k);
  py::list fired;
  for (const auto& f : sim->fired()) fired.append(py::dict("event"_a = sim->events()[f.event].name, "time"_a = f.t));
  Array time(static_cast<py::ssize_t>(n));
  std::copy(rows.t.begin(), rows.t.end(), time.mutable_data());
  Array work(static_cast<py::ssize_t>(n)), residual(static_cast<py::ssize_t>(n));
  std::copy(rows.work.begin(), rows.work.end(), work.mutable_data());
  std::copy(rows.residual.begin(), rows.residual.end(), residual.mutable_data());
  return py::dict("model"_a = info.name, "t_end"_a = sim->time(), "events"_a = fired,
                  "coordinates"_a = names(info.coordinates, nq), "inputs"_a = names(info.inputs, nu), "time"_a = time,
                  "q"_a = rows_out(rows.q, n, nq), "qd"_a = rows_out(rows.qd, n, nq), "qdd"_a = rows_out(rows.qdd, n, nq),
                  "u"_a = rows_out(rows.u, n, nu),
                  "energy"_a = py::dict("kinetic"_a = column_out(rows.energy, n, 3, 0),
                                        "potential"_a = column_out(rows.energy, n, 3, 1),
                                        "total"_a = column_out(rows.energy, n, 3, 2)),
                  "work"_a = work, "outputs"_a = outputs, "constraint_residual"_a = residual, "steps"_a = sim->steps(),
                  "rhs_evaluations"_a = sim->rhs_evaluations());
}

// ---------------------------------------------------------------------------
// eval_many: the loop of eval in C++, the GIL released.

py::dict eval_many(const PyModel& self, py::handle qs, py::handle qds, py::handle us) {
  const Model& model = self.model;
  const ModelInfo& info = model.info();
  const Eigen::MatrixXd Q = rows_arg(model, qs, Kind::kQ, "Q", -1);
  const py::ssize_t n = Q.cols();
  const Eigen::MatrixXd QD = rows_arg(model, qds, Kind::kQd, "QD", n);
  const Eigen::MatrixXd U = rows_arg(model, us, Kind::kU, "U", n);
  const int nq = info.num_coordinates, ni = info.num_independent, nd = info.num_dependent, nu = info.num_inputs,
            ny = info.num_outputs, ns = info.num_segments;
  Array q({n, py::ssize_t(nq)}), qd({n, py::ssize_t(nq)}), qdd({n, py::ssize_t(nq)}), u({n, py::ssize_t(nu)});
  Array mr({n, py::ssize_t(ni), py::ssize_t(ni)}), fr({n, py::ssize_t(ni)}), br({n, py::ssize_t(ni), py::ssize_t(nu)}),
      g({n, py::ssize_t(ni), py::ssize_t(nu)}), a({n, py::ssize_t(nd), py::ssize_t(ni)});
  Array kinetic(n), potential(n), total(n), residual(n), y({n, py::ssize_t(ny)});
  double *pq = q.mutable_data(), *pqd = qd.mutable_data(), *pqdd = qdd.mutable_data(), *pu = u.mutable_data(),
         *pmr = mr.mutable_data(), *pfr = fr.mutable_data(), *pbr = br.mutable_data(), *pg = g.mutable_data(),
         *pa = a.mutable_data(), *pk = kinetic.mutable_data(), *pv = potential.mutable_data(),
         *pt = total.mutable_data(), *pres = residual.mutable_data(), *py_ = y.mutable_data();
  auto put = [](double*& p, const auto& m) {  // row-major, no temporaries
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) *p++ = m(i, j);
  };
  std::string failure;
  {
    py::gil_scoped_release release;
    Data data(model);
    Eigen::VectorXd qi(ni), qdi(ni), ui(nu);
    for (py::ssize_t r = 0; r < n; ++r) {
      try {
        qi = Q.col(r), qdi = QD.col(r), ui = U.col(r);
        pres[r] = evaluate(model, data, qi, qdi, ui);
      } catch (const std::exception& e) {
        failure = "row " + std::to_string(r) + ": " + e.what();
        break;
      }
      put(pq, data.q.transpose()), put(pqd, data.qd.transpose()), put(pqdd, data.qdd.transpose());
      put(pu, data.u.transpose()), put(pmr, data.reduced_mass_matrix), put(pfr, data.reduced_forcing.transpose());
      put(pbr, data.reduced_input_matrix), put(pg, data.g_matrix), put(pa, data.velocity_map);
      put(py_, data.outputs.transpose());
      pk[r] = data.energy[2 * ns], pv[r] = data.energy[2 * ns + 1], pt[r] = data.energy[2 * ns + 2];
    }
  }
  if (!failure.empty()) throw Error(failure);
  py::dict outputs;
  for (int k = 0; k < ny; ++k) outputs[info.outputs[k].name] = y[py::make_tuple(py::slice(0, n, 1), k)];
  return py::dict("model"_a = info.name, "q"_a = q, "qd"_a = qd, "qdd"_a = qdd, "u"_a = u, "reduced_mass_matrix"_a = mr,
                  "reduced_forcing"_a = fr, "reduced_input_matrix"_a = br, "g_matrix"_a = g, "velocity_map"_a = a,
                  "energy"_a = py::dict("kinetic"_a = kinetic, "potential"_a = potential, "total"_a = total),
                  "outputs"_a = outputs, "constraint_residual"_a = residual);
}

// ---------------------------------------------------------------------------
// optimize: a problem file (the package writes a dict into one), solved,
// re-simulated as `biodyn optimize` does.

py::dict optimize(const std::string& path, py::handle intervals) {
  ProblemFile file = read_problem_file(path, [&](std::string_view n) -> const ModelInfo& {
    return find_model(biodyn::model_near(std::string(n), path));
  });
  if (!intervals.is_none()) {
    const double k = number(intervals, "intervals");
    if (k < 2 || k != std::floor(k) || k > 100000)
      throw Error("intervals must be a whole number from 2 to 100000, got " + std::to_string(k));
    file.problem.intervals = static_cast<int>(k);
  }
  OptimalControlSolution s;
  biodyn::Replay r;
  {
    py::gil_scoped_release release;
    s = solve(file.model, file.problem);
    r = biodyn::replay(file.model, s);
  }
  const ModelInfo& info = file.model.info();
  py::dict outputs;
  const Eigen::MatrixXd y = s.outputs;
  for (int k = 0; k < info.num_outputs; ++k) outputs[info.outputs[k].name] = vector_out(y.col(k));
  Array time(static_cast<py::ssize_t>(s.times.size()));
  std::copy(s.times.begin(), s.times.end(), time.mutable_data());
  py::dict out("model"_a = info.name, "status"_a = s.status, "converged"_a = s.converged, "objective"_a = s.objective,
               "final_time"_a = s.duration, "iterations"_a = s.iterations, "solve_time"_a = s.solve_seconds,
               "max_constraint_violation"_a = s.max_constraint_violation, "intervals"_a = file.problem.intervals,
               "coordinates"_a = names(info.coordinates, info.num_coordinates),
               "inputs"_a = names(info.inputs, info.num_inputs), "time"_a = time, "q"_a = matrix_out(s.q),
               "qd"_a = matrix_out(s.qd), "qdd"_a = matrix_out(s.qdd), "u"_a = matrix_out(s.u), "outputs"_a = outputs);
  if (r.failure.empty()) {
    out["max_state_error"] = std::max(r.coordinate_error, r.rate_error);
    out["max_coordinate_error"] = r.coordinate_error;
    out["max_rate_error"] = r.rate_error;
  } else {
    out["resimulation_failure"] = r.failure;
  }
  return out;
}

// ---------------------------------------------------------------------------
// Studies: run into a folder; the package reads the summary and the tables.

std::string run_study(py::handle name_arg, const std::string& dir, py::handle preset, py::handle parameters,
                      py::handle model, py::handle options, bool quiet) {
  const std::string name = text(name_arg, "study");
  const studies::Study& study = studies::find_study(name);
  studies::StudyArgs args;
  args.results_dir = dir;
  args.quiet = quiet;
  if (!preset.is_none()) {
    if (PyList_Check(preset.ptr()) || PyTuple_Check(preset.ptr())) {
      for (auto item : preset) args.preset += (args.preset.empty() ? "" : ",") + text(item, "preset");
    } else {
      args.preset = text(preset, "preset");
    }
  }
  if (!parameters.is_none()) {
    if (!PyDict_Check(parameters.ptr()))
      throw Error("parameters: expected a dict of parameter names and values (SI), got " + type_name(parameters));
    for (auto item : py::reinterpret_borrow<py::dict>(parameters)) {
      const std::string key = text(item.first, "parameters key");
      args.parameters.emplace_back(key, number(item.second, "parameters[" + quote(key) + "]"));
    }
  }
  if (!model.is_none()) args.model = text(model, "model");
  for (auto item : py::reinterpret_borrow<py::dict>(options)) {
    const std::string key = text(item.first, "option");
    args.options[key] = number(item.second, name + " option " + quote(key));
  }
  py::gil_scoped_release release;
  return studies::run_study(study, args);
}

// The C++ side of the eval benchmark (bench/python_bench.py): seconds per
// call of what Model.eval runs, timed in C++ over `repeats` calls (CPU time).
double cpp_eval_seconds(PyModel& self, py::handle q, py::handle qd, py::handle u, int repeats) {
  const Eigen::VectorXd vq = vector_arg(self.model, q, Kind::kQ, "q"), vqd = vector_arg(self.model, qd, Kind::kQd, "qd"),
                        vu = vector_arg(self.model, u, Kind::kU, "u");
  Data& data = self.data();
  // CPU time of the process, as the benchmark's Python side (time.process_time).
  const auto cpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double start = cpu();
  double sink = 0;
  for (int k = 0; k < repeats; ++k) sink += evaluate(self.model, data, vq, vqd, vu);
  const double seconds = cpu() - start;
  return sink >= 0 ? seconds / repeats : seconds;
}

}  // namespace
}  // namespace biodyn::python

PYBIND11_MODULE(_biodyn, m) {
  using namespace biodyn;
  using namespace biodyn::python;
  m.doc() = "biodyn's C++ core; use the package biodyn";
  // biodyn.Error: every biodyn::Error (FileError too), with its one line.
  static py::exception<Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  m.def("models", [] {
    py::list out;
    for (const auto* info : registered_models()) out.append(py::dict("model"_a = info->name, "description"_a = info->description));
    return out;
  }, "The built-in models: a list of {'model': name, 'description': text}.");

  py::class_<EvalResult>(m, "EvalResult", "One evaluation (Model.eval): full state, reduced dynamics, energies, outputs.")
      .def_property_readonly("model", [](const EvalResult& r) { return r.info->name; })
      .def_property_readonly("coordinates", [](const EvalResult& r) { return names(r.info->coordinates, r.info->num_coordinates); })
      .def_property_readonly("inputs", [](const EvalResult& r) { return names(r.info->inputs, r.info->num_inputs); })
      .def_property_readonly("q", [](const EvalResult& r) { return vector_out(r.vector(EvalResult::kQ)); })
      .def_property_readonly("qd", [](const EvalResult& r) { return vector_out(r.vector(EvalResult::kQd)); })
      .def_property_readonly("qdd", [](const EvalResult& r) { return vector_out(r.vector(EvalResult::kQdd)); })
      .def_property_readonly("u", [](const EvalResult& r) { return vector_out(r.vector(EvalResult::kU)); })
      .def_property_readonly("reduced_mass_matrix", [](const EvalResult& r) { return matrix_out(r.matrix(EvalResult::kReducedMass)); })
      .def_property_readonly("reduced_forcing", [](const EvalResult& r) { return vector_out(r.vector(EvalResult::kReducedForcing)); })
      .def_property_readonly("reduced_input_matrix", [](const EvalResult& r) { return matrix_out(r.matrix(EvalResult::kReducedInput)); })
      .def_property_readonly("g_matrix", [](const EvalResult& r) { return matrix_out(r.matrix(EvalResult::kG)); })
      .def_property_readonly("velocity_map", [](const EvalResult& r) { return matrix_out(r.matrix(EvalResult::kVelocityMap)); })
      .def_property_readonly("energy", [](const EvalResult& r) { return energy_dict(*r.info, r.vector(EvalResult::kEnergy)); })
      .def_property_readonly("outputs", [](const EvalResult& r) { return outputs_dict(*r.info, r.vector(EvalResult::kOutputs)); })
      .def_readonly("constraint_residual", &EvalResult::constraint_residual)
      .def("__repr__", [](const EvalResult& r) { return "<biodyn.EvalResult of " + std::string(r.info->name) + ">"; });

  py::class_<PyModel>(m, "Model", "A model with its parameter values (biodyn.Model(name, preset=..., parameters=...)).")
      .def(py::init([](py::handle name, py::handle preset, py::handle parameters) {
             return PyModel(configured(text(name, "model"), preset, parameters));
           }),
           "name"_a, "preset"_a = py::none(), "parameters"_a = py::none(),
           "A built-in model by name, or a model file (a path ending in .yaml), with presets (a name, 'a,b' or a list, "
           "applied in order) and parameter values by name (SI) applied.")
      .def_property_readonly("name", [](const PyModel& s) { return s.model.name(); })
      .def_property_readonly("description", [](const PyModel& s) { return s.model.info().description; })
      .def_property_readonly("coordinates", [](const PyModel& s) {
        const ModelInfo& info = s.model.info();
        py::list out;
        for (int i = 0; i < info.num_coordinates; ++i) {
          const auto& c = info.coordinates[i];
          out.append(py::dict("name"_a = c.name, "unit"_a = c.unit, "doc"_a = c.doc, "independent"_a = c.independent,
                              "reference"_a = c.guess));
        }
        return out;
      })
      .def_property_readonly("independent", [](const PyModel& s) {
        const ModelInfo& info = s.model.info();
        py::list out;
        for (int k = 0; k < info.num_independent; ++k) out.append(info.coordinates[info.independent_index[k]].name);
        return out;
      })
      .def_property_readonly("parameters", [](const PyModel& s) {
        const ModelInfo& info = s.model.info();
        py::list out;
        for (int i = 0; i < info.num_parameters; ++i) {
          const auto& p = info.parameters[i];
          out.append(py::dict("name"_a = p.name, "unit"_a = p.unit, "doc"_a = p.doc, "value"_a = s.model.parameters()[i],
                              "default"_a = p.default_value));
        }
        return out;
      })
      .def_property_readonly("inputs", [](const PyModel& s) { return named_list(s.model.info().inputs, s.model.num_inputs()); })
      .def_property_readonly("outputs", [](const PyModel& s) { return named_list(s.model.info().outputs, s.model.num_outputs()); })
      .def_property_readonly("segments", [](const PyModel& s) { return named_list(s.model.info().segments, s.model.num_segments()); })
      .def_property_readonly("presets", [](const PyModel& s) {
        const ModelInfo& info = s.model.info();
        py::list out;
        for (int k = 0; k < info.num_presets; ++k) out.append(py::dict("name"_a = info.presets[k].name, "doc"_a = info.presets[k].doc));
        return out;
      })
      .def("eval", [](PyModel& s, py::handle q, py::handle qd, py::handle u) {
             const Eigen::VectorXd vq = vector_arg(s.model, q, Kind::kQ, "q"), vqd = vector_arg(s.model, qd, Kind::kQd, "qd"),
                                   vu = vector_arg(s.model, u, Kind::kU, "u");
             Data& d = s.data();
             EvalResult r;
             r.constraint_residual = evaluate(s.model, d, vq, vqd, vu);
             r.fill(s.model.info(), d);
             return r;
           },
           "q"_a = py::none(), "qd"_a = py::none(), "u"_a = py::none(),
           "Evaluates at the independent coordinates q, rates qd and inputs u (dicts by name or arrays in model order; "
           "omitted: reference configuration, at rest, zero), the loops closed from the reference configuration.")
      .def("_eval_many", &eval_many, "Q"_a, "QD"_a = py::none(), "U"_a = py::none())
      .def("_simulate", &simulate, "t_end"_a, "until"_a, "q0"_a, "qd0"_a, "inputs"_a, "interval"_a, "rtol"_a, "atol"_a,
           "max_step"_a, "max_rows"_a)
      .def("_cpp_eval_seconds", &cpp_eval_seconds, "q"_a, "qd"_a, "u"_a, "repeats"_a)
      .def("__repr__", [](const PyModel& s) {
        const std::string changed = s.model.changed_parameters();
        return "<biodyn.Model " + std::string(s.model.name()) + (changed.empty() ? "" : " (" + changed + ")") + ">";
      });

  m.def("_optimize", &optimize, "path"_a, "intervals"_a = py::none());
  m.def("_run_study", &run_study, "name"_a, "dir"_a, "preset"_a, "parameters"_a, "model"_a, "options"_a, "quiet"_a);
  m.def("studies", [] {
    py::list out;
    for (const auto& s : studies::all_studies())
      out.append(py::dict("study"_a = s.name, "doc"_a = s.doc, "model"_a = s.model, "options"_a = s.options));
    return out;
  }, "The studies: a list of {'study', 'doc', 'model', 'options'}.");
}
