#pragma once
// Outputs an operational-space controller tracks (paper §VII-B, Table II): y(q) with its Jacobian
// J (ẏ = J v) and the bias J̇v (ÿ = J v̇ + J̇v), evaluated from multibody::Data after
// forwardKinematics(q, v) and centerOfMass (OscState::update does both).
//
//   com (3)                    the centre of mass, world
//   point (3)                  a point fixed in a frame (the swing foot), world
//   orientation (3)            a frame's rotation; the error is log(R_d Rᵀ) (world axes) and ẏ, ÿ
//                              are the frame's world angular velocity and acceleration
//   joint (1)                  one joint coordinate (hip yaw, toe)
//   com_relative_point (3)     CoM − a point fixed in a frame (the ROM's y for the LIP-style
//                              embeddings: CoM relative to the stance foot)
#include <Eigen/Core>
#include <memory>
#include <string>

#include "romopt/multibody/data.h"
#include "romopt/multibody/model.h"

namespace romopt::control {

/// Values of an output at the current state.
struct OscOutputValue {
  Eigen::VectorXd y;      ///< position (orientation: unused, see R)
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< orientation outputs only
  Eigen::VectorXd ydot;   ///< J v
  Eigen::MatrixXd J;      ///< dim × nv
  Eigen::VectorXd Jdotv;  ///< dim
};

class OscOutput {
 public:
  virtual ~OscOutput() = default;
  virtual std::string name() const = 0;
  virtual int dim() const = 0;
  /// Fills `out` (sized by the caller's first call; no allocation afterwards). `data` holds
  /// forwardKinematics(q, v) and centerOfMass/centerOfMassJacobian of the current state.
  virtual void evaluate(const multibody::Model& model, multibody::Data<double>& data,
                        const Eigen::VectorXd& q, const Eigen::VectorXd& v, OscOutputValue& out) const = 0;
  /// Position error y_d − y (orientation: log(R_d Rᵀ); y_d holds the desired rotation as a
  /// quaternion (x, y, z, w)).
  virtual Eigen::VectorXd error(const Eigen::VectorXd& y_desired, const OscOutputValue& value) const;
  /// Size of y_d (4 for orientation outputs, dim() otherwise).
  virtual int desired_size() const { return dim(); }
};

std::unique_ptr<OscOutput> com_output();
std::unique_ptr<OscOutput> point_output(int frame, const Eigen::Vector3d& point, std::string name);
std::unique_ptr<OscOutput> orientation_output(int frame, std::string name);
/// A joint coordinate: q index and v index.
std::unique_ptr<OscOutput> joint_output(int q_index, int v_index, std::string name);
/// CoM − a point fixed in a frame, expressed in a rotated frame R (y = Rᵀ (CoM − p); R = I: world
/// axes). A walking controller sets R to the stance foot's heading so that the components are
/// forward, lateral and vertical (Table II weighs them separately).
class ComRelativePointOutput final : public OscOutput {
 public:
  ComRelativePointOutput(int frame, const Eigen::Vector3d& point, std::string name)
      : frame_(frame), point_(point), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  int dim() const override { return 3; }
  void evaluate(const multibody::Model& model, multibody::Data<double>& data, const Eigen::VectorXd& q,
                const Eigen::VectorXd& v, OscOutputValue& out) const override;
  void set_rotation(const Eigen::Matrix3d& R) { R_ = R; }
  const Eigen::Matrix3d& rotation() const { return R_; }

 private:
  int frame_;
  Eigen::Vector3d point_;
  std::string name_;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  mutable Eigen::Matrix3Xd J_;
};
std::unique_ptr<ComRelativePointOutput> com_relative_point_output(int frame, const Eigen::Vector3d& point,
                                                                  std::string name);

/// log map of a rotation matrix (axis · angle), for orientation errors.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R);

}  // namespace romopt::control
