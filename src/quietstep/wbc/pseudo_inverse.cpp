#include <Eigen/SVD>

#include "quietstep/wbc/wbic.h"

namespace quietstep::wbc {

MatX pseudoInverse(const MatX& M, double tolerance) {
  if (M.size() == 0) return MatX::Zero(M.cols(), M.rows());
  Eigen::JacobiSVD<MatX> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const VecX& s = svd.singularValues();
  const double cutoff = tolerance * (s.size() > 0 ? s[0] : 0.0);
  VecX s_inv = VecX::Zero(s.size());
  for (int i = 0; i < s.size(); ++i) {
    if (s[i] > cutoff && s[i] > 0.0) s_inv[i] = 1.0 / s[i];
  }
  return svd.matrixV() * s_inv.asDiagonal() * svd.matrixU().transpose();
}

MatX dynamicallyConsistentInverse(const MatX& J, const MatX& A_inv, double tolerance) {
  const MatX A_inv_Jt = A_inv * J.transpose();
  return A_inv_Jt * pseudoInverse(J * A_inv_Jt, tolerance);
}

}  // namespace quietstep::wbc
