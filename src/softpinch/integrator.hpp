// Explicit Runge–Kutta steppers on fixed-size states, each with a continuous extension
// (dense output) for sampling and event location:
//  - Dormand–Prince 5(4) with FSAL, PI step-size control on the mixed error norm
//      err = sqrt(mean_i (e_i / (atol + rtol max(|y_i|, |y_new_i|)))²)
//    and Hairer's fourth-order dense output (Hairer, Nørsett & Wanner, I, §II.6);
//  - Dormand–Prince 8(5,3) (Hairer's dop853): 12 stages, FSAL, the fifth- and third-order
//    error estimates combined as in dop853, its step control, and the seventh-order
//    continuous extension (three extra stages, evaluated at the first interpolation after
//    a step) (Hairer, Nørsett & Wanner, I, §II.10);
//  - classical RK4 with a fixed step and cubic Hermite dense output.
// After each accepted step the caller's `project` maps the state back onto its manifold
// (the quaternion onto the unit sphere).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace softpinch {

struct StepControl {
  double rtol = 1e-8;
  double atol = 1e-10;
  double h_initial = 0;   // 0: chosen from the problem (Hairer's heuristic)
  double h_max = 0.01;    // largest step [s]
  double h_min = 1e-14;   // the step-size underflow limit [s]
};

// Hairer's starting step for a pair of order ORDER (HNW I, §II.4; dop853's HINIT): balance
// the first and second derivative estimates at (T, Y), F0 = f(T, Y). TMP and F1 are scratch;
// EVAL(t, y, f) evaluates the right-hand side.
template <int N, class Eval>
double starting_step(const StepControl& ctl, int order, double t, const Eigen::Matrix<double, N, 1>& y,
                     const Eigen::Matrix<double, N, 1>& f0, Eigen::Matrix<double, N, 1>& tmp,
                     Eigen::Matrix<double, N, 1>& f1, Eval&& eval) {
  auto scaled_norm = [&](const Eigen::Matrix<double, N, 1>& v) {
    double s = 0;
    for (int i = 0; i < N; ++i) {
      const double sc = ctl.atol + ctl.rtol * std::abs(y[i]);
      if (sc > 0) s += (v[i] / sc) * (v[i] / sc);
    }
    return std::sqrt(s / N);
  };
  const double d0 = scaled_norm(y), d1 = scaled_norm(f0);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, ctl.h_max);
  tmp = y + h0 * f0;
  eval(t + h0, tmp, f1);
  const double d2 = scaled_norm(Eigen::Matrix<double, N, 1>(f1 - f0)) / h0;
  const double h1 = std::max(d1, d2) <= 1e-15 ? std::max(1e-6, h0 * 1e-3)
                                              : std::pow(0.01 / std::max(d1, d2), 1.0 / order);
  const double h = std::min({100 * h0, h1, ctl.h_max});
  return std::isfinite(h) && h > 0 ? h : std::min(1e-6, ctl.h_max);
}

template <int N, class Rhs, class Project>
class DormandPrince5 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  DormandPrince5(Rhs rhs, Project project, const StepControl& ctl) : rhs_(rhs), project_(project), ctl_(ctl) {}

  void reset(double t0, const Vec& y0) {
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
    eval(t_, y_, k_[0]);
    h_ = ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    err_prev_ = 1e-4;
    dense_valid_ = false;
  }

  // One accepted step, no further than t_limit. False on step-size underflow.
  bool step(double t_limit) {
    for (;;) {
      double h = std::min(h_, ctl_.h_max);
      bool last = false;
      // Stretch a step that would end within 1 % of its length before t_limit, so the run
      // never ends a rounding error short of it.
      if (t_ + 1.01 * h >= t_limit) { h = t_limit - t_; last = true; }
      if (!(h >= ctl_.h_min)) return false;  // also catches NaN
      stages(h);
      const double err = error_norm(h);
      if (err <= 1.0) {
        build_dense(h);
        t_prev_ = t_;
        y_prev_ = y_;
        t_ = last ? t_limit : t_ + h;
        y_ = y_new_;
        project_(y_);
        k_[0] = k_[6];  // FSAL
        const double e = std::max(err, 1e-10);
        double fac = 0.9 * std::pow(e, -0.7 / 5.0) * std::pow(err_prev_, 0.4 / 5.0);
        fac = std::clamp(fac, 0.2, 5.0);
        err_prev_ = e;
        h_ = h * fac;
        ++accepted_;
        return true;
      }
      h_ = h * std::max(0.2, 0.9 * std::pow(err, -0.2));
      ++rejected_;
    }
  }

  // State at t in [t_prev, t] of the last accepted step.
  Vec interpolate(double t) const {
    if (!dense_valid_ || t >= t_) return y_;
    const double th = (t - t_prev_) / (t_ - t_prev_), th1 = 1.0 - th;
    return rcont_[0] + th * (rcont_[1] + th1 * (rcont_[2] + th * (rcont_[3] + th1 * rcont_[4])));
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vec& y() const { return y_; }
  const Vec& y_prev() const { return y_prev_; }
  long accepted() const { return accepted_; }
  long rejected() const { return rejected_; }
  long evaluations() const { return evaluations_; }

 private:
  void eval(double t, const Vec& y, Vec& dy) { rhs_(t, y, dy); ++evaluations_; }

  void stages(double h) {
    constexpr double a21 = 1.0 / 5.0;
    constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
    constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
    constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0, a54 = -212.0 / 729.0;
    constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0, a64 = 49.0 / 176.0,
                     a65 = -5103.0 / 18656.0;
    constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0, b5 = -2187.0 / 6784.0,
                     b6 = 11.0 / 84.0;
    const double t = t_;
    Vec& k1 = k_[0];
    tmp_ = y_ + h * a21 * k1;
    eval(t + h / 5.0, tmp_, k_[1]);
    tmp_ = y_ + h * (a31 * k1 + a32 * k_[1]);
    eval(t + 0.3 * h, tmp_, k_[2]);
    tmp_ = y_ + h * (a41 * k1 + a42 * k_[1] + a43 * k_[2]);
    eval(t + 0.8 * h, tmp_, k_[3]);
    tmp_ = y_ + h * (a51 * k1 + a52 * k_[1] + a53 * k_[2] + a54 * k_[3]);
    eval(t + h * 8.0 / 9.0, tmp_, k_[4]);
    tmp_ = y_ + h * (a61 * k1 + a62 * k_[1] + a63 * k_[2] + a64 * k_[3] + a65 * k_[4]);
    eval(t + h, tmp_, k_[5]);
    y_new_ = y_ + h * (b1 * k1 + b3 * k_[2] + b4 * k_[3] + b5 * k_[4] + b6 * k_[5]);
    eval(t + h, y_new_, k_[6]);
  }

  double error_norm(double h) const {
    constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0, e5 = -17253.0 / 339200.0,
                     e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
    double sum = 0;
    for (int i = 0; i < N; ++i) {
      const double e = h * (e1 * k_[0][i] + e3 * k_[2][i] + e4 * k_[3][i] + e5 * k_[4][i] + e6 * k_[5][i] +
                            e7 * k_[6][i]);
      const double sc = ctl_.atol + ctl_.rtol * std::max(std::abs(y_[i]), std::abs(y_new_[i]));
      if (sc > 0) sum += (e / sc) * (e / sc);
      else if (e != 0) return std::numeric_limits<double>::max();  // no tolerance at all here
    }
    const double err = std::sqrt(sum / N);
    return std::isfinite(err) ? err : std::numeric_limits<double>::max();
  }

  void build_dense(double h) {
    constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                     d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                     d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
    rcont_[0] = y_;
    rcont_[1] = y_new_ - y_;
    rcont_[2] = h * k_[0] - rcont_[1];
    rcont_[3] = rcont_[1] - h * k_[6] - rcont_[2];
    rcont_[4] = h * (d1 * k_[0] + d3 * k_[2] + d4 * k_[3] + d5 * k_[4] + d6 * k_[5] + d7 * k_[6]);
    dense_valid_ = true;
  }

  // Hairer's starting step for order 5 (starting_step).
  double initial_step() {
    return starting_step<N>(ctl_, 5, t_, y_, k_[0], tmp_, k_[1],
                            [this](double t, const Vec& y, Vec& f) { eval(t, y, f); });
  }

  Rhs rhs_;
  Project project_;
  StepControl ctl_;
  double t_ = 0, t_prev_ = 0, h_ = 0, err_prev_ = 1e-4;
  Vec y_, y_prev_, y_new_, tmp_;
  Vec k_[7];
  Vec rcont_[5];
  bool dense_valid_ = false;
  long accepted_ = 0, rejected_ = 0, evaluations_ = 0;
};

// Dormand–Prince 8(5,3) as in Hairer's dop853: stages k1 … k12 give the eighth-order
// solution; k13 = f(t + h, y_new) is the next step's k1 (FSAL). The error is dop853's
//   err = h E5² / sqrt(N (E5² + 0.01 E3²)),
// E5² and E3² the sums of squares of the scaled fifth- and third-order estimates (scale
// atol + rtol max(|y_i|, |y_new_i|), as dopri5's); the new step is h · 0.9 err^(-1/8),
// kept within [h/3, 6 h] (dop853's defaults, β = 0), and not above h right after a
// rejection. The
// continuous extension of order 7 needs k14 … k16: they are evaluated at the first
// interpolate() after a step, so a run that never samples inside a step pays 12 (FSAL)
// evaluations per step, and the step's results do not depend on whether it samples.
// After step() the right-hand side's last evaluation is k13, at the new (unprojected) state.
template <int N, class Rhs, class Project>
class DormandPrince853 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  DormandPrince853(Rhs rhs, Project project, const StepControl& ctl) : rhs_(rhs), project_(project), ctl_(ctl) {}

  void reset(double t0, const Vec& y0) {
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
    eval(t_, y_, k_[0]);
    h_ = ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    have_step_ = dense_valid_ = false;
  }

  // One accepted step, no further than t_limit. False on step-size underflow.
  bool step(double t_limit) {
    constexpr double kSafe = 0.9, kFacMin = 1.0 / 3.0, kFacMax = 6.0;  // dop853: fac1 = 0.333, fac2 = 6
    constexpr double kExpo = 1.0 / 8.0;  // dop853's exponent 1/8 − 0.2 β with β = 0
    bool rejected = false;  // as dop853: a step accepted after a rejection does not grow the next
    for (;;) {
      double h = std::min(h_, ctl_.h_max);
      bool last = false;
      // Stretch a step that would end within 1 % of its length before t_limit (as dopri5).
      if (t_ + 1.01 * h >= t_limit) { h = t_limit - t_; last = true; }
      if (!(h >= ctl_.h_min)) return false;  // also catches NaN
      stages(h);
      const double err = error_norm(h);
      // h_new = h / fac, fac = err^(1/8) / 0.9 within [1/6, 3].
      const double fac11 = std::pow(err, kExpo);
      if (err <= 1.0) {
        // Keep what the continuous extension needs from this step.
        y_prev_ = y_;
        k1_prev_ = k_[0];
        h_dense_ = h;
        t_prev_ = t_;
        t_ = last ? t_limit : t_ + h;
        y_ = y_new_;
        eval(t_prev_ + h, y_new_, k_[12]);  // k13, at the unprojected new state
        project_(y_);
        k13_ = k_[12];
        k_[0] = k_[12];  // FSAL
        have_step_ = true;
        dense_valid_ = false;
        const double fac = std::clamp(fac11 / kSafe, 1.0 / kFacMax, 1.0 / kFacMin);
        h_ = rejected ? std::min(h / fac, h) : h / fac;
        ++accepted_;
        return true;
      }
      h_ = h / std::min(1.0 / kFacMin, fac11 / kSafe);
      rejected = true;
      ++rejected_;
    }
  }

  // State at t in [t_prev, t] of the last accepted step (the seventh-order extension).
  Vec interpolate(double t) {
    if (!have_step_ || t >= t_) return y_;
    if (!dense_valid_) build_dense();
    const double s = (t - t_prev_) / h_dense_, s1 = 1.0 - s;
    return rcont_[0] +
           s * (rcont_[1] +
                s1 * (rcont_[2] +
                      s * (rcont_[3] + s1 * (rcont_[4] + s * (rcont_[5] + s1 * (rcont_[6] + s * rcont_[7]))))));
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vec& y() const { return y_; }
  const Vec& y_prev() const { return y_prev_; }
  long accepted() const { return accepted_; }
  long rejected() const { return rejected_; }
  long evaluations() const { return evaluations_; }

 private:
  void eval(double t, const Vec& y, Vec& dy) { rhs_(t, y, dy); ++evaluations_; }

  // The nodes c_i and the coefficients of dop853 (Hairer's dop853.f).
  struct C {
    static constexpr double c2 = 0.526001519587677318785587544488e-01, c3 = 0.789002279381515978178381316732e-01,
                            c4 = 0.118350341907227396726757197510e+00, c5 = 0.281649658092772603273242802490e+00,
                            c6 = 0.333333333333333333333333333333e+00, c7 = 0.25e+00,
                            c8 = 0.307692307692307692307692307692e+00, c9 = 0.651282051282051282051282051282e+00,
                            c10 = 0.6e+00, c11 = 0.857142857142857142857142857142e+00, c14 = 0.1e+00, c15 = 0.2e+00,
                            c16 = 0.777777777777777777777777777778e+00;
    static constexpr double b1 = 5.42937341165687622380535766363e-2, b6 = 4.45031289275240888144113950566e0,
                            b7 = 1.89151789931450038304281599044e0, b8 = -5.8012039600105847814672114227e0,
                            b9 = 3.1116436695781989440891606237e-1, b10 = -1.52160949662516078556178806805e-1,
                            b11 = 2.01365400804030348374776537501e-1, b12 = 4.47106157277725905176885569043e-2;
    static constexpr double bhh1 = 0.244094488188976377952755905512e+00, bhh2 = 0.733846688281611857341361741547e+00,
                            bhh3 = 0.220588235294117647058823529412e-01;
    static constexpr double er1 = 0.1312004499419488073250102996e-01, er6 = -0.1225156446376204440720569753e+01,
                            er7 = -0.4957589496572501915214079952e+00, er8 = 0.1664377182454986536961530415e+01,
                            er9 = -0.3503288487499736816886487290e+00, er10 = 0.3341791187130174790297318841e+00,
                            er11 = 0.8192320648511571246570742613e-01, er12 = -0.2235530786388629525884427845e-01;
    static constexpr double a21 = 5.26001519587677318785587544488e-2;
    static constexpr double a31 = 1.97250569845378994544595329183e-2, a32 = 5.91751709536136983633785987549e-2;
    static constexpr double a41 = 2.95875854768068491816892993775e-2, a43 = 8.87627564304205475450678981324e-2;
    static constexpr double a51 = 2.41365134159266685502369798665e-1, a53 = -8.84549479328286085344864962717e-1,
                            a54 = 9.24834003261792003115737966543e-1;
    static constexpr double a61 = 3.7037037037037037037037037037e-2, a64 = 1.70828608729473871279604482173e-1,
                            a65 = 1.25467687566822425016691814123e-1;
    static constexpr double a71 = 3.7109375e-2, a74 = 1.70252211019544039314978060272e-1,
                            a75 = 6.02165389804559606850219397283e-2, a76 = -1.7578125e-2;
    static constexpr double a81 = 3.70920001185047927108779319836e-2, a84 = 1.70383925712239993810214054705e-1,
                            a85 = 1.07262030446373284651809199168e-1, a86 = -1.53194377486244017527936158236e-2,
                            a87 = 8.27378916381402288758473766002e-3;
    static constexpr double a91 = 6.24110958716075717114429577812e-1, a94 = -3.36089262944694129406857109825e0,
                            a95 = -8.68219346841726006818189891453e-1, a96 = 2.75920996994467083049415600797e1,
                            a97 = 2.01540675504778934086186788979e1, a98 = -4.34898841810699588477366255144e1;
    static constexpr double a101 = 4.77662536438264365890433908527e-1, a104 = -2.48811461997166764192642586468e0,
                            a105 = -5.90290826836842996371446475743e-1, a106 = 2.12300514481811942347288949897e1,
                            a107 = 1.52792336328824235832596922938e1, a108 = -3.32882109689848629194453265587e1,
                            a109 = -2.03312017085086261358222928593e-2;
    static constexpr double a111 = -9.3714243008598732571704021658e-1, a114 = 5.18637242884406370830023853209e0,
                            a115 = 1.09143734899672957818500254654e0, a116 = -8.14978701074692612513997267357e0,
                            a117 = -1.85200656599969598641566180701e1, a118 = 2.27394870993505042818970056734e1,
                            a119 = 2.49360555267965238987089396762e0, a1110 = -3.0467644718982195003823669022e0;
    static constexpr double a121 = 2.27331014751653820792359768449e0, a124 = -1.05344954667372501984066689879e1,
                            a125 = -2.00087205822486249909675718444e0, a126 = -1.79589318631187989172765950534e1,
                            a127 = 2.79488845294199600508499808837e1, a128 = -2.85899827713502369474065508674e0,
                            a129 = -8.87285693353062954433549289258e0, a1210 = 1.23605671757943030647266201528e1,
                            a1211 = 6.43392746015763530355970484046e-1;
    static constexpr double a141 = 5.61675022830479523392909219681e-2, a147 = 2.53500210216624811088794765333e-1,
                            a148 = -2.46239037470802489917441475441e-1, a149 = -1.24191423263816360469010140626e-1,
                            a1410 = 1.5329179827876569731206322685e-1, a1411 = 8.20105229563468988491666602057e-3,
                            a1412 = 7.56789766054569976138603589584e-3, a1413 = -8.298e-3;
    static constexpr double a151 = 3.18346481635021405060768473261e-2, a156 = 2.83009096723667755288322961402e-2,
                            a157 = 5.35419883074385676223797384372e-2, a158 = -5.49237485713909884646569340306e-2,
                            a1511 = -1.08347328697249322858509316994e-4, a1512 = 3.82571090835658412954920192323e-4,
                            a1513 = -3.40465008687404560802977114492e-4, a1514 = 1.41312443674632500278074618366e-1;
    static constexpr double a161 = -4.28896301583791923408573538692e-1, a166 = -4.69762141536116384314449447206e0,
                            a167 = 7.68342119606259904184240953878e0, a168 = 4.06898981839711007970213554331e0,
                            a169 = 3.56727187455281109270669543021e-1, a1613 = -1.39902416515901462129418009734e-3,
                            a1614 = 2.9475147891527723389556272149e0, a1615 = -9.15095847217987001081870187138e0;
    static constexpr double d41 = -0.84289382761090128651353491142e+01, d46 = 0.56671495351937776962531783590e+00,
                            d47 = -0.30689499459498916912797304727e+01, d48 = 0.23846676565120698287728149680e+01,
                            d49 = 0.21170345824450282767155149946e+01, d410 = -0.87139158377797299206789907490e+00,
                            d411 = 0.22404374302607882758541771650e+01, d412 = 0.63157877876946881815570249290e+00,
                            d413 = -0.88990336451333310820698117400e-01, d414 = 0.18148505520854727256656404962e+02,
                            d415 = -0.91946323924783554000451984436e+01, d416 = -0.44360363875948939664310572000e+01;
    static constexpr double d51 = 0.10427508642579134603413151009e+02, d56 = 0.24228349177525818288430175319e+03,
                            d57 = 0.16520045171727028198505394887e+03, d58 = -0.37454675472269020279518312152e+03,
                            d59 = -0.22113666853125306036270938578e+02, d510 = 0.77334326684722638389603898808e+01,
                            d511 = -0.30674084731089398182061213626e+02, d512 = -0.93321305264302278729567221706e+01,
                            d513 = 0.15697238121770843886131091075e+02, d514 = -0.31139403219565177677282850411e+02,
                            d515 = -0.93529243588444783865713862664e+01, d516 = 0.35816841486394083752465898540e+02;
    static constexpr double d61 = 0.19985053242002433820987653617e+02, d66 = -0.38703730874935176555105901742e+03,
                            d67 = -0.18917813819516756882830838328e+03, d68 = 0.52780815920542364900561016686e+03,
                            d69 = -0.11573902539959630126141871134e+02, d610 = 0.68812326946963000169666922661e+01,
                            d611 = -0.10006050966910838403183860980e+01, d612 = 0.77771377980534432092869265740e+00,
                            d613 = -0.27782057523535084065932004339e+01, d614 = -0.60196695231264120758267380846e+02,
                            d615 = 0.84320405506677161018159903784e+02, d616 = 0.11992291136182789328035130030e+02;
    static constexpr double d71 = -0.25693933462703749003312586129e+02, d76 = -0.15418974869023643374053993627e+03,
                            d77 = -0.23152937917604549567536039109e+03, d78 = 0.35763911791061412378285349910e+03,
                            d79 = 0.93405324183624310003907691704e+02, d710 = -0.37458323136451633156875139351e+02,
                            d711 = 0.10409964950896230045147246184e+03, d712 = 0.29840293426660503123344363579e+02,
                            d713 = -0.43533456590011143754432175058e+02, d714 = 0.96324553959188282948394950600e+02,
                            d715 = -0.39177261675615439165231486172e+02, d716 = -0.14972683625798562581422125276e+03;
  };

  // k_[i] is stage i + 1.
  void stages(double h) {
    using c = C;
    const double t = t_;
    const Vec& k1 = k_[0];
    Vec* k = k_;
    eval(t + c::c2 * h, tmp_ = y_ + h * c::a21 * k1, k[1]);
    eval(t + c::c3 * h, tmp_ = y_ + h * (c::a31 * k1 + c::a32 * k[1]), k[2]);
    eval(t + c::c4 * h, tmp_ = y_ + h * (c::a41 * k1 + c::a43 * k[2]), k[3]);
    eval(t + c::c5 * h, tmp_ = y_ + h * (c::a51 * k1 + c::a53 * k[2] + c::a54 * k[3]), k[4]);
    eval(t + c::c6 * h, tmp_ = y_ + h * (c::a61 * k1 + c::a64 * k[3] + c::a65 * k[4]), k[5]);
    eval(t + c::c7 * h, tmp_ = y_ + h * (c::a71 * k1 + c::a74 * k[3] + c::a75 * k[4] + c::a76 * k[5]), k[6]);
    eval(t + c::c8 * h,
         tmp_ = y_ + h * (c::a81 * k1 + c::a84 * k[3] + c::a85 * k[4] + c::a86 * k[5] + c::a87 * k[6]), k[7]);
    eval(t + c::c9 * h,
         tmp_ = y_ + h * (c::a91 * k1 + c::a94 * k[3] + c::a95 * k[4] + c::a96 * k[5] + c::a97 * k[6] +
                          c::a98 * k[7]),
         k[8]);
    eval(t + c::c10 * h,
         tmp_ = y_ + h * (c::a101 * k1 + c::a104 * k[3] + c::a105 * k[4] + c::a106 * k[5] + c::a107 * k[6] +
                          c::a108 * k[7] + c::a109 * k[8]),
         k[9]);
    eval(t + c::c11 * h,
         tmp_ = y_ + h * (c::a111 * k1 + c::a114 * k[3] + c::a115 * k[4] + c::a116 * k[5] + c::a117 * k[6] +
                          c::a118 * k[7] + c::a119 * k[8] + c::a1110 * k[9]),
         k[10]);
    eval(t + h,
         tmp_ = y_ + h * (c::a121 * k1 + c::a124 * k[3] + c::a125 * k[4] + c::a126 * k[5] + c::a127 * k[6] +
                          c::a128 * k[7] + c::a129 * k[8] + c::a1210 * k[9] + c::a1211 * k[10]),
         k[11]);
    bsum_ = c::b1 * k1 + c::b6 * k[5] + c::b7 * k[6] + c::b8 * k[7] + c::b9 * k[8] + c::b10 * k[9] +
            c::b11 * k[10] + c::b12 * k[11];
    y_new_ = y_ + h * bsum_;
  }

  // dop853's error: the fifth-order estimate, weighted by the third-order one.
  double error_norm(double h) const {
    using c = C;
    const Vec* k = k_;
    double err5 = 0, err3 = 0;
    for (int i = 0; i < N; ++i) {
      const double sc = ctl_.atol + ctl_.rtol * std::max(std::abs(y_[i]), std::abs(y_new_[i]));
      const double e3 = bsum_[i] - c::bhh1 * k[0][i] - c::bhh2 * k[8][i] - c::bhh3 * k[11][i];
      const double e5 = c::er1 * k[0][i] + c::er6 * k[5][i] + c::er7 * k[6][i] + c::er8 * k[7][i] +
                        c::er9 * k[8][i] + c::er10 * k[9][i] + c::er11 * k[10][i] + c::er12 * k[11][i];
      if (sc > 0) {
        err3 += (e3 / sc) * (e3 / sc);
        err5 += (e5 / sc) * (e5 / sc);
      } else if (e3 != 0 || e5 != 0) {
        return std::numeric_limits<double>::max();  // no tolerance at all here
      }
    }
    double deno = err5 + 0.01 * err3;
    if (deno <= 0) deno = 1;
    const double err = std::abs(h) * err5 * std::sqrt(1.0 / (N * deno));
    return std::isfinite(err) ? err : std::numeric_limits<double>::max();
  }

  // The seventh-order extension of the last step (dop853's CONTD8): three more stages at
  // c14, c15, c16 from that step's k1 … k13.
  void build_dense() {
    using c = C;
    const double h = h_dense_, t = t_prev_;
    const Vec& k1 = k1_prev_;
    Vec* k = k_;
    // k_[1 … 11] still hold stages 2 … 12 of the last accepted step (a step overwrites
    // them only when it is taken, and then dense_valid_ is reset).
    eval(t + c::c14 * h,
         tmp_ = y_prev_ + h * (c::a141 * k1 + c::a147 * k[6] + c::a148 * k[7] + c::a149 * k[8] +
                               c::a1410 * k[9] + c::a1411 * k[10] + c::a1412 * k[11] + c::a1413 * k13_),
         k[13]);
    eval(t + c::c15 * h,
         tmp_ = y_prev_ + h * (c::a151 * k1 + c::a156 * k[5] + c::a157 * k[6] + c::a158 * k[7] +
                               c::a1511 * k[10] + c::a1512 * k[11] + c::a1513 * k13_ + c::a1514 * k[13]),
         k[14]);
    eval(t + c::c16 * h,
         tmp_ = y_prev_ + h * (c::a161 * k1 + c::a166 * k[5] + c::a167 * k[6] + c::a168 * k[7] + c::a169 * k[8] +
                               c::a1613 * k13_ + c::a1614 * k[13] + c::a1615 * k[14]),
         k[15]);
    const Vec ydiff = y_new_ - y_prev_;
    const Vec bspl = h * k1 - ydiff;
    rcont_[0] = y_prev_;
    rcont_[1] = ydiff;
    rcont_[2] = bspl;
    rcont_[3] = ydiff - h * k13_ - bspl;
    rcont_[4] = h * (c::d41 * k1 + c::d46 * k[5] + c::d47 * k[6] + c::d48 * k[7] + c::d49 * k[8] +
                     c::d410 * k[9] + c::d411 * k[10] + c::d412 * k[11] + c::d413 * k13_ + c::d414 * k[13] +
                     c::d415 * k[14] + c::d416 * k[15]);
    rcont_[5] = h * (c::d51 * k1 + c::d56 * k[5] + c::d57 * k[6] + c::d58 * k[7] + c::d59 * k[8] +
                     c::d510 * k[9] + c::d511 * k[10] + c::d512 * k[11] + c::d513 * k13_ + c::d514 * k[13] +
                     c::d515 * k[14] + c::d516 * k[15]);
    rcont_[6] = h * (c::d61 * k1 + c::d66 * k[5] + c::d67 * k[6] + c::d68 * k[7] + c::d69 * k[8] +
                     c::d610 * k[9] + c::d611 * k[10] + c::d612 * k[11] + c::d613 * k13_ + c::d614 * k[13] +
                     c::d615 * k[14] + c::d616 * k[15]);
    rcont_[7] = h * (c::d71 * k1 + c::d76 * k[5] + c::d77 * k[6] + c::d78 * k[7] + c::d79 * k[8] +
                     c::d710 * k[9] + c::d711 * k[10] + c::d712 * k[11] + c::d713 * k13_ + c::d714 * k[13] +
                     c::d715 * k[14] + c::d716 * k[15]);
    dense_valid_ = true;
  }

  // Hairer's starting step for order 8 (starting_step).
  double initial_step() {
    return starting_step<N>(ctl_, 8, t_, y_, k_[0], tmp_, k_[1],
                            [this](double t, const Vec& y, Vec& f) { eval(t, y, f); });
  }

  Rhs rhs_;
  Project project_;
  StepControl ctl_;
  double t_ = 0, t_prev_ = 0, h_ = 0, h_dense_ = 0;
  Vec y_, y_prev_, y_new_, tmp_, bsum_;
  Vec k_[16];
  Vec k1_prev_, k13_;  // k1 and k13 of the last accepted step
  Vec rcont_[8];
  bool have_step_ = false, dense_valid_ = false;
  long accepted_ = 0, rejected_ = 0, evaluations_ = 0;
};

template <int N, class Rhs, class Project>
class RungeKutta4 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  RungeKutta4(Rhs rhs, Project project, double dt) : rhs_(rhs), project_(project), dt_(dt) {}

  void reset(double t0, const Vec& y0) {
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
    eval(t_, y_, f_);
    f_prev_ = f_;
  }

  bool step(double t_limit) {
    double h = dt_;
    bool last = false;
    if (t_ + h * (1 + 1e-9) >= t_limit) { h = t_limit - t_; last = true; }  // no sliver of a last step
    if (h <= 0) return false;
    eval(t_ + 0.5 * h, tmp_ = y_ + 0.5 * h * f_, k2_);
    eval(t_ + 0.5 * h, tmp_ = y_ + 0.5 * h * k2_, k3_);
    eval(t_ + h, tmp_ = y_ + h * k3_, k4_);
    y_prev_ = y_;
    f_prev_ = f_;
    t_prev_ = t_;
    y_ = y_ + (h / 6.0) * (f_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    t_ = last ? t_limit : t_ + h;
    project_(y_);
    eval(t_, y_, f_);
    ++accepted_;
    return true;
  }

  // Cubic Hermite between the last two steps.
  Vec interpolate(double t) const {
    const double h = t_ - t_prev_;
    if (h <= 0 || t >= t_) return y_;
    const double s = (t - t_prev_) / h;
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    return h00 * y_prev_ + h10 * h * f_prev_ + h01 * y_ + h11 * h * f_;
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vec& y() const { return y_; }
  const Vec& y_prev() const { return y_prev_; }
  long accepted() const { return accepted_; }
  long rejected() const { return 0; }
  long evaluations() const { return evaluations_; }

 private:
  void eval(double t, const Vec& y, Vec& dy) { rhs_(t, y, dy); ++evaluations_; }

  Rhs rhs_;
  Project project_;
  double dt_;
  double t_ = 0, t_prev_ = 0;
  Vec y_, y_prev_, f_, f_prev_, k2_, k3_, k4_, tmp_;
  long accepted_ = 0, evaluations_ = 0;
};

}  // namespace softpinch
