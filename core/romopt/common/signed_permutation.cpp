#include "romopt/common/signed_permutation.h"

#include <cassert>

#include "romopt/common/error.h"

namespace romopt {

Eigen::VectorXd SignedPermutation::apply(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  assert(x.size() == size());
  Eigen::VectorXd y(size());
  for (int i = 0; i < size(); ++i) y[i] = sign[i] * x[index[i]];
  return y;
}

Eigen::MatrixXd SignedPermutation::matrix() const {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(size(), size());
  for (int i = 0; i < size(); ++i) P(i, index[i]) = sign[i];
  return P;
}

bool SignedPermutation::is_involution() const {
  for (int i = 0; i < size(); ++i) {
    const int j = index[i];
    if (j < 0 || j >= size() || index[j] != i || sign[i] * sign[j] != 1.0) return false;
  }
  return true;
}

void SignedPermutation::check(const std::string& where) const {
  if (sign.size() != index.size())
    throw InputError(where, "signed permutation has " + std::to_string(index.size()) + " indices but " +
                                std::to_string(sign.size()) + " signs");
  std::vector<char> seen(index.size(), 0);
  for (std::size_t i = 0; i < index.size(); ++i) {
    if (index[i] < 0 || index[i] >= size() || seen[index[i]])
      throw InputError(where + "/index/" + std::to_string(i), "is not a permutation of 0..n-1");
    seen[index[i]] = 1;
    if (sign[i] != 1.0 && sign[i] != -1.0) throw InputError(where + "/sign/" + std::to_string(i), "must be +1 or -1");
  }
}

}  // namespace romopt
