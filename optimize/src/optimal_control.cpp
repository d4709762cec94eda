#include "biodyn/optimal_control.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"
#include "transcription.hpp"

namespace biodyn {

double Table::at(double t) const {
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const size_t k = std::upper_bound(times.begin(), times.end(), t) - times.begin() - 1;
  return values[k] + (t - times[k]) / (times[k + 1] - times[k]) * (values[k + 1] - values[k]);
}

std::string variable_name(const Model& model, const PointVariable& v) {
  const ModelInfo& info = model.info();
  switch (v.kind) {
    case PointVariable::Kind::kCoordinate: return info.coordinates[v.index].name;
    case PointVariable::Kind::kRate: return std::string(info.coordinates[v.index].name) + "'";
    case PointVariable::Kind::kInput: return info.inputs[v.index].name;
  }
  return "";
}

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void check_bounds(const std::string& what, const Bounds& b) {
  if (std::isnan(b.lower) || std::isnan(b.upper) || b.lower > b.upper)
    throw Error(what + ": lower bound " + number(b.lower) + " is above the upper bound " + number(b.upper));
}

}  // namespace

void validate(const Model& model, const OptimalControlProblem& p) {
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nu = info.num_inputs;
  if (p.intervals < 2) throw Error("intervals must be at least 2, got " + std::to_string(p.intervals));
  if (!(p.duration > 0)) throw Error("duration must be > 0 s, got " + number(p.duration));
  if (p.free_duration) {
    check_bounds("duration", p.duration_bounds);
    if (!(p.duration_bounds.lower > 0)) throw Error("the lower bound of a free duration must be > 0 s");
  }
  auto sized = [&](const std::vector<Bounds>& b, size_t n, const char* what) {
    if (!b.empty() && b.size() != n)
      throw Error(std::string(what) + " bounds: " + std::to_string(b.size()) + " given, expected " + std::to_string(n));
  };
  sized(p.coordinate_bounds, nq, "coordinate");
  sized(p.rate_bounds, nq, "rate");
  sized(p.input_bounds, nu, "input");
  for (size_t k = 0; k < p.coordinate_bounds.size(); ++k) check_bounds(info.coordinates[k].name, p.coordinate_bounds[k]);
  for (size_t k = 0; k < p.rate_bounds.size(); ++k)
    check_bounds(std::string(info.coordinates[k].name) + "'", p.rate_bounds[k]);
  for (size_t k = 0; k < p.input_bounds.size(); ++k) check_bounds(info.inputs[k].name, p.input_bounds[k]);
  auto check_variable = [&](const PointVariable& v, const std::string& where) {
    const int n = v.kind == PointVariable::Kind::kInput ? nu : nq;
    if (v.index < 0 || v.index >= n) throw Error(where + ": variable index " + std::to_string(v.index) + " out of range");
    if (v.kind == PointVariable::Kind::kRate && !info.coordinates[v.index].independent)
      throw Error(where + ": " + variable_name(model, v) +
                  " is the rate of a dependent coordinate, which follows from the independent rates; "
                  "give conditions on independent rates");
  };
  for (const auto& c : p.initial) check_variable(c.variable, "initial");
  for (const auto& c : p.final) check_variable(c.variable, "final");
  for (const auto& c : p.periodic) {
    check_variable(c.variable, "periodic");
    // A periodic condition contradicts fixed values at both ends unless they
    // differ by the offset.
    for (const auto& a : p.initial)
      for (const auto& b : p.final)
        if (a.variable.kind == c.variable.kind && a.variable.index == c.variable.index &&
            b.variable.kind == c.variable.kind && b.variable.index == c.variable.index &&
            std::abs(b.value - a.value - c.offset) > 1e-9 * std::max(1.0, std::abs(c.offset)))
          throw Error("periodic " + variable_name(model, c.variable) + ": initial " + number(a.value) + " and final " +
                      number(b.value) + " differ by " + number(b.value - a.value) + ", not by the offset " +
                      number(c.offset) + "; the problem is infeasible");
  }
  for (const auto& c : p.path) {
    if (c.output < 0 || c.output >= info.num_outputs) throw Error("path constraint: output index out of range");
    check_bounds(std::string("path constraint on ") + info.outputs[c.output].name, c.bounds);
  }
  if (!(p.activation_weight >= 0 && std::isfinite(p.activation_weight)))
    throw Error("activation weight must be finite and >= 0, got " + number(p.activation_weight));
  if (p.activation_weight > 0 && info.num_muscles == 0)
    throw Error(std::string("an activation effort needs a model with muscles; ") + info.name + " has none");
  if (p.activation_exponent != 2 && p.activation_exponent != 3)
    throw Error("activation exponent must be 2 or 3, got " + std::to_string(p.activation_exponent));
  if (p.effort_weights.size() != 0 && p.effort_weights.size() != nu)
    throw Error("effort weights: " + std::to_string(p.effort_weights.size()) + " given, expected " + std::to_string(nu));
  for (const auto& t : p.tracking) {
    if (t.output < 0 || t.output >= info.num_outputs) throw Error("tracking: output index out of range");
    const std::string what = std::string("tracking of ") + info.outputs[t.output].name;
    if (t.reference.times.size() < 2 || t.reference.times.size() != t.reference.values.size())
      throw Error(what + ": the reference table needs at least 2 rows of time and value");
    if (!std::is_sorted(t.reference.times.begin(), t.reference.times.end()))
      throw Error(what + ": the reference times must increase");
    if (p.free_duration && !t.reference.phase)
      throw Error(what + ": a reference over time needs a fixed duration; give it over phase (0..1) instead");
  }
  for (const auto& u : p.user_terms)
    if (!u.integrand) throw Error("user objective term '" + u.name + "' has no function");
  const auto& g = p.guess;
  for (const auto& c : g.columns) check_variable(c, "guess");
  if (!g.columns.empty()) {
    if (g.times.size() < 2) throw Error("guess: at least 2 rows are needed");
    if (!std::is_sorted(g.times.begin(), g.times.end())) throw Error("guess: times must increase");
    for (const auto& row : g.rows)
      if (row.size() != g.columns.size()) throw Error("guess: a row has the wrong number of values");
  }
  validate_solver_options(p);
}

void validate_solver_options(const OptimalControlProblem& p) {
  if (!(p.tolerance > 0) || !std::isfinite(p.tolerance))
    throw Error("tolerance must be a finite number > 0, got " + number(p.tolerance));
  if (p.max_iterations < 0 || p.max_iterations > OptimalControlProblem::kMaxIterations)
    throw Error("max_iterations must be from 0 to " + std::to_string(OptimalControlProblem::kMaxIterations) +
                ", got " + std::to_string(p.max_iterations));
  if (p.print_level < 0 || p.print_level > OptimalControlProblem::kMaxPrintLevel)
    throw Error("print_level must be from 0 to " + std::to_string(OptimalControlProblem::kMaxPrintLevel) + ", got " +
                std::to_string(p.print_level));
  if (p.mu_strategy != "monotone" && p.mu_strategy != "adaptive")
    throw Error("mu_strategy must be monotone or adaptive, got " + quote(p.mu_strategy));
  if (!(p.derivative_test_tolerance > 0 && p.derivative_test_tolerance < 1))
    throw Error("derivative_test_tolerance must be in (0, 1), got " + number(p.derivative_test_tolerance));
  if (!(p.derivative_test_perturbation > 0 && p.derivative_test_perturbation < 1))
    throw Error("derivative_test_perturbation must be in (0, 1), got " + number(p.derivative_test_perturbation));
  if (!p.derivative_test.empty() && p.derivative_test != "first-order" && p.derivative_test != "second-order")
    throw Error("derivative_test must be first-order or second-order, got " + quote(p.derivative_test));
}

namespace {

class Nlp : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  Nlp(detail::Transcription& t, const OptimalControlProblem& p) : t_(t), problem_(p), x_(t.initial_guess()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = t_.num_variables();
    m = t_.num_constraints();
    nnz_jac = t_.jacobian(x_.data(), false).nonzeros();
    nnz_h = t_.hessian(x_.data(), 1.0, std::vector<double>(m, 0.0).data(), false).nonzeros();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    t_.bounds(xl, xu, gl, gu);
    for (Index k = 0; k < t_.num_variables(); ++k) xl[k] = std::max(xl[k], -1e19), xu[k] = std::min(xu[k], 1e19);
    for (Index k = 0; k < t_.num_constraints(); ++k) gl[k] = std::max(gl[k], -1e19), gu[k] = std::min(gu[k], 1e19);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (init_z || init_lambda) return false;
    if (init_x) std::copy(x_.begin(), x_.begin() + n, x);
    return true;
  }
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x, Index, Number* x_scaling, bool& use_g, Index,
                              Number* g_scaling) override {
    obj_scaling = 1.0;
    use_x = use_g = problem_.scaling;
    if (problem_.scaling) t_.scaling(x_.data(), x_scaling, g_scaling);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = t_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    t_.objective_gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    t_.constraints(x, g);
    for (Index k = 0; k < t_.num_constraints(); ++k)
      if (!std::isfinite(g[k])) return false;
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols, Number* values) override {
    if (!values) {
      const auto& j = t_.jacobian(x_.data(), false);
      std::copy(j.rows().begin(), j.rows().end(), rows);
      std::copy(j.cols().begin(), j.cols().end(), cols);
      return true;
    }
    const auto& j = t_.jacobian(x, false);
    std::copy(j.values().begin(), j.values().begin() + nele, values);
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index m, const Number* lambda, bool, Index nele,
              Index* rows, Index* cols, Number* values) override {
    if (!values) {
      const auto& h = t_.hessian(x_.data(), 1.0, std::vector<double>(m, 0.0).data(), false);
      std::copy(h.rows().begin(), h.rows().end(), rows);
      std::copy(h.cols().begin(), h.cols().end(), cols);
      return true;
    }
    const auto& h = t_.hessian(x, sigma, lambda, false);
    std::copy(h.values().begin(), h.values().begin() + nele, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
    objective_ = obj;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj, Number inf_pr, Number, Number, Number,
                             Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    return !problem_.progress || problem_.progress(iter, obj, inf_pr);
  }

  const std::vector<double>& x() const { return x_; }
  double objective() const { return objective_; }
  int iterations() const { return iterations_; }

 private:
  detail::Transcription& t_;
  const OptimalControlProblem& problem_;
  std::vector<double> x_;
  double objective_ = 0;
  int iterations_ = 0;
};

std::string status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt_Error_" + std::to_string(static_cast<int>(s));
  }
}

}  // namespace

OptimalControlSolution solve(const Model& model, const OptimalControlProblem& problem) {
  detail::Transcription transcription(model, problem);
  Ipopt::SmartPtr<Nlp> nlp = new Nlp(transcription, problem);
  if (const double f0 = transcription.objective(nlp->x().data()); !std::isfinite(f0))
    throw Error("the objective is not finite (" + non_finite_text(f0) + ") at the initial guess");
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(true);
  validate_solver_options(problem);  // before Ipopt sees them: it would only complain and go on
  auto& o = *app->Options();
  // Every option is checked above; a refusal here is a bug, reported as such.
  const auto set = [](bool accepted, const char* name) {
    if (!accepted) throw Error(std::string("Ipopt refused its option ") + name);
  };
  set(o.SetIntegerValue("print_level", problem.print_level), "print_level");
  set(o.SetStringValue("sb", "yes"), "sb");
  set(o.SetNumericValue("tol", problem.tolerance), "tol");
  set(o.SetIntegerValue("max_iter", problem.max_iterations), "max_iter");
  set(o.SetStringValue("mu_strategy", problem.mu_strategy), "mu_strategy");
  set(o.SetStringValue("hessian_approximation", problem.exact_hessian ? "exact" : "limited-memory"),
      "hessian_approximation");
  set(o.SetStringValue("nlp_scaling_method", problem.scaling ? "user-scaling" : "none"), "nlp_scaling_method");
  std::string report_file;
  if (!problem.derivative_test.empty()) {
    set(o.SetStringValue("derivative_test", problem.derivative_test), "derivative_test");
    set(o.SetNumericValue("derivative_test_tol", problem.derivative_test_tolerance), "derivative_test_tol");
    set(o.SetNumericValue("derivative_test_perturbation", problem.derivative_test_perturbation),
        "derivative_test_perturbation");
    // At the guess, where the loops close.
    set(o.SetNumericValue("point_perturbation_radius", 0.0), "point_perturbation_radius");
    report_file = (std::filesystem::temp_directory_path() /
                   ("biodyn_derivative_test_" + std::to_string(::getpid()) + ".txt")).string();
    set(o.SetStringValue("output_file", report_file), "output_file");
    set(o.SetIntegerValue("file_print_level", 5), "file_print_level");
  }
  if (const auto status = app->Initialize(); status != Ipopt::Solve_Succeeded)
    throw Error("Ipopt could not be initialised (" + status_name(status) + ")");
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  OptimalControlSolution s = transcription.unpack(nlp->x().data());
  s.status = status_name(status);
  s.converged = status == Ipopt::Solve_Succeeded;
  s.objective = transcription.objective(nlp->x().data());
  s.iterations = nlp->iterations();
  if (!std::isfinite(s.objective))
    throw Error("Ipopt stopped (" + s.status + " after " + std::to_string(s.iterations) +
                " iterations) at a point where the objective is not finite (" + non_finite_text(s.objective) + ")");
  s.solve_seconds = seconds;
  s.solve_cpu_seconds = cpu_seconds;
  {
    std::vector<double> g(transcription.num_constraints()), gl(g.size()), gu(g.size());
    std::vector<double> xl(transcription.num_variables()), xu(xl.size());
    transcription.bounds(xl.data(), xu.data(), gl.data(), gu.data());
    transcription.constraints(nlp->x().data(), g.data());
    for (size_t k = 0; k < g.size(); ++k)
      s.max_constraint_violation = std::max({s.max_constraint_violation, gl[k] - g[k], g[k] - gu[k]});
  }
  if (!report_file.empty()) {
    std::ifstream in(report_file);
    std::string line;
    bool found = false;
    while (std::getline(in, line)) {
      // Flagged entries start with '*'; the summary gives their count.
      if (!line.empty() && line[0] == '*') s.derivative_report += line + "\n";
      int errors = 0;
      if (std::sscanf(line.c_str(), "Derivative checker detected %d error", &errors) == 1)
        s.derivative_errors += errors, found = true;
      if (line.find("No errors detected by derivative checker") != std::string::npos) found = true;
    }
    std::filesystem::remove(report_file);
    if (!found) throw Error("Ipopt's derivative checker did not report (" + report_file + ")");
  }
  return s;
}

OptimalControlProblem::Guess guess_from(const Model& model, const OptimalControlSolution& solution) {
  const ModelInfo& info = model.info();
  OptimalControlProblem::Guess g;
  g.phase = true;
  for (int k = 0; k < info.num_coordinates; ++k) g.columns.push_back({PointVariable::Kind::kCoordinate, k});
  for (int i = 0; i < info.num_independent; ++i)
    g.columns.push_back({PointVariable::Kind::kRate, info.independent_index[i]});
  for (int k = 0; k < info.num_inputs; ++k) g.columns.push_back({PointVariable::Kind::kInput, k});
  for (size_t p = 0; p < solution.times.size(); ++p) {
    g.times.push_back(solution.times[p] / solution.duration);
    std::vector<double> row;
    for (int k = 0; k < info.num_coordinates; ++k) row.push_back(solution.q(p, k));
    for (int i = 0; i < info.num_independent; ++i) row.push_back(solution.qd(p, info.independent_index[i]));
    for (int k = 0; k < info.num_inputs; ++k) row.push_back(solution.u(p, k));
    g.rows.push_back(std::move(row));
  }
  return g;
}

}  // namespace biodyn
