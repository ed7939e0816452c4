#pragma once
// Step acceptance of the SQP: the one-entry filter line search of OCS2's multiple-
// shooting SQP (docs/references.md [filter], after Wächter & Biegler).
//
// A trial point is judged by its constraint violation g (the norm of the dynamics
// defects) and its merit (the cost). Starting at alpha = 1 the step is halved until
//   1. g+ > g_max:                          accept only if g+ < (1 - gamma_c) g;
//   2. g < g_min, g+ < g_min, alpha m < 0:  accept only if merit+ < merit + eta alpha m  (Armijo);
//   3. otherwise:                           accept if merit+ < merit - gamma_c g  or  g+ < (1 - gamma_c) g,
// where m is the directional derivative of the cost along the step. Below alpha_min no
// step is taken.
#include <functional>

namespace quietstep::mpc {

struct FilterLineSearchSettings {
  double g_max = 1e-2;      // OCS2's legged-robot setting (default 1e6)
  double g_min = 1e-6;
  double gamma_c = 1e-6;
  double armijo = 1e-4;     // eta
  double alpha_decay = 0.5;
  double alpha_min = 1e-4;
};

struct LinePoint {
  double violation = 0.0;  // g
  double merit = 0.0;      // cost
};

struct LineSearchResult {
  bool accepted = false;
  double alpha = 0.0;
  LinePoint point;  // at the accepted alpha
  int evaluations = 0;
};

// Is `trial` (at step length alpha) acceptable from `current` with descent metric m?
bool filterAccepts(const FilterLineSearchSettings& s, const LinePoint& current, const LinePoint& trial, double alpha,
                   double descent);

// Backtracks from alpha = 1; `evaluate(alpha)` returns the trial point.
LineSearchResult filterLineSearch(const FilterLineSearchSettings& s, const LinePoint& current, double descent,
                                  const std::function<LinePoint(double)>& evaluate);

}  // namespace quietstep::mpc
