#include "softpinch/io/trajectory_csv.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <vector>

#include "softpinch/io/number_format.hpp"

namespace softpinch::io {

namespace {
const std::vector<std::string>& column_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    std::stringstream ss(TrajectoryWriter::header());
    for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
    return out;
  }();
  return names;
}
}  // namespace

std::string TrajectoryWriter::header() {
  return "t,q11,q20,q21,dq11,dq20,dq21,x,y,z,vx,vy,vz,quat_w,quat_x,quat_y,quat_z,omega_X,omega_Y,omega_Z,"
         "spin_rate,dx1,dx2,Y1,Y2,Z1,Z2,dY,dZ,f1,f2,lambda_Y1,lambda_Z1,lambda_Y2,lambda_Z2,M_hat,N_hat1,N_hat2,"
         "N_hat02,K,E,D,dissipated,paper_dP_W,constraint_residual,rim1_deg,rim2_deg";
}

TrajectoryWriter::TrajectoryWriter(AtomicFile& file)
    : file_(file), first_non_finite_t_(std::numeric_limits<double>::quiet_NaN()) {
  file_ << header() << "\n";
}

void TrajectoryWriter::write(double t, const Observables& o) {
  row_.clear();
  int column = 0;
  bool row_finite = true;
  auto put = [&](double v, int digits) {
    if (column > 0) row_ += ',';
    if (!append_digits(row_, v, digits)) {
      non_finite_columns_.insert(column_names()[column]);
      row_finite = false;
    }
    ++column;
  };
  auto put12 = [&](double v) { put(v, 12); };
  put(t, 9);
  for (int i = 0; i < 3; ++i) put12(o.q[i]);
  for (int i = 0; i < 3; ++i) put12(o.qd[i]);
  for (int i = 0; i < 3; ++i) put12(o.x[i]);
  for (int i = 0; i < 3; ++i) put12(o.xd[i]);
  for (int i = 0; i < 4; ++i) put12(o.quat[i]);
  for (int i = 0; i < 3; ++i) put12(o.omega[i]);
  for (double v : {o.spin_rate, o.dx1, o.dx2, o.Y1, o.Y2, o.Z1, o.Z2, o.Y1 - o.Y2, o.Z1 - o.Z2, o.f1, o.f2})
    put12(v);
  for (int i = 0; i < 4; ++i) put12(o.lambda[i]);
  for (double v : {o.M_hat, o.N_hat1, o.N_hat2, o.N_hat02, o.kinetic, o.energy, o.dissipation, o.dissipated,
                   o.paper_potential, o.constraint_residual, o.rim_angle1_deg, o.rim_angle2_deg})
    put12(v);
  row_ += '\n';
  file_.write(row_);
  ++rows_;
  if (!row_finite) {
    if (non_finite_rows_ == 0) first_non_finite_t_ = t;
    ++non_finite_rows_;
  }
}

}  // namespace softpinch::io
