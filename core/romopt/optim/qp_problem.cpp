#include "romopt/optim/qp_problem.h"

#include <cmath>
#include <sstream>

namespace romopt::optim {

void QpProblem::resize(int n, int m_eq, int m_in) {
  H.setZero(n, n);
  g.setZero(n);
  A_eq.setZero(m_eq, n);
  b_eq.setZero(m_eq);
  C.setZero(m_in, n);
  l_in.setConstant(m_in, -kQpInfinity);
  u_in.setConstant(m_in, kQpInfinity);
  lx.setConstant(n, -kQpInfinity);
  ux.setConstant(n, kQpInfinity);
}

namespace {

std::string size_msg(const char* what, Eigen::Index got, const char* dim, Eigen::Index want) {
  std::ostringstream os;
  os << what << " has " << got << ", expected " << dim << " = " << want;
  return os.str();
}

// First non-finite entry (or NaN only when allow_inf) of a matrix, as "NAME(i,j) is NaN".
template <class M>
std::string bad_entry(const char* name, const M& m, bool allow_inf, bool is_vector) {
  // Fast vectorized path (this runs on every solve); the loop below only locates the entry.
  // A finite sum proves every entry finite (inf − inf and NaN propagate); an overflowing sum of
  // finite entries just falls through to the exact loop.
  if (allow_inf ? !m.hasNaN() : std::isfinite(m.sum())) return {};
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      if (std::isnan(v) || (!allow_inf && std::isinf(v))) {
        std::ostringstream os;
        os << name << "(" << i;
        if (!is_vector) os << "," << j;
        os << ") is " << (std::isnan(v) ? "NaN" : "infinite");
        return os.str();
      }
    }
  return {};
}

}  // namespace

std::string QpProblem::check() const {
  const Eigen::Index n = g.size();
  if (H.rows() != n || H.cols() != n) {
    std::ostringstream os;
    os << "H is " << H.rows() << "x" << H.cols() << ", expected n x n with n = g.size() = " << n;
    return os.str();
  }
  if (A_eq.rows() != 0 && A_eq.cols() != n) return size_msg("A_eq: columns", A_eq.cols(), "n", n);
  if (b_eq.size() != A_eq.rows()) return size_msg("b_eq: entries", b_eq.size(), "A_eq.rows()", A_eq.rows());
  if (C.rows() != 0 && C.cols() != n) return size_msg("C: columns", C.cols(), "n", n);
  if (l_in.size() != C.rows()) return size_msg("l_in: entries", l_in.size(), "C.rows()", C.rows());
  if (u_in.size() != C.rows()) return size_msg("u_in: entries", u_in.size(), "C.rows()", C.rows());
  if (lx.size() != 0 && lx.size() != n) return size_msg("lx: entries", lx.size(), "n (or 0)", n);
  if (ux.size() != 0 && ux.size() != n) return size_msg("ux: entries", ux.size(), "n (or 0)", n);
  if (lx.size() != ux.size()) return "lx and ux must both have n entries or both be empty";
  std::string s;
  if (!(s = bad_entry("H", H, false, false)).empty()) return s;
  if (!(s = bad_entry("g", g, false, true)).empty()) return s;
  if (!(s = bad_entry("A_eq", A_eq, false, false)).empty()) return s;
  if (!(s = bad_entry("b_eq", b_eq, false, true)).empty()) return s;
  if (!(s = bad_entry("C", C, false, false)).empty()) return s;
  if (!(s = bad_entry("l_in", l_in, true, true)).empty()) return s;
  if (!(s = bad_entry("u_in", u_in, true, true)).empty()) return s;
  if (!(s = bad_entry("lx", lx, true, true)).empty()) return s;
  if (!(s = bad_entry("ux", ux, true, true)).empty()) return s;
  auto wrong_inf = [](const char* name, const Eigen::VectorXd& v, double bad) -> std::string {
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (v[i] == bad) {
        std::ostringstream os;
        os << name << "(" << i << ") is " << (bad > 0 ? "+" : "-") << "infinity";
        return os.str();
      }
    return {};
  };
  if (!(s = wrong_inf("l_in", l_in, kQpInfinity)).empty()) return s;
  if (!(s = wrong_inf("u_in", u_in, -kQpInfinity)).empty()) return s;
  if (!(s = wrong_inf("lx", lx, kQpInfinity)).empty()) return s;
  if (!(s = wrong_inf("ux", ux, -kQpInfinity)).empty()) return s;
  return {};
}

double QpProblem::objective(const Eigen::VectorXd& x) const {
  return 0.5 * x.dot(H * x) + g.dot(x);
}

}  // namespace romopt::optim
