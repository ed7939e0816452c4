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
// Cost (NMPC update, N = 24, callgrind, 3.2 M instructions): the factorisation ~50 % (products with A or B
// on the right as column axpys over their non-zeros, H_uu = L L^T, Y = L^{-1} H_ux, the lower triangle of
// P = Q~ + A^T P A - Y^T Y), the directions ~25 % (predictor, corrector and, late, one refinement: a
// backward pass and a rollout each, dense A and B products), the sparse constraint rows ~15 %, the
// residuals ~8 %, the per-solve set-up ~5 % (patterns and data checks of A, B and Q; what follows from Cx,
// Cu, R and S is cached while they stay the same, see StageWork).
#include "quietstep/qp/ocp_qp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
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

// One term of C^T W C for a stage matrix (Qt, St or Rt, column-major `index`, input rows and columns in
// block order): matrix[index] += w[first_row + row] * coeff, coeff the product of the two row entries.
struct HessianTerm {
  int row;  // local row of the stage
  int index;
  double coeff;
};

// A stage's x_k and u_k stacked, the operand of its constraint rows (RowEntry::col indexes it).
using StageVec = Eigen::Matrix<double, kNx + kNu, 1>;

inline StageVec stacked(const OcpVecX& x, const OcpVecU& u) {
  StageVec z;
  z.head<kNx>() = x;
  z.tail<kNu>() = u;
  return z;
}

// Every entry finite. x * 0 is 0 for a finite x and NaN otherwise, so the sum is exactly 0 only then: a
// branch-free, vectorised reduction (Eigen's allFinite() tests entry by entry).
template <typename Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return (m.array() * 0.0).sum() == 0.0;
}

// A matrix with 0 rows may have any column count (like the dense solver).
bool rowsConsistent(const MatX& C, Eigen::Index m, Eigen::Index cols) {
  return C.rows() == m && (m == 0 || C.cols() == cols);
}

// The data checks that need no matrix scan: sizes, and the vectors finite. The matrices are checked while
// their sparsity patterns are built (Workspace::setupStage), which reads every entry anyway.
bool validShapes(const OcpQp& problem) {
  if (problem.stages.size() < 2 || !finite(problem.x0)) return false;
  const int N = problem.horizon();
  for (int k = 0; k <= N; ++k) {
    const OcpStage& st = problem.stages[k];
    const Eigen::Index m = st.d.size();
    if (!rowsConsistent(st.Cx, m, kNx) || !finite(st.q) || !finite(st.d)) return false;
    if (k == N) break;  // A, B, b, R, S, r and Cu are unused at k = N
    if (!rowsConsistent(st.Cu, m, kNu) || !finite(st.b) || !finite(st.r)) return false;
  }
  return true;
}

bool validSettings(const RiccatiIpmSettings& s) {
  return s.max_iterations >= 0 && s.mu0 > 0.0 && std::isfinite(s.mu0) && s.regularization >= 0.0 &&
         std::isfinite(s.regularization);
}

// Input j of a stage is decoupled when only its own diagonal cost entry sees it. This is the part of the
// test that does not involve B (B's columns change with every NMPC linearisation; R, S and Cu rarely do).
bool decoupledFromRowsAndCost(const OcpStage& st, int j) {
  if (!(st.R(j, j) > 0.0)) return false;
  if (!st.S.row(j).isZero(0.0)) return false;
  if (st.Cu.rows() > 0 && !st.Cu.col(j).isZero(0.0)) return false;
  for (int i = 0; i < kNu; ++i) {
    if (i != j && (st.R(i, j) != 0.0 || st.R(j, i) != 0.0)) return false;
  }
  return true;
}

// Bitwise equality (sizes included) of a matrix with the copy kept from the previous set-up.
template <typename Derived>
bool sameAs(const Eigen::MatrixBase<Derived>& m, const Eigen::MatrixBase<Derived>& seen) {
  if (m.rows() != seen.rows() || m.cols() != seen.cols()) return false;
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(m.size());
  return bytes == 0 || std::memcmp(m.derived().data(), seen.derived().data(), bytes) == 0;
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

// NaN and infinity count as non-zeros, so finite(pattern) checks the whole matrix.
template <typename Derived>
void buildPattern(const Eigen::MatrixBase<Derived>& m, SparsePattern& pattern) {
  static_assert(Derived::SizeAtCompileTime > 0 && Derived::SizeAtCompileTime <= kNx * kNx, "fixed size");
  int nnz = 0;
  for (int j = 0; j < m.cols(); ++j) {
    pattern.col_begin[j] = nnz;
    for (int i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      if (v == 0.0) continue;
      pattern.row[nnz] = static_cast<std::uint8_t>(i);
      pattern.col[nnz] = static_cast<std::uint8_t>(j);
      pattern.val[nnz] = v;
      ++nnz;
    }
  }
  for (int j = static_cast<int>(m.cols()); j <= kNx; ++j) pattern.col_begin[j] = nnz;
  pattern.nnz = nnz;
}

// out = the pattern of the first `cols` columns of the matrix whose column i is column order[i] of `in`,
// entries in the order buildPattern would give them.
void permuteColumns(const SparsePattern& in, const std::array<int, kNu>& order, int cols, SparsePattern& out) {
  int nnz = 0;
  for (int i = 0; i < cols; ++i) {
    out.col_begin[i] = nnz;
    for (int e = in.col_begin[order[i]]; e < in.col_begin[order[i] + 1]; ++e, ++nnz) {
      out.row[nnz] = in.row[e];
      out.col[nnz] = static_cast<std::uint8_t>(i);
      out.val[nnz] = in.val[e];
    }
  }
  for (int i = cols; i <= kNx; ++i) out.col_begin[i] = nnz;
  out.nnz = nnz;
}

// The non-zeros (and hence the matrix) finite; see finite() above.
bool finite(const SparsePattern& p) {
  double z = 0.0;
  for (int e = 0; e < p.nnz; ++e) z += p.val[e] * 0.0;
  return z == 0.0;
}

// |M - M^T| <= kSymmetryTol max |M| entry-wise, from the pattern of M: an asymmetric pair has a non-zero
// entry, so comparing every non-zero with its mirror covers all pairs (and max |M| is over the non-zeros).
// M must be finite (finite(pattern) first).
template <typename Derived>
bool isSymmetric(const Eigen::MatrixBase<Derived>& m, const SparsePattern& p) {
  double max_abs = 0.0;
  for (int e = 0; e < p.nnz; ++e) max_abs = std::max(max_abs, std::abs(p.val[e]));
  const double tol = kSymmetryTol * max_abs;
  for (int e = 0; e < p.nnz; ++e) {
    if (std::abs(p.val[e] - m(p.col[e], p.row[e])) > tol) return false;
  }
  return true;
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
  OcpMatXU B;                       // B's block columns (block order; the others are not kept)
  OcpMatUX S;                       // S and R permuted to block order
  OcpMatUU R;
  SparsePattern A_pattern;          // of A
  SparsePattern B_pattern;          // of the block columns of B (block order)
  SparsePattern Bo_pattern, Q_pattern, R_pattern, S_pattern;  // of B, Q, R, S (input order), for residuals
  // Constraint rows: local row i has the entries [entry_begin[i], entry_begin[i + 1]) (ascending columns of
  // (Cx Cu), see StageVec), and C^T W C is the sum of the Hessian terms.
  std::vector<int> entry_begin;
  std::vector<RowEntry> entries;
  std::vector<HessianTerm> q_terms, s_terms, r_terms;
  // Set-up cache. Everything above that follows from Cx, Cu, R and S alone (rows, R and S patterns, which
  // inputs R, S and Cu leave decoupled) is rebuilt only when these differ bitwise from the copies kept here
  // (the NMPC's rows and input weights stay the same from one update to the next; A, B and Q do not), and
  // the block order, the permuted R and S and the Hessian terms only when the decoupled set changes too.
  bool cached = false;
  bool cached_terminal = false;
  MatX Cx_seen, Cu_seen;
  OcpMatUU R_seen;
  OcpMatUX S_seen;
  std::array<bool, kNu> free_input{};  // decoupledFromRowsAndCost() per input
  // Per iteration: Hessian with the constraint terms, Riccati factors.
  OcpMatXX Qt;
  OcpMatUX St;
  OcpMatUU Rt;
  OcpMatXX P;    // cost-to-go Hessian at x_k
  OcpMatUU L;    // Cholesky factor of H_uu (lower triangle of the block)
  OcpMatXU Yt;   // (L^{-1} H_ux)^T (block columns); the feedback gain is K = -L^{-T} Yt^T
  OcpVecX p;     // cost-to-go gradient at x_k
  OcpVecU l;     // L^{-1} h_u (block order); the feedforward is -L^{-T} l
  StageVec rt;   // linear terms of the LQ problem being solved: (x; u in input order), and u in block order
  OcpVecU rub;
};

// Row i of a stage's constraints (Cx_k Cu_k) times z = (x_k; u_k).
inline double rowValue(const StageWork& sw, int i, const StageVec& z) {
  const RowEntry* __restrict en = sw.entries.data();
  double v = 0.0;
  for (int e = sw.entry_begin[i]; e < sw.entry_begin[i + 1]; ++e) v += en[e].val * z[en[e].col];
  return v;
}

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
  std::vector<double> d;         // right-hand sides of all rows
  std::vector<double> d_hat;     // d, and d - Cx_0 x0 on the rows of stage 0 (for the certificate)
  // Iterate and directions.
  std::vector<OcpVecX> x, pi, dx, dpi, rx, rb;
  std::vector<OcpVecU> u, du, ru;
  std::vector<OcpVecX> cdx, cdpi, eb;  // iterative refinement: correction and its right-hand side
  std::vector<OcpVecU> cdu;
  VecX s, lam, ds, dlam, ds_aff, dlam_aff, rd, rc, w, t;
  double w_max = 0.0;  // max lambda_i / s_i of the current factorisation

  // Sizes the workspace and builds the problem's structure; false when the data checks fail.
  bool setup(const OcpQp& problem);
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

  void scatterRows(int k, const VecX& y, double sign, StageVec& g) const;
  void addRowHessian(int k);
  bool setupStage(const OcpStage& st, StageWork& sw, bool terminal);
  static void buildRows(const OcpStage& st, StageWork& sw, bool terminal);
  static void buildHessianTerms(StageWork& sw);
};

bool RiccatiIpmSolver::Workspace::setup(const OcpQp& problem) {
  if (!validShapes(problem)) return false;
  N = problem.horizon();
  stage.resize(N + 1);
  M = 0;
  for (int k = 0; k <= N; ++k) {
    stage[k].first_row = M;
    stage[k].num_rows = static_cast<int>(problem.stages[k].d.size());
    M += stage[k].num_rows;
    if (!setupStage(problem.stages[k], stage[k], k == N)) return false;
  }
  d.resize(M);
  d_hat.resize(M);
  for (int k = 0; k <= N; ++k) {
    const VecX& dk = problem.stages[k].d;
    std::copy(dk.data(), dk.data() + dk.size(), d.begin() + stage[k].first_row);
  }
  d_hat = d;
  for (int i = 0; i < stage[0].num_rows; ++i) d_hat[i] -= problem.stages[0].Cx.row(i).dot(problem.x0);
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
  return true;
}

// Patterns, data checks of the matrices, decoupled inputs and the block order of one stage. Cx, Cu, R and
// S equal to the last set-up's (bitwise) were checked then and keep what was built from them.
bool RiccatiIpmSolver::Workspace::setupStage(const OcpStage& st, StageWork& sw, bool terminal) {
  buildPattern(st.Q, sw.Q_pattern);
  if (!finite(sw.Q_pattern) || !isSymmetric(st.Q, sw.Q_pattern)) return false;
  const bool same = sw.cached && sw.cached_terminal == terminal && sameAs(st.Cx, sw.Cx_seen) &&
                    (terminal || (sameAs(st.Cu, sw.Cu_seen) && sameAs(st.R, sw.R_seen) && sameAs(st.S, sw.S_seen)));
  if (!same) {
    sw.cached = false;
    if (!finite(st.Cx)) return false;
    if (!terminal) {
      if (!finite(st.Cu) || !finite(st.S)) return false;
      buildPattern(st.R, sw.R_pattern);
      if (!finite(sw.R_pattern) || !isSymmetric(st.R, sw.R_pattern)) return false;
      buildPattern(st.S, sw.S_pattern);
      for (int j = 0; j < kNu; ++j) sw.free_input[j] = decoupledFromRowsAndCost(st, j);
    }
    buildRows(st, sw, terminal);
    sw.Cx_seen = st.Cx;
    if (!terminal) {
      sw.Cu_seen = st.Cu;
      sw.R_seen = st.R;
      sw.S_seen = st.S;
    }
  }
  if (terminal) {
    if (!same) buildHessianTerms(sw);
  } else {
    buildPattern(st.A, sw.A_pattern);
    buildPattern(st.B, sw.Bo_pattern);
    if (!finite(sw.A_pattern) || !finite(sw.Bo_pattern)) return false;
    // Decoupled: free of R, S and Cu, and a zero column of B.
    std::array<int, kNu> order{};
    int n_coupled = 0;
    std::array<bool, kNu> decoupled{};
    for (int j = 0; j < kNu; ++j) {
      decoupled[j] = sw.free_input[j] && sw.Bo_pattern.col_begin[j] == sw.Bo_pattern.col_begin[j + 1];
      if (!decoupled[j]) order[n_coupled++] = j;
    }
    int next = n_coupled;
    for (int j = 0; j < kNu; ++j) {
      if (decoupled[j]) order[next++] = j;
    }
    if (!same || order != sw.order || n_coupled != sw.coupled) {
      sw.order = order;
      sw.coupled = n_coupled;
      sw.block = roundUpBlock(n_coupled);
      for (int i = 0; i < kNu; ++i) {
        const int j = sw.order[i];
        sw.position[j] = i < sw.block ? i : -1;
        sw.S.row(i) = st.S.row(j);
        for (int c = 0; c < kNu; ++c) sw.R(i, c) = st.R(j, sw.order[c]);
      }
      buildHessianTerms(sw);
    }
    permuteColumns(sw.Bo_pattern, sw.order, sw.block, sw.B_pattern);
    for (int i = 0; i < sw.block; ++i) sw.B.col(i) = st.B.col(sw.order[i]);
  }
  sw.cached = true;
  sw.cached_terminal = terminal;
  return true;
}

// Sparse rows (the friction pyramid has 2 non-zeros a row), in ascending columns of (Cx Cu).
void RiccatiIpmSolver::Workspace::buildRows(const OcpStage& st, StageWork& sw, bool terminal) {
  sw.entry_begin.resize(sw.num_rows + 1);
  sw.entries.clear();
  for (int i = 0; i < sw.num_rows; ++i) {
    sw.entry_begin[i] = static_cast<int>(sw.entries.size());
    for (int c = 0; c < kNx; ++c) {
      if (st.Cx(i, c) != 0.0) sw.entries.push_back({c, st.Cx(i, c)});
    }
    if (terminal) continue;  // Cu_N is unused
    for (int c = 0; c < kNu; ++c) {
      if (st.Cu(i, c) != 0.0) sw.entries.push_back({kNx + c, st.Cu(i, c)});
    }
  }
  sw.entry_begin[sw.num_rows] = static_cast<int>(sw.entries.size());
}

// C^T W C = sum over rows of w_i c_i c_i^T: one term per pair of non-zeros of a row, split by the stage
// matrix it lands in (the x-u pairs only once, in St). Input indices in block order.
void RiccatiIpmSolver::Workspace::buildHessianTerms(StageWork& sw) {
  sw.q_terms.clear();
  sw.s_terms.clear();
  sw.r_terms.clear();
  for (int i = 0; i < sw.num_rows; ++i) {
    for (int a = sw.entry_begin[i]; a < sw.entry_begin[i + 1]; ++a) {
      const int ca = sw.entries[a].col;
      for (int b = sw.entry_begin[i]; b < sw.entry_begin[i + 1]; ++b) {
        const int cb = sw.entries[b].col;
        const double coeff = sw.entries[a].val * sw.entries[b].val;
        if (ca < kNx && cb < kNx) {
          sw.q_terms.push_back({i, ca + kNx * cb, coeff});
        } else if (ca >= kNx && cb >= kNx) {
          sw.r_terms.push_back({i, sw.position[ca - kNx] + kNu * sw.position[cb - kNx], coeff});
        } else if (ca >= kNx) {
          sw.s_terms.push_back({i, sw.position[ca - kNx] + kNu * cb, coeff});
        }
      }
    }
  }
}

// g += sign * C_k^T y_k, g = (gradient in x_k; in u_k): stacked, so that no entry needs a branch. Raw
// restrict pointers: through Eigen's and std::vector's operator[] every store to g made GCC reload the
// entries' and y's data pointers.
void RiccatiIpmSolver::Workspace::scatterRows(int k, const VecX& y, double sign, StageVec& g) const {
  const StageWork& sw = stage[k];
  const int* __restrict begin = sw.entry_begin.data();
  const RowEntry* __restrict en = sw.entries.data();
  const double* __restrict yk = y.data() + sw.first_row;
  double* __restrict gp = g.data();
  for (int i = 0; i < sw.num_rows; ++i) {
    const double yi = sign * yk[i];
    for (int e = begin[i]; e < begin[i + 1]; ++e) gp[en[e].col] += en[e].val * yi;
  }
}

// Qt, St, Rt += C^T W C in block order.
void RiccatiIpmSolver::Workspace::addRowHessian(int k) {
  StageWork& sw = stage[k];
  const double* wk = w.data() + sw.first_row;
  for (const HessianTerm& h : sw.q_terms) sw.Qt.data()[h.index] += wk[h.row] * h.coeff;
  for (const HessianTerm& h : sw.s_terms) sw.St.data()[h.index] += wk[h.row] * h.coeff;
  for (const HessianTerm& h : sw.r_terms) sw.Rt.data()[h.index] += wk[h.row] * h.coeff;
}

// Slacks at the constraint value where that is comfortably positive, else at sqrt(mu0); multipliers
// lambda = mu0 / s, so that every pair starts with s lambda = mu0 (perfectly centred).
void RiccatiIpmSolver::Workspace::initRows(double mu0) {
  const double s_min = std::sqrt(mu0);
  for (int k = 0; k <= N; ++k) {
    const StageWork& sw = stage[k];
    if (sw.num_rows == 0) continue;
    const StageVec z = stacked(x[k], k < N ? u[k] : OcpVecU::Zero());
    for (int i = 0; i < sw.num_rows; ++i) {
      const int row = sw.first_row + i;
      const double g = rowValue(sw, i, z) - d[row];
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
    if (sw.num_rows > 0) {
      const StageVec z = stacked(x[k], k < N ? u[k] : OcpVecU::Zero());
      for (int i = 0; i < sw.num_rows; ++i) {
        const int row = sw.first_row + i;
        rd[row] = rowValue(sw, i, z) - d[row] - s[row];
        res.inequality = std::max(res.inequality, std::abs(rd[row]));
        phi += d_hat[row] * lam[row];
      }
    }
    StageVec g = StageVec::Zero();
    scatterRows(k, lam, -1.0, g);
    auto gx = g.head<kNx>();
    auto gu = g.tail<kNu>();
    if (k > 0) gx -= pi[k - 1];
    if (k < N) {
      gx.noalias() += st.A.transpose().lazyProduct(pi[k]);  // dense: see BlockRiccati::backward
      addTransposeTimes(sw.Bo_pattern, pi[k], gu);
      rb[k] = st.b - x[k + 1];
      rb[k].noalias() += st.A.lazyProduct(x[k]);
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
    updateP<0>(PAt, Yt, sw);
    return finite(sw.P);
  }

  // P = Q~ + (PA)^T A - Y^T Y for columns R0 and R0 + 1, then the next pair. P is symmetric: only its lower
  // triangle is computed (rows from R0, a whole number of SSE2 pairs, the compile-time bound letting GCC
  // unroll) and mirrored, so that rounding does not accumulate an asymmetric part along the recursion. Each
  // column is summed in one register-held accumulator.
  template <int R0>
  static void updateP(const OcpMatXX& PAt, const MatXA& Yt, StageWork& sw) {
    constexpr int kRows = kNx - R0;
    for (int j = R0; j < R0 + 2; ++j) {
      double acc[kRows];
#pragma GCC unroll 12
      for (int r = 0; r < kRows; ++r) acc[r] = sw.Qt(R0 + r, j);
      const SparsePattern& A = sw.A_pattern;
      for (int e = A.col_begin[j]; e < A.col_begin[j + 1]; ++e) {
        const double* __restrict x = PAt.data() + kNx * A.row[e] + R0;
        const double v = A.val[e];
#pragma GCC unroll 12
        for (int r = 0; r < kRows; ++r) acc[r] += x[r] * v;
      }
      for (int i = 0; i < NA; ++i) {
        const double* __restrict y = Yt.data() + kNx * i + R0;
        const double v = Yt(j, i);
#pragma GCC unroll 12
        for (int r = 0; r < kRows; ++r) acc[r] -= y[r] * v;
      }
      for (int r = j - R0; r < kRows; ++r) sw.P(R0 + r, j) = sw.P(j, R0 + r) = acc[r];
    }
    if constexpr (R0 + 2 < kNx) updateP<R0 + 2>(PAt, Yt, sw);
  }

  // Linear terms: v = P_{k+1} r_b + p_{k+1}, h = r~_u + B^T v, l = L^{-1} h, p_k = r~_x + A^T v - Y^T l.
  // The products with A and B are dense here: per non-zero the sparse form costs a scalar multiply-add and
  // two index loads, so at the SRB's density (A ~40 % non-zero, B's block ~30 %) the vectorised dense
  // product is half the instructions.
  static void backward(const StageWork& next, const OcpMatXX& A, const OcpVecX& rb, StageWork& sw,
                       bool need_p) {
    OcpVecX v = next.p;
    v.noalias() += next.P.lazyProduct(rb);
    VecA l = sw.rub.template head<NA>();
    l.noalias() += sw.B.template leftCols<NA>().transpose().lazyProduct(v);
    sw.L.template topLeftCorner<NA, NA>().template triangularView<Eigen::Lower>().solveInPlace(l);
    sw.l.template head<NA>() = l;
    if (!need_p) return;
    sw.p = sw.rt.template head<kNx>();
    sw.p.noalias() += A.transpose().lazyProduct(v);
    sw.p.noalias() -= sw.Yt.template leftCols<NA>().lazyProduct(l);
  }

  // du = -L^{-T} (Y dx + l), dx_{k+1} = A dx + B du + r_b, and (with_pi) dpi_k = P_{k+1} dx_{k+1} + p_{k+1}.
  static void forward(const StageWork& sw, const StageWork& next, const OcpMatXX& A, const OcpVecX& dxk,
                      const OcpVecX& rb, bool with_pi, OcpVecU& du_block, OcpVecX& dx_next, OcpVecX& dpi) {
    VecA dua = sw.l.template head<NA>();
    dua += sw.Yt.template leftCols<NA>().transpose().lazyProduct(dxk);
    const auto L = sw.L.template topLeftCorner<NA, NA>();
    L.transpose().template triangularView<Eigen::Upper>().solveInPlace(dua);
    dua = -dua;
    du_block.template head<NA>() = dua;
    dx_next = rb;
    dx_next.noalias() += A.lazyProduct(dxk);
    dx_next.noalias() += sw.B.template leftCols<NA>().lazyProduct(dua);
    if (!with_pi) return;
    dpi = next.p;
    dpi.noalias() += next.P.lazyProduct(dx_next);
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
    sw.rt.head<kNx>() = k > 0 ? rx[k] : OcpVecX::Zero();
    sw.rt.tail<kNu>() = k < N ? ru[k] : OcpVecU::Zero();
    scatterRows(k, t, 1.0, sw.rt);
  }
  lqSolve(problem, rb, with_pi, dx, du, dpi);
  rowDirection();
  // Iterative refinement on the unreduced system. Near the solution W reaches 1e12 and more, and
  // dlambda = -W (C dz + rd) - rc / s carries the rounding of C dz times W: eps W |dz|, which was the floor
  // of the stationarity residual (~1e-9). The correction (dz', dpi') solves the same LQ problem for the
  // stationarity and dynamics residuals of the step; its rows follow as ds' = C dz', dlambda' = -W ds',
  // with a rounding error of eps W |dz'|, far smaller.
  for (int pass = 0; pass < refinements; ++pass) {
    newtonResidual();
    lqSolve(problem, eb, true, cdx, cdu, cdpi);
    for (int k = 0; k < N; ++k) {
      dx[k + 1] += cdx[k + 1];
      du[k] += cdu[k];
      dpi[k] += cdpi[k];
    }
    for (int k = 0; k <= N; ++k) {
      const StageWork& sw = stage[k];
      if (sw.num_rows == 0) continue;
      const StageVec z = stacked(cdx[k], k < N ? cdu[k] : OcpVecU::Zero());
      for (int i = 0; i < sw.num_rows; ++i) {
        const int row = sw.first_row + i;
        const double dsi = rowValue(sw, i, z);
        ds[row] += dsi;
        dlam[row] -= w[row] * dsi;
      }
    }
  }
}

// Solves the LQ problem with stage Hessians (Qt, St, Rt), linear terms rt and dynamics residual
// rbv: backward pass for the linear terms of the cost-to-go, then the forward rollout.
void RiccatiIpmSolver::Workspace::lqSolve(const OcpQp& problem, const std::vector<OcpVecX>& rbv,
                                          bool with_pi, std::vector<OcpVecX>& dxv, std::vector<OcpVecU>& duv,
                                          std::vector<OcpVecX>& dpiv) {
  stage[N].p = stage[N].rt.head<kNx>();
  for (int k = N - 1; k >= 0; --k) {
    StageWork& sw = stage[k];
    for (int i = 0; i < kNu; ++i) sw.rub[i] = sw.rt[kNx + sw.order[i]];
    const bool need_p = k > 0;
    withBlock(sw.block, [&](auto na) {
      BlockRiccati<decltype(na)::value>::backward(stage[k + 1], problem.stages[k].A, rbv[k], sw, need_p);
    });
  }
  dxv[0].setZero();
  for (int k = 0; k < N; ++k) {
    const StageWork& sw = stage[k];
    OcpVecU du_block;
    const StageWork& next = stage[k + 1];
    withBlock(sw.block, [&](auto na) {
      constexpr int kBlock = decltype(na)::value;
      BlockRiccati<kBlock>::forward(sw, next, problem.stages[k].A, dxv[k], rbv[k], with_pi, du_block, dxv[k + 1],
                                    dpiv[k]);
    });
    for (int i = 0; i < sw.block; ++i) duv[k][sw.order[i]] = du_block[i];
    // Decoupled inputs: R_jj du_j = -r_u,j (no constraint, dynamics or cross term reaches them).
    for (int i = sw.block; i < kNu; ++i) {
      const int j = sw.order[i];
      duv[k][j] = -sw.rt[kNx + j] / problem.stages[k].R(j, j);
    }
  }
}

// Stationarity and dynamics residuals of the Newton system at the direction (dx, du, dpi, dlambda), into
// rt and eb: r_x + Q dx + S^T du + A^T dpi_k - dpi_{k-1} - Cx^T dlambda, and likewise for u and the
// dynamics. The row equations hold by construction of ds and dlambda.
void RiccatiIpmSolver::Workspace::newtonResidual() {
  for (int k = 0; k <= N; ++k) {
    StageWork& sw = stage[k];
    sw.rt.head<kNx>() = k > 0 ? rx[k] : OcpVecX::Zero();
    sw.rt.tail<kNu>() = k < N ? ru[k] : OcpVecU::Zero();
    scatterRows(k, dlam, -1.0, sw.rt);
    auto rxt = sw.rt.head<kNx>();
    auto rut = sw.rt.tail<kNu>();
    if (k > 0) {
      addTimes(sw.Q_pattern, dx[k], rxt);
      rxt -= dpi[k - 1];
    }
    if (k == N) break;
    if (k > 0) {
      addTransposeTimes(sw.A_pattern, dpi[k], rxt);
      addTransposeTimes(sw.S_pattern, du[k], rxt);
    }
    addTimes(sw.R_pattern, du[k], rut);
    addTimes(sw.S_pattern, dx[k], rut);
    addTransposeTimes(sw.Bo_pattern, dpi[k], rut);
    eb[k] = rb[k] - dx[k + 1];
    addTimes(sw.A_pattern, dx[k], eb[k]);
    addTimes(sw.Bo_pattern, du[k], eb[k]);
  }
}

// ds = C dz + rd, dlambda = -(rc + lambda ds) / s.
void RiccatiIpmSolver::Workspace::rowDirection() {
  for (int k = 0; k <= N; ++k) {
    const StageWork& sw = stage[k];
    if (sw.num_rows == 0) continue;
    const StageVec z = stacked(dx[k], k < N ? du[k] : OcpVecU::Zero());
    for (int i = 0; i < sw.num_rows; ++i) {
      const int row = sw.first_row + i;
      ds[row] = rowValue(sw, i, z) + rd[row];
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
  if (!validSettings(settings_) || !w.setup(problem)) {
    solution = OcpSolution{};
    solution.status = QpStatus::kInvalidProblem;
    return solution.status;
  }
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
