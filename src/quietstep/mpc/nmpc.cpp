#include "quietstep/mpc/nmpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "quietstep/common/so3.h"

namespace quietstep::mpc {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kRowsPerFoot = kPyramidRows;  // friction pyramid and normal-force bound per stance foot

// Forces shared by the stance feet of each step that hold the weight and the external force (into f,
// reusing its storage).
void referenceForces(const MpcProblem& p, std::vector<Vec12>& f) {
  f.assign(p.horizon, Vec12::Zero());
  const Vec3 support = -p.params.mass * p.params.freeAcceleration();
  for (int k = 0; k < p.horizon; ++k) {
    int stance = 0;
    for (bool c : p.contacts[k]) stance += c ? 1 : 0;
    if (stance == 0) continue;
    for (Leg leg : kAllLegs)
      if (p.contacts[k][legIndex(leg)]) f[k].segment<3>(footBlock(leg)) = support / stance;
  }
}

}  // namespace

// The SQP step is a correction of an iterate that the previous updates have nearly converged: its forces
// change by a few newtons and the friction-pyramid multipliers are ~1e-3..1e-1 (cost per newton), far below
// the lambda = mu0 / s ~ 1..3 that the solver's default mu0 = 10 starts from. Starting the barrier at
// mu0 = 0.1 skips those decades: 6.7 -> 5.4 QP iterations per update on the 1.2 m/s trot (bench_nmpc), the
// same solution to the (unchanged) tolerances. Lower values gave no fewer iterations but a longer tail.
qp::RiccatiIpmSettings nmpcQpSettings() {
  qp::RiccatiIpmSettings s;
  s.mu0 = 0.1;
  return s;
}

Vec3 orientationError(const Mat3& R_ref, const Mat3& R) {
  const Mat3 M = R_ref.transpose() * R;
  return so3::vee(0.5 * (M - M.transpose()));
}

Mat3 orientationErrorJacobian(const Mat3& R_ref, const Mat3& R) {
  // R <- R exp(d): M <- M (I + [d]), so de = 1/2 vee(M [d] + [d] M^T) = 1/2 (tr(M) I - M^T) d.
  const Mat3 M = R_ref.transpose() * R;
  return 0.5 * (M.trace() * Mat3::Identity() - M.transpose());
}

struct Nmpc::Impl {
  NmpcSettings settings;
  MpcProblem problem;
  bool valid = false;
  std::unique_ptr<SrbModel> model;
  std::vector<Vec12> f_ref;

  // The current iterate and the time grid it lives on.
  std::vector<SrbState> x;  // N + 1
  std::vector<Vec12> u;     // N
  bool has_iterate = false;
  double iterate_time = 0.0, iterate_dt = 0.0;
  gait::ContactTable iterate_contacts;  // the contact schedule the iterate was planned for

  // Linearisation, reused between calls.
  std::vector<SrbMatrix> A, B;
  std::vector<SrbTangent> defect;
  qp::OcpQp qp;
  qp::OcpSolution qp_solution;
  qp::RiccatiIpmSolver solver;
  std::vector<SrbState> x_trial;
  std::vector<Vec12> u_trial;
  // Scratch of shiftIterate(), kept so that a steady run of updates allocates nothing.
  std::vector<SrbState> x_shift;
  std::vector<Vec12> u_shift;

  MpcSolution solution;
  Diagnostics diagnostics;

  explicit Impl(NmpcSettings s) : settings(std::move(s)), solver(settings.qp) {}

  int N() const { return problem.horizon; }
  // The cost of this problem (the slip weights on ground the friction estimate finds slippery) as
  // the diagonals of the state cost (tangent order) and of the force cost.
  void costWeights(SrbTangent& W, Vec12& Wf) const;

  void shiftIterate();
  void coldStart();
  void zeroSwingForces(std::vector<Vec12>& forces) const;
  double violation(const std::vector<SrbState>& xs, const std::vector<Vec12>& us) const;
  double defectNorm() const;
  double cost(const std::vector<SrbState>& xs, const std::vector<Vec12>& us) const;
  SrbTangent stateResidual(int k, const SrbState& s) const;
  void linearise();
  void buildQp();
  double descent() const;
  bool sqpIteration();
  void fillSolution(MpcStatus status, double seconds);
};

void Nmpc::Impl::coldStart() {
  x.assign(N() + 1, problem.x0);
  for (int k = 1; k <= N(); ++k) x[k] = problem.reference[k - 1];
  u = f_ref;
}

void Nmpc::Impl::shiftIterate() {
  // Re-sample the previous solution on the new time grid: states by geodesic
  // interpolation between nodes, forces held per step.
  const int n_old = static_cast<int>(u.size());
  std::vector<SrbState>& x_new = x_shift;
  std::vector<Vec12>& u_new = u_shift;
  x_new.resize(N() + 1);
  u_new.resize(N());
  for (int k = 0; k <= N(); ++k) {
    const double s = std::clamp((problem.time + k * problem.dt - iterate_time) / iterate_dt, 0.0, double(n_old));
    const int i = std::min(static_cast<int>(std::floor(s)), n_old - 1);
    const double w = s - i;
    x_new[k] = retract(x[i], w * difference(x[i], x[i + 1]));
    if (k == N()) break;
    // Forces are held per step; a foot that the old plan had in swing then (or that lies
    // beyond the old horizon) starts from its share of the weight.
    const double t_mid = problem.time + (k + 0.5) * problem.dt;
    const int j = static_cast<int>(std::floor((t_mid - iterate_time) / iterate_dt));
    const bool inside = j >= 0 && j < n_old;
    u_new[k] = u[std::clamp(j, 0, n_old - 1)];
    for (Leg leg : kAllLegs) {
      const bool was_stance = inside && iterate_contacts[j][legIndex(leg)];
      if (problem.contacts[k][legIndex(leg)] && !was_stance)
        u_new[k].segment<3>(footBlock(leg)) = f_ref[k].segment<3>(footBlock(leg));
    }
  }
  x.swap(x_new);
  u.swap(u_new);
}

void Nmpc::Impl::zeroSwingForces(std::vector<Vec12>& forces) const {
  for (int k = 0; k < N(); ++k)
    for (Leg leg : kAllLegs)
      if (!problem.contacts[k][legIndex(leg)]) forces[k].segment<3>(footBlock(leg)).setZero();
}

double Nmpc::Impl::violation(const std::vector<SrbState>& xs, const std::vector<Vec12>& us) const {
  double sse = 0.0;
  for (int k = 0; k < N(); ++k)
    sse += difference(xs[k + 1], model->step(xs[k], us[k], problem.feet_world[k], problem.dt)).squaredNorm();
  return std::sqrt(sse);
}

// violation(x, u) from the defects linearise() computed (the same numbers, without 24 more model steps).
double Nmpc::Impl::defectNorm() const {
  double sse = 0.0;
  for (int k = 0; k < N(); ++k) sse += defect[k].squaredNorm();
  return std::sqrt(sse);
}

SrbTangent Nmpc::Impl::stateResidual(int k, const SrbState& s) const {
  const SrbState& ref = problem.reference[k - 1];
  SrbTangent r;
  r.segment<3>(kTanPos) = s.com_world - ref.com_world;
  r.segment<3>(kTanRot) = orientationError(ref.rotation, s.rotation);
  r.segment<3>(kTanVel) = s.velocity_world - ref.velocity_world;
  r.segment<3>(kTanOmega) = s.omega_body - ref.omega_body;
  return r;
}

void Nmpc::Impl::costWeights(SrbTangent& W, Vec12& Wf) const {
  const NmpcWeights& w = problem.params.slipped_ground ? settings.slip_weights : settings.weights;
  W << w.position, w.orientation, w.velocity, w.angular_velocity;
  for (Leg leg : kAllLegs) Wf.segment<3>(footBlock(leg)) = w.force;
}

double Nmpc::Impl::cost(const std::vector<SrbState>& xs, const std::vector<Vec12>& us) const {
  SrbTangent W;
  Vec12 Wf;
  costWeights(W, Wf);
  double c = 0.0;
  for (int k = 1; k <= N(); ++k) c += stateResidual(k, xs[k]).cwiseAbs2().dot(W);
  for (int k = 0; k < N(); ++k) c += (us[k] - f_ref[k]).cwiseAbs2().dot(Wf);
  return c;
}

void Nmpc::Impl::linearise() {
  A.resize(N());
  B.resize(N());
  defect.resize(N());
  for (int k = 0; k < N(); ++k) {
    model->linearize(x[k], u[k], problem.feet_world[k], problem.dt, A[k], B[k]);
    defect[k] = difference(x[k + 1], model->step(x[k], u[k], problem.feet_world[k], problem.dt));
  }
}

void Nmpc::Impl::buildQp() {
  SrbTangent W;
  Vec12 Wf;
  costWeights(W, Wf);
  const double mu = problem.params.friction_coefficient;
  const double f_max = problem.params.max_normal_force;

  qp.x0.setZero();  // x_0 is the measured state itself
  qp.stages.resize(N() + 1);
  for (int k = 0; k <= N(); ++k) {
    qp::OcpStage& st = qp.stages[k];
    // State cost (Gauss-Newton) on x_k, k >= 1: cost = r^T W r with r linear in dx.
    st.Q.setZero();
    st.q.setZero();
    if (k >= 1) {
      // J is the identity except for the orientation block, so J^T diag(W) J is diagonal except there:
      // written out per block instead of a 12 x 12 x 12 product.
      const Mat3 Jr = orientationErrorJacobian(problem.reference[k - 1].rotation, x[k].rotation);
      const SrbTangent r = stateResidual(k, x[k]);
      const SrbTangent Wr = 2.0 * W.cwiseProduct(r);
      st.Q.diagonal() = 2.0 * W;
      const auto W_rot = W.segment<3>(kTanRot).asDiagonal();
      st.Q.block<3, 3>(kTanRot, kTanRot) = 2.0 * Jr.transpose() * W_rot * Jr;
      st.q = Wr;
      st.q.segment<3>(kTanRot) = Jr.transpose() * Wr.segment<3>(kTanRot);
    }
    if (k == N()) {
      st.Cx.resize(0, qp::kOcpNx);
      st.Cu.resize(0, qp::kOcpNu);
      st.d.resize(0);
      continue;
    }
    st.A = A[k];
    st.B = B[k];
    st.b = defect[k];
    st.S.setZero();
    st.R = (2.0 * Wf).asDiagonal();
    st.r = 2.0 * Wf.cwiseProduct(u[k] - f_ref[k]);
    // Friction pyramid and the normal-force bound on f = u + du, stance feet only;
    // swing feet by the zero-input convention (no B column, no constraint, r = 0).
    int stance = 0;
    for (bool c : problem.contacts[k]) stance += c ? 1 : 0;
    st.Cx.setZero(kRowsPerFoot * stance, qp::kOcpNx);
    st.Cu.setZero(kRowsPerFoot * stance, qp::kOcpNu);
    st.d.resize(kRowsPerFoot * stance);
    int row = 0;
    for (Leg leg : kAllLegs) {
      const int c = footBlock(leg);
      if (!problem.contacts[k][legIndex(leg)]) {
        st.B.middleCols<3>(c).setZero();
        st.r.segment<3>(c).setZero();
        continue;
      }
      const auto G = frictionPyramid(mu);
      st.Cu.block<kRowsPerFoot, 3>(row, c) = G;
      st.d.segment<kRowsPerFoot>(row) = frictionPyramidBound(f_max, mu, problem.params.min_normal_force) - G * u[k].segment<3>(c);
      row += kRowsPerFoot;
    }
  }
}

double Nmpc::Impl::descent() const {
  double m = 0.0;
  for (int k = 0; k <= N(); ++k) {
    m += qp.stages[k].q.dot(qp_solution.x[k]);
    if (k < N()) m += qp.stages[k].r.dot(qp_solution.u[k]);
  }
  return m;
}

bool Nmpc::Impl::sqpIteration() {
  linearise();
  buildQp();
  const qp::QpStatus status = solver.solve(qp, qp_solution);
  diagnostics.qp_iterations += qp_solution.iterations;
  if (status != qp::QpStatus::kSolved) return false;

  const LinePoint current{defectNorm(), cost(x, u)};
  diagnostics.violation_before = current.violation;
  diagnostics.cost_before = current.merit;
  auto trial = [&](double alpha) {
    x_trial.resize(N() + 1);
    u_trial.resize(N());
    for (int k = 0; k <= N(); ++k) x_trial[k] = retract(x[k], alpha * qp_solution.x[k]);
    for (int k = 0; k < N(); ++k) u_trial[k] = u[k] + alpha * qp_solution.u[k];
    return LinePoint{violation(x_trial, u_trial), cost(x_trial, u_trial)};
  };
  const LineSearchResult ls = filterLineSearch(settings.line_search, current, descent(), trial);
  diagnostics.step_accepted = ls.accepted;
  diagnostics.alpha = ls.alpha;
  diagnostics.violation_after = ls.point.violation;
  diagnostics.cost_after = ls.point.merit;
  if (ls.accepted) {  // the accepted alpha was the last one evaluated: x_trial holds it
    x.swap(x_trial);
    u.swap(u_trial);
  }
  return true;
}

void Nmpc::Impl::fillSolution(MpcStatus status, double seconds) {
  solution.status = status;
  solution.time = problem.time;
  solution.dt = problem.dt;
  solution.solve_time_s = seconds;
  solution.qp_iterations = diagnostics.qp_iterations;
  if (status != MpcStatus::kOk) {
    solution.forces_world.clear();
    solution.predicted.clear();
    return;
  }
  solution.forces_world = u;
  solution.predicted.assign(x.begin() + 1, x.end());
}

Nmpc::Nmpc(NmpcSettings settings) : impl_(std::make_unique<Impl>(std::move(settings))) {}
Nmpc::~Nmpc() = default;

void Nmpc::setProblem(const MpcProblem& problem) {
  Impl& m = *impl_;
  m.problem = problem;
  m.valid = isValidProblem(problem);
  if (!m.valid) return;
  const SrbModelOptions options{m.settings.exact_exponential};
  if (m.model) {
    *m.model = SrbModel(problem.params, options);  // no allocation per update
  } else {
    m.model = std::make_unique<SrbModel>(problem.params, options);
  }
  referenceForces(problem, m.f_ref);
  if (m.has_iterate && m.x.size() >= 2) {
    m.shiftIterate();
  } else {
    m.coldStart();
  }
  m.x[0] = problem.x0;
  m.zeroSwingForces(m.u);
  m.iterate_time = problem.time;
  m.iterate_dt = problem.dt;
  m.iterate_contacts = problem.contacts;
  m.has_iterate = true;
}

MpcStatus Nmpc::iterate() {
  Impl& m = *impl_;
  const auto start = Clock::now();
  m.diagnostics = Diagnostics{};
  if (!m.valid) {
    m.fillSolution(MpcStatus::kInvalidProblem, 0.0);
    return MpcStatus::kInvalidProblem;
  }
  for (int i = 0; i < m.settings.sqp_iterations; ++i) {
    if (!m.sqpIteration()) {
      m.fillSolution(MpcStatus::kQpFailed, std::chrono::duration<double>(Clock::now() - start).count());
      return MpcStatus::kQpFailed;
    }
  }
  m.fillSolution(MpcStatus::kOk, std::chrono::duration<double>(Clock::now() - start).count());
  return MpcStatus::kOk;
}

const MpcSolution& Nmpc::solution() const { return impl_->solution; }
const Nmpc::Diagnostics& Nmpc::diagnostics() const { return impl_->diagnostics; }
const std::vector<SrbState>& Nmpc::states() const { return impl_->x; }
const std::vector<Vec12>& Nmpc::forces() const { return impl_->u; }

void describe(SettingsVisitor& v, NmpcWeights& s) {
  v.field("position", s.position, {0.0, 1e6}, "COM x, y, z");
  v.field("velocity", s.velocity, {0.0, 1e6}, "COM, world frame");
  v.field("angular_velocity", s.angular_velocity, {0.0, 1e6}, "body frame");
  v.field("orientation", s.orientation, {0.0, 1e6}, "roll, pitch, yaw components of the SO(3) error");
  v.field("force", s.force, {1e-9, 1.0}, "per foot, x, y, z, from the weight-sharing reference");
}

NmpcWeights slipWeights() {
  NmpcWeights w;  // the quiet weights but for the trunk's rotation
  w.orientation = Vec3(10, 10, 300);
  w.angular_velocity = Vec3(0.4, 0.4, 9);
  return w;
}

void describe(SettingsVisitor& v, NmpcSettings& s) {
  group(v, "weights", s.weights, "of the cost (the paper's form)");
  group(v, "slip_weights", s.slip_weights,
        "of the cost on slippery ground (friction estimate below slippery_share of the assumed)");
  v.field("sqp_iterations", s.sqp_iterations, {1, 20}, "SQP iterations per update (1: real-time iteration)");
  v.field("exact_exponential", s.exact_exponential, "orientation update by the exact exponential (else 3rd order)");
}

}  // namespace quietstep::mpc
