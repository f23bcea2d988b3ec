// Dormand–Prince 8(5,3), Hairer's dop853 (Hairer, Nørsett & Wanner, I, §II.10).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "softpinch/runge_kutta_stepper.hpp"

namespace softpinch {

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
class DormandPrince853 : public EmbeddedRungeKutta<DormandPrince853<N, Rhs, Project>, N, Rhs, Project> {
  using Base = EmbeddedRungeKutta<DormandPrince853<N, Rhs, Project>, N, Rhs, Project>;
  friend Base;
  using Base::advance, Base::ctl_, Base::eval, Base::h_, Base::project_, Base::start_at, Base::t_, Base::t_prev_,
      Base::y_, Base::y_prev_;

 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  DormandPrince853(Rhs rhs, Project project, const StepControl& ctl) : Base(rhs, project, ctl) {}

  void reset(double t0, const Vec& y0) {
    start_at(t0, y0);
    eval(t_, y_, k_[0]);
    h_ = ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    have_step_ = dense_valid_ = false;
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

 private:
  static constexpr double kSafe = 0.9, kFacMin = 1.0 / 3.0, kFacMax = 6.0;  // dop853: fac1 = 0.333, fac2 = 6
  static constexpr double kExpo = 1.0 / 8.0;  // dop853's exponent 1/8 − 0.2 β with β = 0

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

  // Keep what the continuous extension needs from this step, k13 (FSAL), and the next step:
  // h_new = h / fac, fac = err^(1/8) / 0.9 within [1/6, 3], not above h right after a
  // rejection (as dop853).
  void accept(double h, double err, double t_new, bool after_rejection) {
    k1_prev_ = k_[0];
    h_dense_ = h;
    advance(t_new, y_new_);
    eval(t_prev_ + h, y_new_, k_[12]);  // k13, at the unprojected new state
    project_(y_);
    k13_ = k_[12];
    k_[0] = k_[12];  // FSAL
    have_step_ = true;
    dense_valid_ = false;
    const double fac = std::clamp(std::pow(err, kExpo) / kSafe, 1.0 / kFacMax, 1.0 / kFacMin);
    h_ = after_rejection ? std::min(h / fac, h) : h / fac;
  }

  void reject(double h, double err) { h_ = h / std::min(1.0 / kFacMin, std::pow(err, kExpo) / kSafe); }

  // Hairer's starting step for the method's order.
  double initial_step() { return this->starting_step_of_order(8, k_[0], tmp_, k_[1]); }

  double h_dense_ = 0;
  Vec y_new_, tmp_, bsum_;
  Vec k_[16];
  Vec k1_prev_, k13_;  // k1 and k13 of the last accepted step
  Vec rcont_[8];
  bool have_step_ = false, dense_valid_ = false;
};

}  // namespace softpinch
