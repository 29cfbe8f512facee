#include "romopt/control/osc_output.h"

#include <Eigen/Geometry>
#include <cmath>

#include "romopt/multibody/kinematics.h"

namespace romopt::control {

namespace {

void size(OscOutputValue& out, int dim, int nv) {
  if (out.J.rows() != dim || out.J.cols() != nv) {
    out.y.setZero(dim);
    out.ydot.setZero(dim);
    out.J.setZero(dim, nv);
    out.Jdotv.setZero(dim);
  }
}

class Com final : public OscOutput {
 public:
  std::string name() const override { return "com"; }
  int dim() const override { return 3; }
  void evaluate(const multibody::Model& model, multibody::Data<double>& data, const Eigen::VectorXd&,
                const Eigen::VectorXd& v, OscOutputValue& out) const override {
    size(out, 3, model.nv);
    out.y = data.com;
    out.J = data.Jcom;
    out.ydot.noalias() = out.J * v;
    out.Jdotv = multibody::centerOfMassJdotV(model, data);
  }
};

class Point final : public OscOutput {
 public:
  Point(int frame, const Eigen::Vector3d& point, std::string name) : frame_(frame), point_(point), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  int dim() const override { return 3; }
  void evaluate(const multibody::Model& model, multibody::Data<double>& data, const Eigen::VectorXd&,
                const Eigen::VectorXd& v, OscOutputValue& out) const override {
    size(out, 3, model.nv);
    out.y = multibody::pointPosition(model, data, frame_, point_);
    multibody::pointJacobian<double>(model, data, frame_, point_, out.J);
    out.ydot.noalias() = out.J * v;
    out.Jdotv = multibody::pointJdotV(model, data, frame_, point_);
  }

 private:
  int frame_;
  Eigen::Vector3d point_;
  std::string name_;
};

class Orientation final : public OscOutput {
 public:
  Orientation(int frame, std::string name) : frame_(frame), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  int dim() const override { return 3; }
  int desired_size() const override { return 4; }
  void evaluate(const multibody::Model& model, multibody::Data<double>& data, const Eigen::VectorXd&,
                const Eigen::VectorXd& v, OscOutputValue& out) const override {
    size(out, 3, model.nv);
    J6_.resize(6, model.nv);
    multibody::frameJacobian<double>(model, data, frame_, J6_);
    out.R = multibody::framePose(model, data, frame_).R;
    out.J = J6_.bottomRows<3>();
    out.ydot.noalias() = out.J * v;
    const int b = model.frames[frame_].body;
    out.Jdotv = b < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(data.oa[b].tail<3>());
  }
  Eigen::VectorXd error(const Eigen::VectorXd& yd, const OscOutputValue& value) const override {
    const Eigen::Matrix3d Rd = Eigen::Quaterniond(yd[3], yd[0], yd[1], yd[2]).normalized().toRotationMatrix();
    return rotation_log(Rd * value.R.transpose());
  }

 private:
  int frame_;
  std::string name_;
  mutable Eigen::Matrix<double, 6, Eigen::Dynamic> J6_;
};

class Joint final : public OscOutput {
 public:
  Joint(int qi, int vi, std::string name) : qi_(qi), vi_(vi), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  int dim() const override { return 1; }
  void evaluate(const multibody::Model& model, multibody::Data<double>&, const Eigen::VectorXd& q,
                const Eigen::VectorXd& v, OscOutputValue& out) const override {
    size(out, 1, model.nv);
    out.y[0] = q[qi_];
    out.J(0, vi_) = 1.0;
    out.ydot[0] = v[vi_];
    out.Jdotv[0] = 0.0;
  }

 private:
  int qi_, vi_;
  std::string name_;
};

}  // namespace

void ComRelativePointOutput::evaluate(const multibody::Model& model, multibody::Data<double>& data,
                                      const Eigen::VectorXd&, const Eigen::VectorXd& v, OscOutputValue& out) const {
  size(out, 3, model.nv);
  J_.resize(3, model.nv);
  multibody::pointJacobian<double>(model, data, frame_, point_, J_);
  out.y.noalias() = R_.transpose() * (data.com - multibody::pointPosition(model, data, frame_, point_));
  out.J.noalias() = R_.transpose() * (data.Jcom - J_);
  out.ydot.noalias() = out.J * v;
  out.Jdotv.noalias() =
      R_.transpose() * (multibody::centerOfMassJdotV(model, data) - multibody::pointJdotV(model, data, frame_, point_));
}

Eigen::VectorXd OscOutput::error(const Eigen::VectorXd& y_desired, const OscOutputValue& value) const {
  return y_desired - value.y;
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

std::unique_ptr<OscOutput> com_output() { return std::make_unique<Com>(); }
std::unique_ptr<OscOutput> point_output(int frame, const Eigen::Vector3d& point, std::string name) {
  return std::make_unique<Point>(frame, point, std::move(name));
}
std::unique_ptr<OscOutput> orientation_output(int frame, std::string name) {
  return std::make_unique<Orientation>(frame, std::move(name));
}
std::unique_ptr<OscOutput> joint_output(int q_index, int v_index, std::string name) {
  return std::make_unique<Joint>(q_index, v_index, std::move(name));
}
std::unique_ptr<ComRelativePointOutput> com_relative_point_output(int frame, const Eigen::Vector3d& point,
                                                                  std::string name) {
  return std::make_unique<ComRelativePointOutput>(frame, point, std::move(name));
}

}  // namespace romopt::control
