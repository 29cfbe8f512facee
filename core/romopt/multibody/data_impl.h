#pragma once
// Implementation of Data<S>'s constructor (included by data.h).

namespace romopt::multibody {

template <class S>
Data<S>::Data(const Model& model) : llt(model.nv) {
  const int nb = model.nbodies(), nv = model.nv;
  // Eigen::LLT leaves its status unset until the first compute(), and copying or moving a Data
  // reads it; factoring the identity makes a fresh Data's llt a defined (trivial) factorization.
  llt.compute(MatrixX<S>::Identity(nv, nv));
  oR.assign(nb, Matrix3<S>::Identity());
  op.assign(nb, Vector3<S>::Zero());
  J = Matrix6X<S>::Zero(6, nv);
  ov.assign(nb, Vector6<S>::Zero());
  oa.assign(nb, Vector6<S>::Zero());
  M = MatrixX<S>::Zero(nv, nv);
  tau = VectorX<S>::Zero(nv);
  nle = VectorX<S>::Zero(nv);
  ddq = VectorX<S>::Zero(nv);
  mc.assign(nb, S(0));
  hc.assign(nb, Vector3<S>::Zero());
  Ic.assign(nb, Matrix3<S>::Zero());
  f.assign(nb, Vector6<S>::Zero());
  com = Vector3<S>::Zero();
  Jcom = Matrix3X<S>::Zero(3, nv);
  Bc.assign(nb, Matrix6<S>::Zero());
  hm.assign(nb, Vector6<S>::Zero());
  dtau_dq = MatrixX<S>::Zero(nv, nv);
  dtau_dv = MatrixX<S>::Zero(nv, nv);
  ddq_dq = MatrixX<S>::Zero(nv, nv);
  ddq_dv = MatrixX<S>::Zero(nv, nv);
  ddq_dtau = MatrixX<S>::Zero(nv, nv);
  P = Matrix6X<S>::Zero(6, nv);
  Q = Matrix6X<S>::Zero(6, nv);
  colq = Matrix6X<S>::Zero(6, nv);
  colv = Matrix6X<S>::Zero(6, nv);
  Jtmp = Matrix3X<S>::Zero(3, nv);
}

}  // namespace romopt::multibody
