#include "model.hpp"

#include <cmath>
#include <sstream>

#include "numeric_eval.hpp"

namespace biodyn::gen {

std::string non_finite_message(double value) {
  std::ostringstream os;
  os << "the derived equations hold the constant " << value
     << ", which does not fit a double: numbers in the model file multiply beyond 1.8e308; use smaller units or "
        "parameters";
  return os.str();
}

std::vector<int> Model::independent() const {
  std::vector<int> out;
  for (size_t i = 0; i < coordinates.size(); ++i)
    if (coordinates[i].independent) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> Model::dependent() const {
  std::vector<int> out;
  for (size_t i = 0; i < coordinates.size(); ++i)
    if (!coordinates[i].independent) out.push_back(static_cast<int>(i));
  return out;
}

GiNaC::exmap Model::parameter_defaults() const {
  GiNaC::exmap values;
  for (const auto& p : parameters) values[p.symbol] = p.value;
  return values;
}

std::vector<Condition> Model::parameter_checks() const {
  std::vector<Condition> out;
  auto add = [&](const Segment& s, const GiNaC::ex& e, const char* what) {
    if (GiNaC::is_a<GiNaC::numeric>(e)) return;  // a constant, checked by the reader
    // The parameter's name when it is one (GiNaC's printed order of a sum or
    // product varies from run to run, and the emitted code must not).
    const std::string name = GiNaC::is_a<GiNaC::symbol>(e) ? " (" + GiNaC::ex_to<GiNaC::symbol>(e).get_name() + ")" : "";
    Condition c;
    c.name = "segment '" + s.name + "' " + what;
    c.doc = "segment '" + s.name + "' " + what + name + " must be positive";
    c.expr = e;
    c.where = s.where;
    out.push_back(c);
  };
  for (const auto& s : segments) {
    add(s, s.mass, "mass");
    if (!s.inertia.is_zero()) add(s, s.inertia, "inertia");
  }
  // Muscle values that depend on parameters (constants are checked by the reader).
  for (const auto& m : muscles) {
    auto positive = [&](const GiNaC::ex& e, const std::string& what, const std::string& must) {
      bool parametric = false;
      for (const auto& p : parameters) parametric = parametric || e.has(p.symbol);
      if (!parametric) return;
      Condition c;
      c.name = "muscle '" + m.name + "' " + what;
      c.doc = "muscle '" + m.name + "' " + what + " must " + must;
      c.expr = e;
      c.where = m.where;
      out.push_back(c);
    };
    positive(m.max_isometric_force, "max_isometric_force", "be positive");
    positive(m.optimal_fiber_length, "optimal_fiber_length", "be positive");
    positive(m.tendon_slack_length, "tendon_slack_length", "be positive");
    positive(GiNaC::cos(m.pennation_angle), "pennation_angle", "be below 90 deg");
    positive(m.max_contraction_velocity, "max_contraction_velocity", "be positive");
    positive(m.activation_time, "activation_time", "be positive");
    positive(m.deactivation_time, "deactivation_time", "be positive");
    positive(m.tendon_stiffness, "tendon_stiffness", "be positive");
  }
  out.insert(out.end(), checks.begin(), checks.end());
  return out;
}

std::optional<double> numeric_value(const GiNaC::ex& e, const GiNaC::exmap& values) {
  try {
    const GiNaC::ex v = GiNaC::evalf(e.subs(values));
    if (!GiNaC::is_a<GiNaC::numeric>(v)) return std::nullopt;
    const GiNaC::numeric n = GiNaC::ex_to<GiNaC::numeric>(v);
    if (!n.is_real()) return std::nullopt;
    const double d = n.to_double();
    if (!std::isfinite(d)) return std::nullopt;
    return d;
  } catch (const std::exception&) {  // division by zero and the like
    return std::nullopt;
  }
}

GiNaC::exmap reference_values(const Model& model) {
  GiNaC::exmap values = model.parameter_defaults();
  for (const auto& c : model.coordinates) values[c.q] = c.guess;
  return values;
}

LoopClosure close_loops(const Model& model, double tolerance, int max_iterations) {
  const auto dep = model.dependent();
  const size_t n = dep.size();
  LoopClosure out;
  out.values.resize(n);
  for (size_t j = 0; j < n; ++j) out.values[j] = model.coordinates[dep[j]].guess;
  GiNaC::matrix jacobian(n, n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) jacobian(i, j) = GiNaC::diff(model.constraints[i], model.coordinates[dep[j]].q);
  for (int iteration = 0; iteration <= max_iterations; ++iteration) {
    GiNaC::exmap values = reference_values(model);
    for (size_t j = 0; j < n; ++j) values[model.coordinates[dep[j]].q] = out.values[j];
    std::vector<double> residual(n);
    out.residual = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const auto v = numeric_value(model.constraints[i], values);
      if (!v) {
        out.message = "constraint " + std::to_string(i + 1) + " is not a real number there";
        return out;
      }
      residual[i] = *v;
      out.residual = std::max(out.residual, std::abs(*v));
    }
    if (out.residual <= tolerance) {
      out.converged = true;
      return out;
    }
    if (iteration == max_iterations) break;
    // Solve J dx = -r by Gaussian elimination with partial pivoting.
    std::vector<std::vector<double>> a(n, std::vector<double>(n + 1));
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        const auto v = numeric_value(jacobian(i, j), values);
        a[i][j] = v ? *v : NAN;
      }
      a[i][n] = -residual[i];
    }
    for (size_t k = 0; k < n; ++k) {
      size_t pivot = k;
      for (size_t i = k + 1; i < n; ++i)
        if (std::abs(a[i][k]) > std::abs(a[pivot][k])) pivot = i;
      if (!(std::abs(a[pivot][k]) > 1e-14)) {
        out.message = "the Jacobian in the dependent coordinates is singular there";
        return out;
      }
      std::swap(a[k], a[pivot]);
      for (size_t i = k + 1; i < n; ++i) {
        const double f = a[i][k] / a[k][k];
        for (size_t j = k; j <= n; ++j) a[i][j] -= f * a[k][j];
      }
    }
    for (size_t k = n; k-- > 0;) {
      double s = a[k][n];
      for (size_t j = k + 1; j < n; ++j) s -= a[k][j] * a[j][n];
      a[k][n] = s / a[k][k];
    }
    for (size_t j = 0; j < n; ++j) out.values[j] += a[j][n];
  }
  std::ostringstream os;
  os << "Newton did not converge in " << max_iterations << " steps";
  out.message = os.str();
  return out;
}

}  // namespace biodyn::gen
