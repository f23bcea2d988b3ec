// Runge–Kutta steppers on fixed-size states, each with a continuous extension
// (dense output) for sampling and event location, on one base (runge_kutta_stepper.hpp:
// the state, the counters and the embedded pairs' step loop):
//  - DormandPrince5 (dopri5.hpp): Dormand–Prince 5(4), FSAL, PI step-size control, Hairer's
//    fourth-order dense output (Hairer, Nørsett & Wanner, I, §II.6);
//  - DormandPrince853 (dop853.hpp): Hairer's dop853, 12 stages, FSAL, the fifth- and
//    third-order error estimates combined, and the seventh-order continuous extension
//    (three extra stages, evaluated at the first interpolation after a step) (HNW I, §II.10);
//  - RungeKutta4 (rk4.hpp): the classical method with a fixed step and cubic Hermite dense
//    output;
//  - Rodas4 (rodas4.hpp): the L-stable Rosenbrock method 4(3) of Hairer and Wanner, linearly
//    implicit with the exact Jacobian, and its third-order dense output (HNW II, §IV.7), for
//    stiff systems;
//  - Ros34pw2 (ros34pw2.hpp): Rang and Angermann's L-stable Rosenbrock-W method 3(2), which
//    keeps its order with any Jacobian and so reuses one (and its factorisation) over
//    steps, with cubic Hermite dense output: the slow motion of method = "auto".
// Each is constructed from the right-hand side RHS(t, y, dy) (Rodas4 and Ros34pw2 also from
// the Jacobian JACOBIAN(t, y, J)) and PROJECT(y), which maps the state back onto its
// manifold after each accepted step (the quaternion onto the unit sphere), and offers reset(t0, y0), step(t_limit), interpolate(t), t(), y(), t_prev(),
// y_prev() and the counters accepted(), rejected(), evaluations().
#pragma once

#include "softpinch/dop853.hpp"
#include "softpinch/dopri5.hpp"
#include "softpinch/rk4.hpp"
#include "softpinch/rodas4.hpp"
#include "softpinch/ros34pw2.hpp"
