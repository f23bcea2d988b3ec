// Work-precision diagram of the integrators on the closed loop of the paper's scenario:
// final-state error at t = 10 s against a very tight reference run, versus cost (right-hand
// side evaluations and CPU time), for softpinch's dopri5, dop853, rodas4, ros34pw2 and auto (rtol
// 1e-5 … 1e-11), rk4 at several steps, Boost.Odeint's runge_kutta_dopri5 and runge_kutta_fehlberg78
// (controlled, the same tolerances) and SUNDIALS CVODE, Adams (functional iteration) and
// BDF (Newton, dense difference-quotient Jacobian), on the damped run (Parameters{}), the
// undamped one (c_φ = 0) and a stiff one (c_φ = 10). The stiff methods' exact Jacobians are
// counted apart (column jacobians; each is one Jet<15> pass, the cost of some 38 right-hand
// sides). Every method integrates the same right-hand side,
// closed_loop_rhs; softpinch's steppers project the quaternion after each step, the others
// do not (the drift of |quat| is part of their error).
//
// The error is max_i |y_i(10) − y_ref,i(10)| / s_i with s_i the largest |y_ref,i(t)| over
// the reference run (sampled every 1 ms), so that components that decay to 0 are measured
// against their own size. The reference: dop853 at rtol 1e-14, atol 1e-16, h_max 1 ms.
// CPU time is the least of 3 runs (one for a run over 1 s; CLOCK_PROCESS_CPUTIME_ID).
//
// Usage: work_precision [OUT.csv]   (default work_precision.csv). Draw it with
// gnuplot -e "csv='OUT.csv'; png='OUT.png'" benchmarks/work_precision.gp
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <boost/numeric/odeint.hpp>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace {

using namespace softpinch;
using Vec = StateVector<double>;
using Array = std::array<double, kNy>;

constexpr double kTEnd = 10.0;
constexpr double kAtolRatio = 1e-2;  // atol = 1e-2 rtol, as the scenario's rtol 1e-8, atol 1e-10

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Problem {
  std::string name;
  Parameters p;
  Pose pose;
  Model model;
  Vec y0;
  Problem(std::string n, const Parameters& params)
      : name(std::move(n)), p(params), pose(build_initial_pose(params, PoseSpec{})), model(params, pose.X.q),
        y0(make_state(pose.X, Vec5<double>(Vec5<double>::Zero()))) {}
};

// The right-hand side with a counter, shared by every method.
struct CountingRhs {
  const Model* model;
  Workspace<double>* ws;
  long* count;
  void operator()(double, const Vec& y, Vec& dy) const {
    closed_loop_rhs(*model, y, *ws, dy);
    ++*count;
  }
};

struct Outcome {
  Vec y = Vec::Zero();
  long rhs = 0, steps = 0, jacobians = 0;
  bool ok = true;
};

// The exact Jacobian (closed_loop_state_jacobian) with a counter, for RODAS4 and auto.
struct CountingJacobian {
  const Model* model;
  JacobianWorkspace* ws;
  long* count;
  void operator()(double, const Vec& y, StateMatrix& J) const {
    closed_loop_state_jacobian(*model, y, *ws, J);
    ++*count;
  }
};

template <class Stepper>
void run_to_end(Stepper& s, const Problem& pb, Outcome& o) {
  s.reset(0.0, pb.y0);
  while (s.t() < kTEnd)
    if (!s.step(kTEnd)) {
      o.ok = false;
      break;
    }
  o.y = s.y();
  o.steps = s.accepted() + s.rejected();
}

template <template <int, class, class> class Stepper>
Outcome run_softpinch(const Problem& pb, const StepControl& ctl) {
  Outcome o;
  Workspace<double> ws;
  Stepper<kNy, CountingRhs, NormaliseQuaternion> s(CountingRhs{&pb.model, &ws, &o.rhs}, {}, ctl);
  run_to_end(s, pb, o);
  return o;
}

// RODAS4, ROS34PW2, or auto (dopri5, RODAS4 and ROS34PW2 as stiffness_switching.hpp chooses).
template <template <int, class, class, class> class Stepper>
Outcome run_softpinch_jacobian(const Problem& pb, const StepControl& ctl) {
  Outcome o;
  Workspace<double> ws;
  JacobianWorkspace dual_ws;
  Stepper<kNy, CountingRhs, CountingJacobian, NormaliseQuaternion> s(
      CountingRhs{&pb.model, &ws, &o.rhs}, CountingJacobian{&pb.model, &dual_ws, &o.jacobians}, {}, ctl);
  run_to_end(s, pb, o);
  return o;
}

Outcome run_rk4(const Problem& pb, double dt) {
  Outcome o;
  Workspace<double> ws;
  RungeKutta4<kNy, CountingRhs, NormaliseQuaternion> s(CountingRhs{&pb.model, &ws, &o.rhs}, {}, dt);
  s.reset(0.0, pb.y0);
  while (s.t() < kTEnd) s.step(kTEnd);
  o.y = s.y();
  o.steps = s.accepted();
  o.ok = o.y.allFinite();
  return o;
}

template <class OdeintStepper>
Outcome run_odeint(const Problem& pb, double rtol) {
  namespace ode = boost::numeric::odeint;
  Outcome o;
  Workspace<double> ws;
  const CountingRhs f{&pb.model, &ws, &o.rhs};
  auto sys = [&](const Array& x, Array& dxdt, double t) {
    Vec y = Eigen::Map<const Vec>(x.data()), dy;
    f(t, y, dy);
    Eigen::Map<Vec>(dxdt.data()) = dy;
  };
  Array x;
  Eigen::Map<Vec>(x.data()) = pb.y0;
  o.steps = static_cast<long>(
      ode::integrate_adaptive(ode::make_controlled(kAtolRatio * rtol, rtol, OdeintStepper()), sys, x, 0.0, kTEnd, 1e-4));
  o.y = Eigen::Map<const Vec>(x.data());
  o.ok = o.y.allFinite();
  return o;
}

struct CvodeData {
  CountingRhs f;
};
int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  const auto* d = static_cast<CvodeData*>(user);
  Vec dy;
  d->f(t, Eigen::Map<const Vec>(N_VGetArrayPointer(y)), dy);
  Eigen::Map<Vec>(N_VGetArrayPointer(ydot)) = dy;
  return 0;
}

Outcome run_cvode(const Problem& pb, double rtol, int lmm) {
  Outcome o;
  Workspace<double> ws;
  CvodeData data{CountingRhs{&pb.model, &ws, &o.rhs}};
  SUNContext ctx;
  SUNContext_Create(nullptr, &ctx);
  N_Vector y = N_VNew_Serial(kNy, ctx);
  Eigen::Map<Vec>(N_VGetArrayPointer(y)) = pb.y0;
  void* mem = CVodeCreate(lmm, ctx);
  CVodeInit(mem, cvode_rhs, 0.0, y);
  CVodeSStolerances(mem, rtol, kAtolRatio * rtol);
  CVodeSetUserData(mem, &data);
  CVodeSetMaxNumSteps(mem, 10000000);
  CVodeSetMaxStep(mem, 0.01);  // the scenario's h_max
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  if (lmm == CV_BDF) {
    A = SUNDenseMatrix(kNy, kNy, ctx);
    LS = SUNLinSol_Dense(y, A, ctx);
    CVodeSetLinearSolver(mem, LS, A);  // difference-quotient Jacobian: its evaluations are counted
  } else {
    NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
    CVodeSetNonlinearSolver(mem, NLS);
  }
  double t = 0;
  const int flag = CVode(mem, kTEnd, y, &t, CV_NORMAL);
  o.ok = flag >= 0;
  o.y = Eigen::Map<const Vec>(N_VGetArrayPointer(y));
  long nst = 0;
  CVodeGetNumSteps(mem, &nst);
  o.steps = nst;
  CVodeFree(&mem);
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  if (NLS) SUNNonlinSolFree(NLS);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return o;
}

struct Reference {
  Vec y_end, scale;
};
Reference reference(const Problem& pb) {
  SimulationOptions opt;
  opt.t_end = kTEnd;
  opt.dt_out = 1e-3;
  opt.method = Method::dop853;
  opt.control.rtol = 1e-14;
  opt.control.atol = 1e-16;
  opt.control.h_max = 1e-3;
  Reference r;
  r.scale = Vec::Zero();
  const SimulationResult res =
      simulate(pb.model, pb.y0, opt, [&](double, const Vec& y) { r.scale = r.scale.cwiseMax(y.cwiseAbs()); });
  if (res.status != Status::held) std::fprintf(stderr, "reference run of %s: %s\n", pb.name.c_str(), res.failure_message.c_str());
  r.y_end = res.final_state;
  for (int i = 0; i < kNy; ++i)
    if (!(r.scale[i] > 0)) r.scale[i] = 1;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "work_precision.csv";
  std::ofstream csv(out);
  csv << "problem,method,setting,rhs_evaluations,steps,cpu_seconds,error,ok,jacobians\n";
  Parameters undamped, stiff;
  undamped.c_phi = 0;
  stiff.c_phi = 10;
  const std::vector<Problem> problems{Problem("damped", Parameters{}), Problem("undamped", undamped),
                                      Problem("stiff", stiff)};
  const std::vector<double> rtols{1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11};
  const std::vector<double> rk4_steps{4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4};
  for (const Problem& pb : problems) {
    const Reference ref = reference(pb);
    auto record = [&](const std::string& method, double setting, const std::function<Outcome()>& run) {
      double best = 1e300;
      Outcome o;
      for (int rep = 0; rep < 3 && best > 0.0 && !(rep > 0 && best > 1.0); ++rep) {  // one run of those over 1 s
        const double t0 = cpu_seconds();
        o = run();
        best = std::min(best, cpu_seconds() - t0);
      }
      const double err = ((o.y - ref.y_end).cwiseAbs().cwiseQuotient(ref.scale)).maxCoeff();
      char line[256];
      std::snprintf(line, sizeof line, "%s,%s,%.3g,%ld,%ld,%.6g,%.4g,%d,%ld\n", pb.name.c_str(), method.c_str(),
                    setting, o.rhs, o.steps, best, err, o.ok ? 1 : 0, o.jacobians);
      csv << line;
      csv.flush();
      std::fputs(line, stdout);
    };
    for (double rtol : rtols) {
      StepControl ctl;
      ctl.rtol = rtol;
      ctl.atol = kAtolRatio * rtol;
      record("softpinch-rodas4", rtol, [&] { return run_softpinch_jacobian<Rodas4>(pb, ctl); });
      record("softpinch-ros34pw2", rtol, [&] { return run_softpinch_jacobian<Ros34pw2>(pb, ctl); });
      record("softpinch-auto", rtol, [&] { return run_softpinch_jacobian<StiffnessSwitching>(pb, ctl); });
      // On the stiff run stability holds the explicit methods' steps at every tolerance
      // (seconds a run): three tolerances show it.
      if (pb.name == "stiff" && rtol != 1e-6 && rtol != 1e-8 && rtol != 1e-10) continue;
      record("softpinch-dopri5", rtol, [&] { return run_softpinch<DormandPrince5>(pb, ctl); });
      record("softpinch-dop853", rtol, [&] { return run_softpinch<DormandPrince853>(pb, ctl); });
      namespace ode = boost::numeric::odeint;
      record("odeint-runge_kutta_dopri5", rtol, [&] { return run_odeint<ode::runge_kutta_dopri5<Array>>(pb, rtol); });
      record("odeint-runge_kutta_fehlberg78", rtol,
             [&] { return run_odeint<ode::runge_kutta_fehlberg78<Array>>(pb, rtol); });
      record("CVODE-Adams", rtol, [&] { return run_cvode(pb, rtol, CV_ADAMS); });
      record("CVODE-BDF", rtol, [&] { return run_cvode(pb, rtol, CV_BDF); });
    }
    for (double dt : rk4_steps) record("softpinch-rk4", dt, [&] { return run_rk4(pb, dt); });
  }
  return 0;
}
