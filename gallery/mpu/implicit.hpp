// An implicit surface f(x) = 0 with f > 0 on the side the normals point to (outside, towards
// the sensor): value, gradient and Hessian at a point. MPU implicits (mpu_implicit.hpp) and the
// analytic shapes of the tests implement it; baking (gallery/bake) and curvature consume it.
#pragma once

#include <Eigen/Core>

namespace mpuface {

struct ImplicitEval {
  double value = 0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();  // filled only when asked for
  bool covered = false;  // false: no local fit reaches x (value and gradient meaningless)
};

class Implicit {
 public:
  virtual ~Implicit() = default;
  // Const and thread-safe: may be called from many OpenMP threads at once.
  virtual ImplicitEval evaluate(const Eigen::Vector3d& x, bool hessian = false) const = 0;
};

}  // namespace mpuface

#include <Eigen/Geometry>

namespace mpuface {

// An implicit moved rigidly: g(x) = f(T^-1 x). Signed distances survive rigid motions, so a fit
// in the scan's frame can be baked in the canonical frame without refitting.
class TransformedImplicit : public Implicit {
 public:
  TransformedImplicit(const Implicit& f, const Eigen::Isometry3d& t) : f_(f), t_(t) {}
  ImplicitEval evaluate(const Eigen::Vector3d& x, bool hessian = false) const override {
    const Eigen::Matrix3d r = t_.linear();
    ImplicitEval e = f_.evaluate(r.transpose() * (x - t_.translation()), hessian);
    e.gradient = r * e.gradient;
    if (hessian) e.hessian = r * e.hessian * r.transpose();
    return e;
  }

 private:
  const Implicit& f_;
  Eigen::Isometry3d t_;
};

}  // namespace mpuface
