#include "softpinch/io/trajectory_csv.hpp"

#include <cmath>
#include <sstream>

#include "softpinch/io/number_format.hpp"

namespace softpinch::io {

std::string TrajectoryWriter::header() {
  return "t,q11,q20,q21,dq11,dq20,dq21,x,y,z,vx,vy,vz,quat_w,quat_x,quat_y,quat_z,omega_X,omega_Y,omega_Z,"
         "spin_rate,dx1,dx2,Y1,Y2,Z1,Z2,dY,dZ,f1,f2,lambda_Y1,lambda_Z1,lambda_Y2,lambda_Z2,M_hat,N_hat1,N_hat2,"
         "N_hat02,K,E,D,dissipated,paper_dP_W,constraint_residual,rim1_deg,rim2_deg";
}

const std::vector<std::string>& trajectory_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    std::stringstream ss(TrajectoryWriter::header());
    for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
    return out;
  }();
  return names;
}

TrajectoryRow trajectory_row(double t, const Observables& o) {
  TrajectoryRow row;
  int k = 0;
  auto put = [&](double v) { row[static_cast<size_t>(k++)] = v; };
  put(t);
  for (int i = 0; i < 3; ++i) put(o.q[i]);
  for (int i = 0; i < 3; ++i) put(o.qd[i]);
  for (int i = 0; i < 3; ++i) put(o.x[i]);
  for (int i = 0; i < 3; ++i) put(o.xd[i]);
  for (int i = 0; i < 4; ++i) put(o.quat[i]);
  for (int i = 0; i < 3; ++i) put(o.omega[i]);
  for (double v : {o.spin_rate, o.dx1, o.dx2, o.Y1, o.Y2, o.Z1, o.Z2, o.Y1 - o.Y2, o.Z1 - o.Z2, o.f1, o.f2}) put(v);
  for (int i = 0; i < 4; ++i) put(o.lambda[i]);
  for (double v : {o.M_hat, o.N_hat1, o.N_hat2, o.N_hat02, o.kinetic, o.energy, o.dissipation, o.dissipated,
                   o.paper_potential, o.constraint_residual, o.rim_angle1_deg, o.rim_angle2_deg})
    put(v);
  return row;
}

void NonFiniteRows::add(const TrajectoryRow& row) {
  bool finite = true;
  for (size_t c = 0; c < row.size(); ++c)
    if (!std::isfinite(row[c])) {
      columns.insert(trajectory_columns()[c]);
      finite = false;
    }
  if (finite) return;
  if (rows == 0) first_t = row[0];
  ++rows;
}

TrajectoryWriter::TrajectoryWriter(AtomicFile& file) : file_(file) { file_ << header() << "\n"; }

void TrajectoryWriter::write(const TrajectoryRow& row) {
  row_.clear();
  for (size_t c = 0; c < row.size(); ++c) {
    if (c > 0) row_ += ',';
    append_digits(row_, row[c], c == 0 ? 9 : 12);
  }
  row_ += '\n';
  file_.write(row_);
  ++rows_;
  non_finite_.add(row);
}

}  // namespace softpinch::io
