// Riccati-recursion primal-dual interior-point method for the stage-structured OCP-QP (see ocp_qp.h).
//
// KKT system solved at every iteration (g_k = Cx_k x_k + Cu_k u_k - d_k, slacks s >= 0):
//   r_x,k = Q x + S^T u + q + A^T pi_k - pi_{k-1} - Cx^T lambda   (k = 1..N; x_0 is fixed)
//   r_u,k = R u + S x + r + B^T pi_k - Cu^T lambda                 (k = 0..N-1)
//   r_b,k = A x_k + B u_k + b_k - x_{k+1}
//   r_d   = g - s,   s o lambda = sigma mu
// Newton step: ds = C dz + r_d and dlambda = -(r_c + lambda o ds) / s with r_c = s o lambda - sigma mu (+ the
// Mehrotra second-order term) eliminate slacks and multipliers; what is left is an LQ problem with the stage
// Hessian [Q S^T; S R] + C^T W C, W = diag(lambda / s), and the linear terms r + C^T (r_c / s + W r_d). One
// backward Riccati recursion factors it (shared by predictor and corrector); the linear terms need one more
// backward pass and a forward rollout per right-hand side.
//
// Inputs that nothing couples to (zero columns of B and Cu, zero rows of S, R diagonal there) are solved in
// closed form, du_j = -r_u,j / R_jj, and the Riccati recursion runs on the remaining inputs only. The block
// size is rounded up to 3, 6, 9 or 12 (padded with decoupled inputs, which the recursion handles exactly)
// so that every product has a compile-time size. For a trot (two swing feet) this halves the input block.
//
// Cost per iteration (SRB trot, N = 24, callgrind): the factorisation ~47 % (products with A or B on the
// right as column axpys over their non-zeros, H_uu = L L^T, Y = L^{-1} H_ux, P = Q~ + A^T P A - Y^T Y),
// the directions ~27 % (predictor, corrector and, late, one refinement: a backward pass and a rollout
// each), the residuals ~12 %, the sparse constraint rows ~10 %, the per-solve set-up ~5 %.
#include "quietstep/qp/ocp_qp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include <Eigen/Cholesky>

namespace quietstep::qp {
namespace {

constexpr int kNx = kOcpNx;
constexpr int kNu = kOcpNu;
// |M - M^T| relative to max |M| above which Q or R is rejected as non-symmetric.
constexpr double kSymmetryTol = 1e-9;
// A Cholesky pivot L_ii^2 of H_uu below this fraction of R_ii means H_uu is singular to working precision.
// Measured against the cost, not against diag(H_uu): the barrier terms W make some diagonal entries 1e12
// times larger near the solution, and the pivots of the rows they dominate drop accordingly.
constexpr double kPivotTol = 1e-14;
// Fraction-to-the-boundary factor: slacks and multipliers keep 0.5 % of their distance to zero.
constexpr double kBoundaryFraction = 0.995;
// Infeasibility certificate (see Workspace::residuals): no feasible point within this many times the size
// of the current iterate.
constexpr double kCertificateRatio = 1e6;
// Iterations in a row with a step this short mean the method has stalled.
constexpr double kStallStep = 1e-10;
constexpr int kStallIterations = 3;
// A warm start re-centres the rows at this fraction of mu0: closer to the boundary than a cold start, so
// that a good primal point is not pushed away, but not so close that a changed active set gets stuck
// (SRB trot, x0 moved by 0.005-0.05: 7 -> 5-6 iterations, cold 11; 1e-4 mu0 gave 3-5 there but more
// iterations than a cold start on random problems with state rows).
constexpr double kWarmStartMuFactor = 0.01;
// Residuals (max of stationarity, dynamics and row residuals) below this fraction of the mean complementarity
// let the second-order-term safeguard of step() act (see there).
constexpr double kSafeguardResidual = 0.1;
// The centring target sigma mu is kept above this fraction of tol_complementarity.
constexpr double kCentringFloor = 0.1;
// Iterative-refinement steps on the step that is taken (the corrector; the Newton step without rows), once
// some W = lambda / s exceeds kRefineWeight: the rounding error it fixes is ~eps W |dz| (see solveDirection),
// and below that weight it is under 1e-10 |dz|; without rows (W = 0) there is no need either.
constexpr int kRefinements = 1;
constexpr double kRefineWeight = 1e6;

// One non-zero of a constraint row: col < 12 is x_k[col], col >= 12 is u_k[col - 12].
struct RowEntry {
  int col;
  double val;
};

template <typename Derived>
bool isSymmetric(const Eigen::MatrixBase<Derived>& m) {
  const double tol = kSymmetryTol * m.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < m.rows(); ++i) {
      if (std::abs(m(i, j) - m(j, i)) > tol) return false;
    }
  }
  return true;
}

// Every entry finite. x * 0 is 0 for a finite x and NaN otherwise, so the sum is exactly 0 only then: a
// branch-free, vectorised reduction (Eigen's allFinite() tests entry by entry, ~5 % of an NMPC update when
// it ran on every stage matrix of every solve and on every Riccati factor).
template <typename Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return (m.array() * 0.0).sum() == 0.0;
}

// A matrix with 0 rows may have any column count (like the dense solver).
bool rowsConsistent(const MatX& C, Eigen::Index m, Eigen::Index cols) {
  return C.rows() == m && (m == 0 || C.cols() == cols);
}

bool validStage(const OcpStage& st, bool terminal) {
  const Eigen::Index m = st.d.size();
  if (!rowsConsistent(st.Cx, m, kNx)) return false;
  if (!finite(st.Q) || !finite(st.q) || !finite(st.d) || !finite(st.Cx)) return false;
  if (!isSymmetric(st.Q)) return false;
  if (terminal) return true;  // A, B, b, R, S, r and Cu are unused at k = N
  if (!rowsConsistent(st.Cu, m, kNu)) return false;
  if (!finite(st.A) || !finite(st.B) || !finite(st.b) || !finite(st.R) || !finite(st.S) || !finite(st.r) ||
      !finite(st.Cu)) {
    return false;
  }
  return isSymmetric(st.R);
}

bool validProblem(const OcpQp& problem) {
  if (problem.stages.size() < 2 || !problem.x0.allFinite()) return false;
  const int N = problem.horizon();
  for (int k = 0; k <= N; ++k) {
    if (!validStage(problem.stages[k], k == N)) return false;
  }
  return true;
}

bool validSettings(const RiccatiIpmSettings& s) {
  return s.max_iterations >= 0 && s.mu0 > 0.0 && std::isfinite(s.mu0) && s.regularization >= 0.0 &&
         std::isfinite(s.regularization);
}

// Input j of a stage is decoupled when only its own diagonal cost entry sees it.
bool isDecoupled(const OcpStage& st, int j) {
  if (!(st.R(j, j) > 0.0)) return false;
  if (!st.B.col(j).isZero(0.0) || !st.S.row(j).isZero(0.0)) return false;
  if (st.Cu.rows() > 0 && !st.Cu.col(j).isZero(0.0)) return false;
  for (int i = 0; i < kNu; ++i) {
    if (i != j && (st.R(i, j) != 0.0 || st.R(j, i) != 0.0)) return false;
  }
  return true;
}

int roundUpBlock(int n) {
  if (n <= 3) return 3;
  if (n <= 6) return 6;
  if (n <= 9) return 9;
  return 12;
}

// Non-zeros of a 12 x 12 matrix (A, or B in block order), column by column. The products with A or B on
// the right are column axpys, one per non-zero: the SRB linearisation has ~30-60 % non-zeros in A and ~4 per
// stance-force column of B, and even for a dense matrix this form beats Eigen's blocked product at these
// sizes (206 vs 248 ns for 12 x 12 x 12 with SSE2, 106 vs 146 ns for 12 x 6 x 12).
struct SparsePattern {
  int nnz = 0;
  std::array<int, kNx + 1> col_begin{};  // entries of column j: [col_begin[j], col_begin[j + 1])
  std::array<std::uint8_t, kNx * kNx> row{}, col{};
  std::array<double, kNx * kNx> val{};
};

template <typename Derived>
void buildPattern(const Eigen::MatrixBase<Derived>& m, SparsePattern& pattern) {
  pattern.nnz = 0;
  for (int j = 0; j < m.cols(); ++j) {
    pattern.col_begin[j] = pattern.nnz;
    for (int i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      if (v == 0.0) continue;
      pattern.row[pattern.nnz] = static_cast<std::uint8_t>(i);
      pattern.col[pattern.nnz] = static_cast<std::uint8_t>(j);
      pattern.val[pattern.nnz] = v;
      ++pattern.nnz;
    }
  }
  for (int j = static_cast<int>(m.cols()); j <= kNx; ++j) pattern.col_begin[j] = pattern.nnz;
}

// out = init + X S for column-major fixed-size X (Rows x 12), column by column. Each output column is
// accumulated in a local array (kept in registers) over the non-zeros of that column of S instead of a load
// and a store of the output per non-zero. Plain loops with compile-time bounds: GCC unrolls and vectorises
// them at -O2, where the equivalent Eigen column expressions became out-of-line calls per non-zero.
template <int Rows>
inline void addColumns(const double* __restrict X, const SparsePattern& S, int j, double* __restrict acc) {
  for (int e = S.col_begin[j]; e < S.col_begin[j + 1]; ++e) {
    const double* __restrict x = X + Rows * S.row[e];
    const double v = S.val[e];
#pragma GCC unroll 12
    for (int r = 0; r < Rows; ++r) acc[r] += x[r] * v;
  }
}

template <typename DerivedX, typename DerivedInit, typename DerivedOut>
void sparseProduct(const Eigen::MatrixBase<DerivedX>& X, const SparsePattern& S,
                   const Eigen::MatrixBase<DerivedInit>& init, Eigen::MatrixBase<DerivedOut>& out) {
  constexpr int kRows = DerivedX::RowsAtCompileTime;
  static_assert(kRows > 0 && int(DerivedOut::RowsAtCompileTime) == kRows, "fixed-size operands");
  const double* x = X.derived().data();
  for (int j = 0; j < out.cols(); ++j) {
    double acc[kRows];
#pragma GCC unroll 12
    for (int r = 0; r < kRows; ++r) acc[r] = init(r, j);
    addColumns<kRows>(x, S, j, acc);
#pragma GCC unroll 12
    for (int r = 0; r < kRows; ++r) out(r, j) = acc[r];
  }
}

// y += S x and y += S^T x.
template <typename DerivedX, typename DerivedY>
void addTimes(const SparsePattern& S, const Eigen::MatrixBase<DerivedX>& x, Eigen::MatrixBase<DerivedY>& y) {
  for (int e = 0; e < S.nnz; ++e) y[S.row[e]] += S.val[e] * x[S.col[e]];
}
template <typename DerivedX, typename DerivedY>
void addTransposeTimes(const SparsePattern& S, const Eigen::MatrixBase<DerivedX>& x,
                       Eigen::MatrixBase<DerivedY>& y) {
  for (int e = 0; e < S.nnz; ++e) y[S.col[e]] += S.val[e] * x[S.row[e]];
}

// Largest alpha in (0, 1] with v + alpha dv >= 0 (no fraction-to-the-boundary factor).
double stepToBoundary(const VecX& v, const VecX& dv) {
  double alpha = 1.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (dv[i] < 0.0) alpha = std::min(alpha, -v[i] / dv[i]);
  }
  return alpha;
}

// ---------------------------------------------------------------------------------------------------------
// Workspace: problem structure, iterate, residuals and Riccati factors. Sized by setup(); every container
// keeps its capacity, so a repeated problem shape allocates nothing.

struct StageWork {
  int num_rows = 0;
  int first_row = 0;                // global index of this stage's first inequality row
  int coupled = kNu;                // inputs that are not decoupled (order[0..coupled))
  int block = kNu;                  // size of the Riccati input block (3, 6, 9 or 12)
  std::array<int, kNu> order{};     // order[i]: input at block position i (i < block), then the others
  std::array<int, kNu> position{};  // input -> block position, -1 when solved in closed form
  OcpMatXU B;                       // B, S and R permuted to block order
  OcpMatUX S;
  OcpMatUU R;
  SparsePattern A_pattern;          // of A
  SparsePattern B_pattern;          // of the block columns of B (block order)
  SparsePattern Bo_pattern, Q_pattern, R_pattern, S_pattern;  // of B, Q, R, S (input order), for residuals
  // Per iteration: Hessian with the constraint terms, Riccati factors.
  OcpMatXX Qt;
  OcpMatUX St;
  OcpMatUU Rt;
  OcpMatXX P;    // cost-to-go Hessian at x_k
  OcpMatUU L;    // Cholesky factor of H_uu (lower triangle of the block)
  OcpMatXU Yt;   // (L^{-1} H_ux)^T (block columns); the feedback gain is K = -L^{-T} Yt^T
  OcpVecX p;     // cost-to-go gradient at x_k
  OcpVecU l;     // L^{-1} h_u (block order); the feedforward is -L^{-T} l
  OcpVecX rxt;   // linear terms of the LQ problem being solved (x; u in input order; u in block order)
  OcpVecU rut;
  OcpVecU rub;
};

struct IterateResiduals {
  double stationarity = 0.0;
  double equality = 0.0;
  double inequality = 0.0;
  double complementarity = 0.0;  // mean s_i lambda_i (0 without rows)
  bool finite = true;
  bool infeasible = false;       // the multipliers certify infeasibility
};

bool converged(const IterateResiduals& res, const RiccatiIpmSettings& settings) {
  return res.stationarity <= settings.tol_stationarity && res.equality <= settings.tol_equality &&
         res.inequality <= settings.tol_inequality && res.complementarity <= settings.tol_complementarity;
}

// Calls f(std::integral_constant<int, NA>) for the block size of a stage.
template <typename F>
decltype(auto) withBlock(int block, F&& f) {
  switch (block) {
    case 3: return f(std::integral_constant<int, 3>{});
    case 6: return f(std::integral_constant<int, 6>{});
    case 9: return f(std::integral_constant<int, 9>{});
    default: return f(std::integral_constant<int, 12>{});
  }
}

}  // namespace

struct RiccatiIpmSolver::Workspace {
  int N = 0;
  int M = 0;  // inequality rows in total
  std::vector<StageWork> stage;
  std::vector<int> entry_begin;  // per global row (+1 sentinel): first entry
  std::vector<RowEntry> entries;
  std::vector<double> d;         // right-hand sides of all rows
  std::vector<double> d_hat;     // d, and d - Cx_0 x0 on the rows of stage 0 (for the certificate)
  // Iterate and directions.
  std::vector<OcpVecX> x, pi, dx, dpi, rx, rb;
  std::vector<OcpVecU> u, du, ru;
  std::vector<OcpVecX> cdx, cdpi, eb;  // iterative refinement: correction and its right-hand side
  std::vector<OcpVecU> cdu;
  VecX s, lam, ds, dlam, ds_aff, dlam_aff, rd, rc, w, t;
  double w_max = 0.0;  // max lambda_i / s_i of the current factorisation

  void setup(const OcpQp& problem);
  void coldStart(const OcpQp& problem, double mu0);
  void warmStart(const OcpQp& problem, const OcpSolution& start, double mu0);
  void initRows(double mu0);
  void setDecoupledInputs(const OcpQp& problem);
  void start(const OcpQp& problem, const OcpSolution& given, const RiccatiIpmSettings& settings);
  // mu: the mean s o lambda; residual_max: the largest stationarity, dynamics or row residual.
  double step(const OcpQp& problem, const RiccatiIpmSettings& settings, double mu, double residual_max);
  double boundaryStep() const;
  IterateResiduals residuals(const OcpQp& problem);
  bool factorize(const OcpQp& problem, double regularization);
  // with_pi false: only (dx, du, ds, dlambda), enough for the predictor.
  void solveDirection(const OcpQp& problem, bool with_pi, int refinements);
  void lqSolve(const OcpQp& problem, const std::vector<OcpVecX>& rbv, bool with_pi, std::vector<OcpVecX>& dxv,
               std::vector<OcpVecU>& duv, std::vector<OcpVecX>& dpiv);
  void newtonResidual();
  void rowDirection();
  void writeSolution(OcpSolution& solution, const IterateResiduals& res, int iterations) const;

  // Constraint row products on stage k (x_k, u_k).
  double rowValue(int row, const OcpVecX& xk, const OcpVecU& uk) const;
  void scatterRows(int k, const VecX& y, double sign, OcpVecX& gx, OcpVecU& gu) const;
  void addRowHessian(int k);
  void buildStage(const OcpStage& st, StageWork& sw, bool terminal);
};

void RiccatiIpmSolver::Workspace::setup(const OcpQp& problem) {
  N = problem.horizon();
  stage.resize(N + 1);
  M = 0;
  for (int k = 0; k <= N; ++k) {
    stage[k].first_row = M;
    stage[k].num_rows = static_cast<int>(problem.stages[k].d.size());
    M += stage[k].num_rows;
  }
  entry_begin.resize(M + 1);
  entries.clear();
  d.resize(M);
  d_hat.resize(M);
  for (int k = 0; k <= N; ++k) buildStage(problem.stages[k], stage[k], k == N);
  entry_begin[M] = static_cast<int>(entries.size());
  for (int i = 0; i < stage[0].num_rows; ++i) {
    d_hat[i] = problem.stages[0].d[i] - problem.stages[0].Cx.row(i).dot(problem.x0);
  }
  x.resize(N + 1);
  dx.resize(N + 1);
  cdx.resize(N + 1);
  cdpi.resize(N);
  cdu.resize(N);
  eb.resize(N);
  rx.resize(N + 1);
  pi.resize(N);
  dpi.resize(N);
  rb.resize(N);
  u.resize(N);
  du.resize(N);
  ru.resize(N);
  for (VecX* v : {&s, &lam, &ds, &dlam, &ds_aff, &dlam_aff, &rd, &rc, &w, &t}) v->resize(M);
}

// Sparse rows (the friction pyramid has 2 non-zeros a row), decoupled inputs and the block order.
void RiccatiIpmSolver::Workspace::buildStage(const OcpStage& st, StageWork& sw, bool terminal) {
  for (int i = 0; i < sw.num_rows; ++i) {
    const int row = sw.first_row + i;
    entry_begin[row] = static_cast<int>(entries.size());
    d[row] = st.d[i];
    d_hat[row] = st.d[i];
    for (int c = 0; c < kNx; ++c) {
      if (st.Cx(i, c) != 0.0) entries.push_back({c, st.Cx(i, c)});
    }
    if (terminal) continue;  // Cu_N is unused
    for (int c = 0; c < kNu; ++c) {
      if (st.Cu(i, c) != 0.0) entries.push_back({kNx + c, st.Cu(i, c)});
    }
  }
  buildPattern(st.Q, sw.Q_pattern);
  if (terminal) return;
  int n_coupled = 0;
  std::array<bool, kNu> decoupled{};
  for (int j = 0; j < kNu; ++j) {
    decoupled[j] = isDecoupled(st, j);
    if (!decoupled[j]) sw.order[n_coupled++] = j;
  }
  int next = n_coupled;
  for (int j = 0; j < kNu; ++j) {
    if (decoupled[j]) sw.order[next++] = j;
  }
  sw.coupled = n_coupled;
  sw.block = roundUpBlock(n_coupled);
  for (int i = 0; i < kNu; ++i) {
    const int j = sw.order[i];
    sw.position[j] = i < sw.block ? i : -1;
    sw.B.col(i) = st.B.col(j);
    sw.S.row(i) = st.S.row(j);
    for (int c = 0; c < kNu; ++c) sw.R(i, c) = st.R(j, sw.order[c]);
  }
  buildPattern(st.A, sw.A_pattern);
  buildPattern(sw.B.leftCols(sw.block), sw.B_pattern);
  buildPattern(st.B, sw.Bo_pattern);
  buildPattern(st.R, sw.R_pattern);
  buildPattern(st.S, sw.S_pattern);
}

double RiccatiIpmSolver::Workspace::rowValue(int row, const OcpVecX& xk, const OcpVecU& uk) const {
  double v = 0.0;
  for (int e = entry_begin[row]; e < entry_begin[row + 1]; ++e) {
    const RowEntry& en = entries[e];
    v += en.val * (en.col < kNx ? xk[en.col] : uk[en.col - kNx]);
  }
  return v;
}

// (gx, gu) += sign * C_k^T y_k.
void RiccatiIpmSolver::Workspace::scatterRows(int k, const VecX& y, double sign, OcpVecX& gx,
                                               OcpVecU& gu) const {
  const StageWork& sw = stage[k];
  for (int row = sw.first_row; row < sw.first_row + sw.num_rows; ++row) {
    const double yi = sign * y[row];
    for (int e = entry_begin[row]; e < entry_begin[row + 1]; ++e) {
      const RowEntry& en = entries[e];
      if (en.col < kNx) {
        gx[en.col] += en.val * yi;
      } else {
        gu[en.col - kNx] += en.val * yi;
      }
    }
  }
}

// Qt, St, Rt += C^T W C in block order, one sparse rank-one term per row.
void RiccatiIpmSolver::Workspace::addRowHessian(int k) {
  StageWork& sw = stage[k];
  for (int row = sw.first_row; row < sw.first_row + sw.num_rows; ++row) {
    const int begin = entry_begin[row];
    const int end = entry_begin[row + 1];
    for (int a = begin; a < end; ++a) {
      const double wa = w[row] * entries[a].val;
      const int ca = entries[a].col;
      for (int b = begin; b < end; ++b) {
        const int cb = entries[b].col;
        const double v = wa * entries[b].val;
        if (ca < kNx && cb < kNx) {
          sw.Qt(ca, cb) += v;
        } else if (ca >= kNx && cb >= kNx) {
          sw.Rt(sw.position[ca - kNx], sw.position[cb - kNx]) += v;
        } else if (ca >= kNx) {
          sw.St(sw.position[ca - kNx], cb) += v;
        }
      }
    }
  }
}

// Slacks at the constraint value where that is comfortably positive, else at sqrt(mu0); multipliers
// lambda = mu0 / s, so that every pair starts with s lambda = mu0 (perfectly centred).
void RiccatiIpmSolver::Workspace::initRows(double mu0) {
  const double s_min = std::sqrt(mu0);
  for (int k = 0; k <= N; ++k) {
    const OcpVecU uk = k < N ? u[k] : OcpVecU::Zero();
    for (int row = stage[k].first_row; row < stage[k].first_row + stage[k].num_rows; ++row) {
      const double g = rowValue(row, x[k], uk) - d[row];
      s[row] = std::max(g, s_min);
      lam[row] = mu0 / s[row];
    }
  }
}

// Decoupled inputs (the padding of the Riccati block included) start at their closed-form value
// -r_j / R_jj and then stay exactly there: every Newton step for them is an exact zero.
void RiccatiIpmSolver::Workspace::setDecoupledInputs(const OcpQp& problem) {
  for (int k = 0; k < N; ++k) {
    const StageWork& sw = stage[k];
    for (int i = sw.coupled; i < kNu; ++i) {
      const int j = sw.order[i];
      u[k][j] = -problem.stages[k].r[j] / problem.stages[k].R(j, j);
    }
  }
}

void RiccatiIpmSolver::Workspace::coldStart(const OcpQp& problem, double mu0) {
  x[0] = problem.x0;
  for (int k = 0; k < N; ++k) {
    x[k + 1].setZero();
    u[k].setZero();
    pi[k].setZero();
  }
  setDecoupledInputs(problem);
  initRows(mu0);
}

void RiccatiIpmSolver::Workspace::warmStart(const OcpQp& problem, const OcpSolution& start, double mu0) {
  x[0] = problem.x0;
  for (int k = 0; k < N; ++k) {
    x[k + 1] = start.x[k + 1];
    u[k] = start.u[k];
    const bool pi_ok = start.pi.size() == static_cast<size_t>(N) && start.pi[k].allFinite();
    pi[k] = pi_ok ? start.pi[k] : OcpVecX::Zero();
  }
  setDecoupledInputs(problem);
  initRows(kWarmStartMuFactor * mu0);
}

IterateResiduals RiccatiIpmSolver::Workspace::residuals(const OcpQp& problem) {
  IterateResiduals res;
  double homogeneous = 0.0;  // max |stationarity without the cost terms| (for the certificate)
  double phi = 0.0;          // d_hat^T lambda + sum b^T pi + x0^T A_0^T pi_0
  double z_norm = 0.0;       // |(x_1.., u_0..)|_1
  for (int k = 0; k <= N; ++k) {
    const OcpStage& st = problem.stages[k];
    const StageWork& sw = stage[k];
    const OcpVecU uk = k < N ? u[k] : OcpVecU::Zero();
    for (int row = sw.first_row; row < sw.first_row + sw.num_rows; ++row) {
      rd[row] = rowValue(row, x[k], uk) - d[row] - s[row];
      res.inequality = std::max(res.inequality, std::abs(rd[row]));
      phi += d_hat[row] * lam[row];
    }
    OcpVecX gx = OcpVecX::Zero();
    OcpVecU gu = OcpVecU::Zero();
    scatterRows(k, lam, -1.0, gx, gu);
    if (k > 0) gx -= pi[k - 1];
    if (k < N) {
      addTransposeTimes(sw.A_pattern, pi[k], gx);
      addTransposeTimes(sw.Bo_pattern, pi[k], gu);
      rb[k] = st.b - x[k + 1];
      addTimes(sw.A_pattern, x[k], rb[k]);
      addTimes(sw.Bo_pattern, u[k], rb[k]);
      res.equality = std::max(res.equality, rb[k].cwiseAbs().maxCoeff());
      phi += st.b.dot(pi[k]);
      homogeneous = std::max(homogeneous, gu.cwiseAbs().maxCoeff());
      z_norm += u[k].lpNorm<1>();
      ru[k] = gu + st.r;
      addTimes(sw.R_pattern, u[k], ru[k]);
      addTimes(sw.S_pattern, x[k], ru[k]);
      res.stationarity = std::max(res.stationarity, ru[k].cwiseAbs().maxCoeff());
    }
    if (k == 0) {
      phi += (st.A * problem.x0).dot(pi[0]);
      continue;  // x_0 is data: no stationarity condition
    }
    homogeneous = std::max(homogeneous, gx.cwiseAbs().maxCoeff());
    z_norm += x[k].lpNorm<1>();
    rx[k] = gx + st.q;
    addTimes(sw.Q_pattern, x[k], rx[k]);
    if (k < N) addTransposeTimes(sw.S_pattern, u[k], rx[k]);
    res.stationarity = std::max(res.stationarity, rx[k].cwiseAbs().maxCoeff());
  }
  if (M > 0) res.complementarity = s.dot(lam) / M;
  res.finite = std::isfinite(res.stationarity) && std::isfinite(res.equality) &&
               std::isfinite(res.inequality) && std::isfinite(res.complementarity) && std::isfinite(phi);
  // Farkas: for any feasible z, phi <= sum lambda^T C z - pi^T (dynamics part of z) = -z^T h, so
  // |z|_1 >= phi / |h|_inf. A positive phi that pushes this bound far beyond the iterate proves that
  // there is no feasible point of any reasonable size.
  res.infeasible = res.finite && phi > 0.0 && phi > kCertificateRatio * homogeneous * (1.0 + z_norm);
  return res;
}

// ---------------------------------------------------------------------------------------------------------
// Riccati recursion on an input block of compile-time size NA.

namespace {

template <int NA>
struct BlockRiccati {
  using VecA = Eigen::Matrix<double, NA, 1>;
  using MatAA = Eigen::Matrix<double, NA, NA>;
  using MatAX = Eigen::Matrix<double, NA, kNx>;
  using MatXA = Eigen::Matrix<double, kNx, NA>;

  // P_k from P_{k+1}: H_uu = R~ + B^T P B = L L^T, H_ux = S~ + B^T P A, Y = L^{-1} H_ux and
  // P_k = Q~ + A^T P A - Y^T Y (= Q~ + A^T P A + H_ux^T K with K = -H_uu^{-1} H_ux = -L^{-T} Y). Y is kept
  // transposed (Yt, 12 x NA) so that the triangular solve and Y^T Y run on contiguous columns. Since P is
  // symmetric, B^T P B = (P B)^T B, A^T P B = (P A)^T B and A^T P A = (P A)^T A: A or B is always the right
  // factor and its zeros are skipped. need_p is false at k = 0 (P_0 is never used).
  static bool factor(const OcpMatXX& P_next, StageWork& sw, bool need_p, double reg) {
    OcpMatXX PA;
    sparseProduct(P_next, sw.A_pattern, OcpMatXX::Zero(), PA);
    MatXA PB;
    sparseProduct(P_next, sw.B_pattern, MatXA::Zero(), PB);
    const MatAX PBt = PB.transpose();
    const OcpMatXX PAt = PA.transpose();
    MatAA H;
    sparseProduct(PBt, sw.B_pattern, sw.Rt.template topLeftCorner<NA, NA>(), H);
    H.diagonal().array() += reg;
    MatXA Yt;
    sparseProduct(PAt, sw.B_pattern, sw.St.template topRows<NA>().transpose(), Yt);  // H_ux^T
    const Eigen::LLT<MatAA> llt(H);
    if (llt.info() != Eigen::Success) return false;
    const MatAA& L = llt.matrixLLT();
    for (int i = 0; i < NA; ++i) {
      if (!(L(i, i) * L(i, i) > kPivotTol * sw.R(i, i))) return false;
    }
    sw.L.template topLeftCorner<NA, NA>() = L;
    // Yt L^T = H_ux^T, column by column.
    for (int i = 0; i < NA; ++i) {
      for (int k = 0; k < i; ++k) Yt.col(i) -= L(i, k) * Yt.col(k);
      Yt.col(i) /= L(i, i);
    }
    sw.Yt.template leftCols<NA>() = Yt;
    if (!need_p) return true;
    // P = Q~ + (PA)^T A - Y^T Y, each column summed in one register-held accumulator.
    for (int j = 0; j < kNx; ++j) {
      double acc[kNx];
#pragma GCC unroll 12
      for (int r = 0; r < kNx; ++r) acc[r] = sw.Qt(r, j);
      addColumns<kNx>(PAt.data(), sw.A_pattern, j, acc);
      for (int i = 0; i < NA; ++i) {
        const double* __restrict y = Yt.data() + kNx * i;
        const double v = Yt(j, i);
#pragma GCC unroll 12
        for (int r = 0; r < kNx; ++r) acc[r] -= y[r] * v;
      }
      // P is symmetric: keep the lower triangle (rows >= j) and mirror it, so that rounding does not
      // accumulate an asymmetric part along the recursion.
      for (int r = j; r < kNx; ++r) sw.P(r, j) = sw.P(j, r) = acc[r];
    }
    return finite(sw.P);
  }

  // Linear terms: v = P_{k+1} r_b + p_{k+1}, h = r~_u + B^T v, l = L^{-1} h, p_k = r~_x + A^T v - Y^T l.
  static void backward(const StageWork& next, const OcpVecX& rb, StageWork& sw, bool need_p) {
    OcpVecX v = next.p;
    v += next.P.lazyProduct(rb);
    VecA l = sw.rub.template head<NA>();
    addTransposeTimes(sw.B_pattern, v, l);
    sw.L.template topLeftCorner<NA, NA>().template triangularView<Eigen::Lower>().solveInPlace(l);
    sw.l.template head<NA>() = l;
    if (!need_p) return;
    sw.p = sw.rxt;
    addTransposeTimes(sw.A_pattern, v, sw.p);
    sw.p -= sw.Yt.template leftCols<NA>().lazyProduct(l);
  }

  // du = -L^{-T} (Y dx + l), dx_{k+1} = A dx + B du + r_b, and (with_pi) dpi_k = P_{k+1} dx_{k+1} + p_{k+1}.
  static void forward(const StageWork& sw, const StageWork& next, const OcpVecX& dxk, const OcpVecX& rb,
                      bool with_pi, OcpVecU& du_block, OcpVecX& dx_next, OcpVecX& dpi) {
    VecA dua = sw.l.template head<NA>();
    dua += sw.Yt.template leftCols<NA>().transpose().lazyProduct(dxk);
    const auto L = sw.L.template topLeftCorner<NA, NA>();
    L.transpose().template triangularView<Eigen::Upper>().solveInPlace(dua);
    dua = -dua;
    du_block.template head<NA>() = dua;
    dx_next = rb;
    addTimes(sw.A_pattern, dxk, dx_next);
    addTimes(sw.B_pattern, dua, dx_next);
    if (!with_pi) return;
    dpi = next.p;
    dpi += next.P.lazyProduct(dx_next);
  }
};

}  // namespace

bool RiccatiIpmSolver::Workspace::factorize(const OcpQp& problem, double regularization) {
  for (int row = 0; row < M; ++row) w[row] = lam[row] / s[row];
  w_max = M > 0 ? w.maxCoeff() : 0.0;
  for (int k = 0; k <= N; ++k) {
    StageWork& sw = stage[k];
    sw.Qt = problem.stages[k].Q;
    if (k < N) {
      sw.St = sw.S;
      sw.Rt = sw.R;
    }
    addRowHessian(k);
  }
  stage[N].P = stage[N].Qt;
  for (int k = N - 1; k >= 0; --k) {
    const OcpMatXX& P_next = stage[k + 1].P;
    const bool need_p = k > 0;
    const bool ok = withBlock(stage[k].block, [&](auto na) {
      return BlockRiccati<decltype(na)::value>::factor(P_next, stage[k], need_p, regularization);
    });
    if (!ok) return false;
  }
  return true;
}

// Newton direction for the current rc (complementarity right-hand side), sharing the factorisation.
// Refinement needs the full direction (dpi included).
void RiccatiIpmSolver::Workspace::solveDirection(const OcpQp& problem, bool with_pi, int refinements) {
  // t = rc / s + W rd: what the eliminated rows add to the linear terms, through C^T.
  for (int row = 0; row < M; ++row) t[row] = rc[row] / s[row] + w[row] * rd[row];
  for (int k = 0; k <= N; ++k) {
    StageWork& sw = stage[k];
    sw.rxt = k > 0 ? rx[k] : OcpVecX::Zero();
    sw.rut = k < N ? ru[k] : OcpVecU::Zero();
    scatterRows(k, t, 1.0, sw.rxt, sw.rut);
  }
  lqSolve(problem, rb, with_pi, dx, du, dpi);
  rowDirection();
  // Iterative refinement on the unreduced system. Near the solution W reaches 1e12 and more, and
  // dlambda = -W (C dz + rd) - rc / s carries the rounding of C dz times W: eps W |dz|, which was the floor
  // of the stationarity residual (~1e-9). The correction (dz', dpi') solves the same LQ problem for the
  // stationarity and dynamics residuals of the step; its rows follow as ds' = C dz', dlambda' = -W ds',
  // with a rounding error of eps W |dz'|, far smaller.
  for (int i = 0; i < refinements; ++i) {
    newtonResidual();
    lqSolve(problem, eb, true, cdx, cdu, cdpi);
    for (int k = 0; k < N; ++k) {
      dx[k + 1] += cdx[k + 1];
      du[k] += cdu[k];
      dpi[k] += cdpi[k];
    }
    for (int k = 0; k <= N; ++k) {
      const OcpVecU duk = k < N ? cdu[k] : OcpVecU::Zero();
      for (int row = stage[k].first_row; row < stage[k].first_row + stage[k].num_rows; ++row) {
        const double dsi = rowValue(row, cdx[k], duk);
        ds[row] += dsi;
        dlam[row] -= w[row] * dsi;
      }
    }
  }
}

// Solves the LQ problem with stage Hessians (Qt, St, Rt), linear terms (rxt, rut) and dynamics residual
// rbv: backward pass for the linear terms of the cost-to-go, then the forward rollout.
void RiccatiIpmSolver::Workspace::lqSolve(const OcpQp& problem, const std::vector<OcpVecX>& rbv,
                                          bool with_pi, std::vector<OcpVecX>& dxv, std::vector<OcpVecU>& duv,
                                          std::vector<OcpVecX>& dpiv) {
  stage[N].p = stage[N].rxt;
  for (int k = N - 1; k >= 0; --k) {
    StageWork& sw = stage[k];
    for (int i = 0; i < kNu; ++i) sw.rub[i] = sw.rut[sw.order[i]];
    const bool need_p = k > 0;
    withBlock(sw.block, [&](auto na) {
      BlockRiccati<decltype(na)::value>::backward(stage[k + 1], rbv[k], sw, need_p);
    });
  }
  dxv[0].setZero();
  for (int k = 0; k < N; ++k) {
    const StageWork& sw = stage[k];
    OcpVecU du_block;
    const StageWork& next = stage[k + 1];
    withBlock(sw.block, [&](auto na) {
      constexpr int kBlock = decltype(na)::value;
      BlockRiccati<kBlock>::forward(sw, next, dxv[k], rbv[k], with_pi, du_block, dxv[k + 1], dpiv[k]);
    });
    for (int i = 0; i < sw.block; ++i) duv[k][sw.order[i]] = du_block[i];
    // Decoupled inputs: R_jj du_j = -r_u,j (no constraint, dynamics or cross term reaches them).
    for (int i = sw.block; i < kNu; ++i) {
      const int j = sw.order[i];
      duv[k][j] = -sw.rut[j] / problem.stages[k].R(j, j);
    }
  }
}

// Stationarity and dynamics residuals of the Newton system at the direction (dx, du, dpi, dlambda), into
// (rxt, rut) and eb: r_x + Q dx + S^T du + A^T dpi_k - dpi_{k-1} - Cx^T dlambda, and likewise for u and the
// dynamics. The row equations hold by construction of ds and dlambda.
void RiccatiIpmSolver::Workspace::newtonResidual() {
  for (int k = 0; k <= N; ++k) {
    StageWork& sw = stage[k];
    sw.rxt = k > 0 ? rx[k] : OcpVecX::Zero();
    sw.rut = k < N ? ru[k] : OcpVecU::Zero();
    scatterRows(k, dlam, -1.0, sw.rxt, sw.rut);
    if (k > 0) {
      addTimes(sw.Q_pattern, dx[k], sw.rxt);
      sw.rxt -= dpi[k - 1];
    }
    if (k == N) break;
    if (k > 0) {
      addTransposeTimes(sw.A_pattern, dpi[k], sw.rxt);
      addTransposeTimes(sw.S_pattern, du[k], sw.rxt);
    }
    addTimes(sw.R_pattern, du[k], sw.rut);
    addTimes(sw.S_pattern, dx[k], sw.rut);
    addTransposeTimes(sw.Bo_pattern, dpi[k], sw.rut);
    eb[k] = rb[k] - dx[k + 1];
    addTimes(sw.A_pattern, dx[k], eb[k]);
    addTimes(sw.Bo_pattern, du[k], eb[k]);
  }
}

// ds = C dz + rd, dlambda = -(rc + lambda ds) / s.
void RiccatiIpmSolver::Workspace::rowDirection() {
  for (int k = 0; k <= N; ++k) {
    const OcpVecU duk = k < N ? du[k] : OcpVecU::Zero();
    for (int row = stage[k].first_row; row < stage[k].first_row + stage[k].num_rows; ++row) {
      ds[row] = rowValue(row, dx[k], duk) + rd[row];
      dlam[row] = -(rc[row] + lam[row] * ds[row]) / s[row];
    }
  }
}

// Warm start when asked for and the given primal has the problem's sizes and is finite; else cold.
void RiccatiIpmSolver::Workspace::start(const OcpQp& problem, const OcpSolution& given,
                                        const RiccatiIpmSettings& settings) {
  bool warm = settings.warm_start && given.x.size() == static_cast<size_t>(N + 1) &&
              given.u.size() == static_cast<size_t>(N);
  for (int k = 0; k < N && warm; ++k) warm = given.x[k + 1].allFinite() && given.u[k].allFinite();
  if (warm) {
    warmStart(problem, given, settings.mu0);
  } else {
    coldStart(problem, settings.mu0);
  }
}

// Fraction-to-the-boundary step along (ds, dlambda), at most 1.
double RiccatiIpmSolver::Workspace::boundaryStep() const {
  return std::min(1.0, kBoundaryFraction * std::min(stepToBoundary(s, ds), stepToBoundary(lam, dlam)));
}

// One Mehrotra predictor-corrector step on the current factorisation; returns the step length.
double RiccatiIpmSolver::Workspace::step(const OcpQp& problem, const RiccatiIpmSettings& settings,
                                         double mu, double residual_max) {
  const int refinements = w_max > kRefineWeight ? kRefinements : 0;
  // Predictor (affine scaling): rc = s o lambda. Without rows it is the Newton step of an
  // equality-constrained QP, taken in full.
  rc = s.cwiseProduct(lam);
  solveDirection(problem, M == 0, M == 0 ? refinements : 0);
  double alpha = 1.0;
  if (M > 0) {
    const double alpha_aff = std::min(stepToBoundary(s, ds), stepToBoundary(lam, dlam));
    const double mu_aff = (s + alpha_aff * ds).dot(lam + alpha_aff * dlam) / M;
    const double sigma = std::clamp(std::pow(mu_aff / mu, 3), 0.0, 1.0);
    // Corrector: centring plus the second-order term of s o lambda. Aim no lower than a tenth of the
    // tolerance: beyond that W = lambda / s only grows (towards 1e16) and the Riccati recursion loses the
    // accuracy that the other residuals still need.
    ds_aff = ds;
    dlam_aff = dlam;
    rc = s.cwiseProduct(lam) + ds_aff.cwiseProduct(dlam_aff);
    const double target = std::max(sigma * mu, kCentringFloor * settings.tol_complementarity);
    rc.array() -= target;
    solveDirection(problem, true, refinements);
    alpha = boundaryStep();
    // Safeguard of the second-order term. The step reduces the linear residuals by (1 - alpha) but may raise
    // the mean complementarity; once that is by far the larger part of the KKT error (residuals below
    // kSafeguardResidual mu), such a step makes no progress. On the badly scaled convex-MPC QPs (R = 8e-5
    // against Q up to 100; the force multipliers are ~1e-3 per newton on slacks of tens of newtons) the
    // Mehrotra corrector then overshoots a lateral force from one side of its friction pyramid to the other
    // and back, a 2-cycle with the mean s o lambda stuck near 1e-3 until the iteration limit (8 % of the
    // cmpc-fast solves at 1.2 m/s). The pure centring direction (no second-order term) towards the same
    // target breaks the cycle. While the residuals are comparable to mu, a growing mu is left alone: that is
    // how the multipliers of an infeasible problem grow into a certificate.
    const double mu_next = (s + alpha * ds).dot(lam + alpha * dlam) / M;
    if (residual_max <= kSafeguardResidual * mu && mu_next > mu) {
      rc = s.cwiseProduct(lam);
      rc.array() -= target;
      solveDirection(problem, true, refinements);
      alpha = boundaryStep();
    }
  }
  for (int k = 0; k < N; ++k) {
    x[k + 1] += alpha * dx[k + 1];
    u[k] += alpha * du[k];
    pi[k] += alpha * dpi[k];
  }
  s += alpha * ds;
  lam += alpha * dlam;
  return alpha;
}

void RiccatiIpmSolver::Workspace::writeSolution(OcpSolution& solution, const IterateResiduals& res,
                                                int iterations) const {
  solution.x = x;
  solution.u = u;
  solution.pi = pi;
  solution.lambda.resize(N + 1);
  solution.slack.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    solution.lambda[k] = lam.segment(stage[k].first_row, stage[k].num_rows);
    solution.slack[k] = s.segment(stage[k].first_row, stage[k].num_rows);
  }
  solution.iterations = iterations;
  solution.max_residual_stationarity = res.stationarity;
  solution.max_residual_equality = res.equality;
  solution.max_residual_inequality = res.inequality;
  solution.complementarity = res.complementarity;
}

// ---------------------------------------------------------------------------------------------------------

RiccatiIpmSolver::RiccatiIpmSolver(RiccatiIpmSettings settings) : settings_(settings) {}

QpStatus RiccatiIpmSolver::solve(const OcpQp& problem, OcpSolution& solution) {
  // A copied solver shares the workspace pointer: give each copy its own on first use.
  if (!work_ || work_.use_count() != 1) work_ = std::make_shared<Workspace>();
  Workspace& w = *work_;
  if (!validSettings(settings_) || !validProblem(problem)) {
    solution = OcpSolution{};
    solution.status = QpStatus::kInvalidProblem;
    return solution.status;
  }
  w.setup(problem);
  w.start(problem, solution, settings_);
  QpStatus status = QpStatus::kMaxIterations;
  IterateResiduals res;
  int iter = 0;
  for (int stalled = 0;; ++iter) {
    res = w.residuals(problem);
    if (!res.finite) break;
    if (converged(res, settings_)) {
      status = QpStatus::kSolved;
      break;
    }
    if (res.infeasible) {
      status = QpStatus::kInfeasible;
      break;
    }
    if (iter >= settings_.max_iterations || stalled >= kStallIterations) break;
    if (!w.factorize(problem, settings_.regularization)) {
      // At the first iteration the barrier terms are moderate: H_uu not positive definite means a non-convex
      // problem. Later it is a numerical breakdown (W ~ 1e16 when far tighter tolerances than the default
      // are asked for) on a problem that was factorised before: keep the last iterate.
      if (iter == 0) status = QpStatus::kInvalidProblem;
      break;
    }
    const double residual_max = std::max({res.stationarity, res.equality, res.inequality});
    const double alpha = w.step(problem, settings_, res.complementarity, residual_max);
    stalled = alpha < kStallStep ? stalled + 1 : 0;
  }
  if (status == QpStatus::kInvalidProblem) {
    solution = OcpSolution{};  // as for the data checks: nothing in it is usable
  } else {
    w.writeSolution(solution, res, iter);
  }
  solution.status = status;
  return status;
}

}  // namespace quietstep::qp
