#include "softpinch/model.hpp"

#include "softpinch/kinematics.hpp"

namespace softpinch {

Model::Model(const Parameters& params, const Vec3<double>& q_initial) : p(params), q0(q_initial) {
  validate(p);
  H1 = p.I_YY11 + p.m11 * 0.25 * p.l11 * p.l11;
  Ip = p.I_YY21 + p.m21 * 0.25 * p.l21 * p.l21;
  fd_over_r = p.f_d / (p.r1 + p.r2);
  FingerKinematics<double> k;
  compute_finger_kinematics(p, q0, k);
  y0_sum0 = k.x01[1] + k.x02[1];
  dxd = desired_compression(p);
}

}  // namespace softpinch
