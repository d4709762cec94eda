#include "biodyn/sparse.hpp"

#include <Eigen/SPQRSupport>
#include <Eigen/Sparse>
#include <algorithm>
#include <cstring>

#include <cholmod.h>
#include <klu.h>

#include "biodyn/error.hpp"

namespace biodyn {

// ----- KLU ------------------------------------------------------------------

struct SparseLu::Impl {
  Pattern pattern;
  klu_common common;
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
  std::vector<double> values;

  Impl() { klu_defaults(&common); }
  ~Impl() {
    if (numeric) klu_free_numeric(&numeric, &common);
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
};

SparseLu::SparseLu() : impl_(std::make_unique<Impl>()) {}
SparseLu::~SparseLu() = default;
SparseLu::SparseLu(const SparseLu&) : impl_(std::make_unique<Impl>()) {}
SparseLu& SparseLu::operator=(const SparseLu&) {
  impl_ = std::make_unique<Impl>();
  return *this;
}

void SparseLu::analyze(const Pattern& pattern) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.pattern = pattern;
  m.values.resize(pattern.nnz());
  m.symbolic = klu_analyze(pattern.cols, m.pattern.column_start.data(), m.pattern.row_index.data(), &m.common);
  if (!m.symbolic) throw Error("KLU: the symbolic analysis failed (status " + std::to_string(m.common.status) + ")");
}

bool SparseLu::analyzed() const { return impl_->symbolic != nullptr; }

bool SparseLu::factorize(const double* values) {
  Impl& m = *impl_;
  std::copy(values, values + m.pattern.nnz(), m.values.begin());
  int* p = m.pattern.column_start.data();
  int* i = m.pattern.row_index.data();
  if (m.numeric && klu_refactor(p, i, m.values.data(), m.symbolic, m.numeric, &m.common) &&
      klu_rcond(m.symbolic, m.numeric, &m.common) && m.common.rcond > 1e-12)
    return true;
  // First factorisation, or the old pivot order went bad: pivot afresh.
  if (m.numeric) klu_free_numeric(&m.numeric, &m.common);
  m.numeric = klu_factor(p, i, m.values.data(), m.symbolic, &m.common);
  if (!m.numeric) {
    // A singular matrix is an answer (false); anything else (out of memory, an invalid pattern) is not.
    if (m.common.status == KLU_SINGULAR) return false;
    throw Error("KLU: the factorisation failed (status " + std::to_string(m.common.status) + ")");
  }
  if (!klu_rcond(m.symbolic, m.numeric, &m.common))
    throw Error("KLU: the condition estimate failed (status " + std::to_string(m.common.status) + ")");
  return m.common.status == KLU_OK && m.common.rcond > 0;
}

void SparseLu::solve(double* b) const {
  Impl& m = *impl_;
  if (!m.numeric) throw Error("KLU: solve before a successful factorisation");
  if (!klu_solve(m.symbolic, m.numeric, m.pattern.cols, 1, b, &m.common))
    throw Error("KLU: the solve failed (status " + std::to_string(m.common.status) + ")");
}

double SparseLu::rcond() const { return impl_->common.rcond; }

// ----- CHOLMOD --------------------------------------------------------------

struct SparseLlt::Impl {
  cholmod_common common;
  cholmod_sparse* a = nullptr;
  cholmod_factor* factor = nullptr;
  cholmod_dense *b = nullptr, *x = nullptr, *y = nullptr, *e = nullptr;
  std::vector<int> upper;  // pattern positions of the upper triangle, in a's order
  int n = 0;

  Impl() {
    cholmod_start(&common);
    common.print = 0;
    common.error_handler = nullptr;
    // LL^T also for simplicial factors (the default there is LDL^T, which
    // does not fail on an indefinite matrix): a failure means "not positive
    // definite", as with Eigen's LLT.
    common.final_ll = 1;
  }
  ~Impl() {
    for (cholmod_dense** d : {&b, &x, &y, &e})
      if (*d) cholmod_free_dense(d, &common);
    if (factor) cholmod_free_factor(&factor, &common);
    if (a) cholmod_free_sparse(&a, &common);
    cholmod_finish(&common);
  }
};

SparseLlt::SparseLlt() : impl_(std::make_unique<Impl>()) {}
SparseLlt::~SparseLlt() = default;
SparseLlt::SparseLlt(const SparseLlt&) : impl_(std::make_unique<Impl>()) {}
SparseLlt& SparseLlt::operator=(const SparseLlt&) {
  impl_ = std::make_unique<Impl>();
  return *this;
}

void SparseLlt::analyze(const Pattern& pattern) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.n = pattern.cols;
  for (int j = 0; j < pattern.cols; ++j)
    for (int k = pattern.column_start[j]; k < pattern.column_start[j + 1]; ++k)
      if (pattern.row_index[k] <= j) m.upper.push_back(k);
  m.a = cholmod_allocate_sparse(m.n, m.n, m.upper.size(), 1, 1, 1, CHOLMOD_REAL, &m.common);
  if (!m.a) throw Error("CHOLMOD: cannot allocate the matrix (status " + std::to_string(m.common.status) + ")");
  int* p = static_cast<int*>(m.a->p);
  int* i = static_cast<int*>(m.a->i);
  size_t at = 0;
  for (int j = 0; j < m.n; ++j) {
    p[j] = static_cast<int>(at);
    for (int k = pattern.column_start[j]; k < pattern.column_start[j + 1]; ++k)
      if (pattern.row_index[k] <= j) i[at++] = pattern.row_index[k];
  }
  p[m.n] = static_cast<int>(at);
  std::fill_n(static_cast<double*>(m.a->x), at, 0.0);
  m.factor = cholmod_analyze(m.a, &m.common);
  m.b = cholmod_allocate_dense(m.n, 1, m.n, CHOLMOD_REAL, &m.common);
  if (!m.factor || !m.b) throw Error("CHOLMOD: the symbolic analysis failed (status " + std::to_string(m.common.status) + ")");
}

bool SparseLlt::analyzed() const { return impl_->factor != nullptr; }

bool SparseLlt::factorize(const double* values) {
  Impl& m = *impl_;
  double* x = static_cast<double*>(m.a->x);
  for (size_t k = 0; k < m.upper.size(); ++k) x[k] = values[m.upper[k]];
  // Not positive definite is an answer (false, status CHOLMOD_NOT_POSDEF); a failed call is not.
  if (!cholmod_factorize(m.a, m.factor, &m.common) ||
      (m.common.status != CHOLMOD_OK && m.common.status != CHOLMOD_NOT_POSDEF))
    throw Error("CHOLMOD: the factorisation failed (status " + std::to_string(m.common.status) + ")");
  return m.common.status == CHOLMOD_OK && m.factor->minor == static_cast<size_t>(m.n);
}

void SparseLlt::solve(const double* b, double* x) {
  Impl& m = *impl_;
  std::memcpy(m.b->x, b, sizeof(double) * m.n);
  // cholmod_solve2 reuses x, y and e once allocated: no allocation after the first call.
  if (!cholmod_solve2(CHOLMOD_A, m.factor, m.b, nullptr, &m.x, nullptr, &m.y, &m.e, &m.common) || !m.x)
    throw Error("CHOLMOD: the solve failed (status " + std::to_string(m.common.status) + ")");
  std::memcpy(x, m.x->x, sizeof(double) * m.n);
}

// ----- SPQR -----------------------------------------------------------------

int sparse_rank(const Eigen::MatrixXd& a, double tolerance) {
  if (a.size() == 0) return 0;
  Eigen::SparseMatrix<double> s = a.sparseView(1.0, 0.0);
  s.makeCompressed();
  Eigen::SPQR<Eigen::SparseMatrix<double>> qr;
  if (tolerance >= 0) qr.setPivotThreshold(tolerance);
  qr.compute(s);
  if (qr.info() != Eigen::Success) throw Error("SPQR: the QR factorisation failed");
  return static_cast<int>(qr.rank());
}

}  // namespace biodyn
