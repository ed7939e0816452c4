#include "quietstep/mpc/filter_line_search.h"

namespace quietstep::mpc {

bool filterAccepts(const FilterLineSearchSettings& s, const LinePoint& current, const LinePoint& trial, double alpha,
                   double descent) {
  const double g = current.violation, g_trial = trial.violation;
  if (g_trial > s.g_max) return g_trial < (1.0 - s.gamma_c) * g;  // constraint step
  if (g < s.g_min && g_trial < s.g_min && alpha * descent < 0.0)
    return trial.merit < current.merit + s.armijo * alpha * descent;  // cost step (Armijo)
  return trial.merit < current.merit - s.gamma_c * g || g_trial < (1.0 - s.gamma_c) * g;  // dual step
}

LineSearchResult filterLineSearch(const FilterLineSearchSettings& s, const LinePoint& current, double descent,
                                  const std::function<LinePoint(double)>& evaluate) {
  LineSearchResult r;
  for (double alpha = 1.0; alpha >= s.alpha_min; alpha *= s.alpha_decay) {
    const LinePoint trial = evaluate(alpha);
    ++r.evaluations;
    if (filterAccepts(s, current, trial, alpha, descent)) {
      r.accepted = true;
      r.alpha = alpha;
      r.point = trial;
      return r;
    }
  }
  r.point = current;
  return r;
}

}  // namespace quietstep::mpc
