#include "softpinch/studies/trajectory_csv.hpp"

#include <cstdio>
#include <stdexcept>

namespace softpinch::studies {

std::string TrajectoryWriter::header() {
  return "t,q11,q20,q21,dq11,dq20,dq21,x,y,z,vx,vy,vz,quat_w,quat_x,quat_y,quat_z,omega_X,omega_Y,omega_Z,"
         "spin_rate,dx1,dx2,Y1,Y2,Z1,Z2,dY,dZ,f1,f2,lambda_Y1,lambda_Z1,lambda_Y2,lambda_Z2,M_hat,N_hat1,N_hat2,"
         "N_hat02,K,E,D,dissipated,paper_dP_W,constraint_residual,rim1_deg,rim2_deg";
}

TrajectoryWriter::TrajectoryWriter(std::filesystem::path path) : path_(std::move(path)) {
  partial_ = path_;
  partial_ += ".partial";
  out_.open(partial_);
  if (!out_) throw std::runtime_error("cannot write " + partial_.string());
  out_ << header() << '\n';
}

TrajectoryWriter::~TrajectoryWriter() {
  if (!finished_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
}

void TrajectoryWriter::write(double t, const Observables& o) {
  char buf[64];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.12g", v);
    out_ << buf;
  };
  std::snprintf(buf, sizeof buf, "%.9g", t);
  out_ << buf;
  for (int i = 0; i < 3; ++i) put(o.q[i]);
  for (int i = 0; i < 3; ++i) put(o.qd[i]);
  for (int i = 0; i < 3; ++i) put(o.x[i]);
  for (int i = 0; i < 3; ++i) put(o.xd[i]);
  for (int i = 0; i < 4; ++i) put(o.quat[i]);
  for (int i = 0; i < 3; ++i) put(o.omega[i]);
  for (double v : {o.spin_rate, o.dx1, o.dx2, o.Y1, o.Y2, o.Z1, o.Z2, o.Y1 - o.Y2, o.Z1 - o.Z2, o.f1, o.f2})
    put(v);
  for (int i = 0; i < 4; ++i) put(o.lambda[i]);
  for (double v : {o.M_hat, o.N_hat1, o.N_hat2, o.N_hat02, o.kinetic, o.energy, o.dissipation, o.dissipated,
                   o.paper_potential, o.constraint_residual, o.rim_angle1_deg, o.rim_angle2_deg})
    put(v);
  out_ << '\n';
}

void TrajectoryWriter::finish() {
  out_.close();
  if (!out_) throw std::runtime_error("error writing " + partial_.string());
  std::filesystem::rename(partial_, path_);
  finished_ = true;
}

}  // namespace softpinch::studies
