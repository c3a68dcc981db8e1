#include "adjust/precision.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/cost_function.h>

// LAPACK (linked through Ceres): Cholesky factor and inverse of a symmetric
// positive definite matrix, column-major, lower triangle.
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotri_(const char* uplo, const int* n, double* a, const int* lda, int* info);
}

namespace uniat::adjust {

bool PrecisionOptions::Check(std::string* error) const {
  if (num_threads < 1 || num_threads > 1024) {
    *error = "precision: num_threads must be in [1, 1024]";
    return false;
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    *error = "precision: rank_tolerance must be in (0, 1)";
    return false;
  }
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// fn(thread, begin, end) over [0, n) in `threads` contiguous chunks.
template <typename Fn>
void ParallelFor(int n, int threads, const Fn& fn) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    fn(0, 0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    const int begin = static_cast<int>(static_cast<long>(n) * t / threads);
    const int end = static_cast<int>(static_cast<long>(n) * (t + 1) / threads);
    pool.emplace_back([&fn, t, begin, end] { fn(t, begin, end); });
  }
  for (std::thread& th : pool) th.join();
}

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

bool Precision::Compute(const ceres::Problem& problem, const std::vector<double*>& points,
                        const std::vector<double*>& others, const PrecisionOptions& options,
                        std::string* error) {
  if (!options.Check(error)) return false;
  options_ = options;
  undetermined_ = Undetermined{};
  auto start = Clock::now();
  if (!Layout(problem, points, others, error)) return false;
  if (!EvaluateJacobians(problem, error)) return false;
  if (!FormPointParts(error)) return false;
  FormS();
  seconds_normal_equations = SecondsSince(start);
  start = Clock::now();
  if (!InvertS(error)) return false;
  seconds_inverse = SecondsSince(start);
  start = Clock::now();
  FormSigma_pp();
  seconds_points = SecondsSince(start);
  return true;
}

// Offsets of the other blocks in S; every block known and sized.
bool Precision::Layout(const ceres::Problem& problem, const std::vector<double*>& points,
                       const std::vector<double*>& others, std::string* error) {
  point_index_.clear();
  other_index_.clear();
  for (size_t i = 0; i < points.size(); ++i) {
    if (!problem.HasParameterBlock(points[i]) || problem.ParameterBlockTangentSize(points[i]) != 3 ||
        problem.IsParameterBlockConstant(points[i])) {
      *error = "precision: point " + std::to_string(i) + " is not a free 3-vector of the problem";
      return false;
    }
    point_index_[points[i]] = static_cast<int>(i);
  }
  point_values_.clear();
  for (const double* p : points) point_values_.emplace_back(p[0], p[1], p[2]);
  offsets_.clear();
  sizes_.clear();
  n_c_ = 0;
  for (size_t b = 0; b < others.size(); ++b) {
    if (!problem.HasParameterBlock(others[b]) || problem.IsParameterBlockConstant(others[b]) ||
        point_index_.count(others[b]) > 0) {
      *error = "precision: block " + std::to_string(b) + " is not a free block of the problem";
      return false;
    }
    other_index_[others[b]] = static_cast<int>(b);
    offsets_.push_back(n_c_);
    sizes_.push_back(problem.ParameterBlockTangentSize(others[b]));
    n_c_ += sizes_.back();
  }
  Sigma_pp_.assign(points.size(), Eigen::Matrix3d::Zero());
  return true;
}

// The whitened Jacobian of every residual block, split into its point part
// and its other blocks (Ceres evaluates them; the loss function applied).
bool Precision::EvaluateJacobians(const ceres::Problem& problem, std::string* error) {
  residual_ids_.clear();
  problem.GetResidualBlocks(&residual_ids_);
  const int n = static_cast<int>(residual_ids_.size());
  jacobians_.assign(n, ResidualJacobian{});
  residual_of_.clear();
  for (int k = 0; k < n; ++k) residual_of_[residual_ids_[k]] = k;
  point_residuals_.assign(point_index_.size(), {});
  // Layout first (serial: it asks the problem's maps).
  std::vector<std::vector<double*>> blocks(n);
  for (int k = 0; k < n; ++k) {
    problem.GetParameterBlocksForResidualBlock(residual_ids_[k], &blocks[k]);
    ResidualJacobian& rj = jacobians_[k];
    for (double* x : blocks[k]) {
      if (auto p = point_index_.find(x); p != point_index_.end()) {
        if (rj.point >= 0) {
          *error = "precision: a residual block reaches two points (not supported)";
          return false;
        }
        rj.point = p->second;
      } else if (auto b = other_index_.find(x); b != other_index_.end()) {
        rj.blocks.push_back(b->second);
      } else if (!problem.IsParameterBlockConstant(x)) {
        *error = "precision: a residual block reaches a free block outside the lists";
        return false;
      }
    }
    if (rj.point >= 0) point_residuals_[rj.point].push_back(k);
  }
  bool ok = true;
  ParallelFor(n, options_.num_threads, [&](int, int begin, int end) {
    std::vector<RowMajor> J;
    std::vector<double*> J_ptr;
    std::vector<double> r;
    for (int k = begin; k < end; ++k) {
      const int rows = problem.GetCostFunctionForResidualBlock(residual_ids_[k])->num_residuals();
      J.assign(blocks[k].size(), RowMajor());
      J_ptr.assign(blocks[k].size(), nullptr);
      for (size_t i = 0; i < blocks[k].size(); ++i) {
        if (problem.IsParameterBlockConstant(blocks[k][i])) continue;
        J[i].resize(rows, problem.ParameterBlockTangentSize(blocks[k][i]));
        J_ptr[i] = J[i].data();
      }
      r.resize(rows);
      if (!problem.EvaluateResidualBlockAssumingParametersUnchanged(
              residual_ids_[k], /*apply_loss_function=*/true, nullptr, r.data(), J_ptr.data())) {
        ok = false;
        return;
      }
      ResidualJacobian& rj = jacobians_[k];
      rj.r = Eigen::Map<const Eigen::VectorXd>(r.data(), rows);
      for (size_t i = 0; i < blocks[k].size(); ++i) {
        if (J_ptr[i] == nullptr) continue;
        if (point_index_.count(blocks[k][i]) > 0) {
          rj.J_p = J[i];
        } else {
          rj.J_c.push_back(J[i]);
        }
      }
    }
  });
  if (!ok) *error = "precision: a residual block failed to evaluate at the solution";
  return ok;
}

// Per point: V_i⁻¹ (its pivots checked) and W_i over the blocks it meets.
bool Precision::FormPointParts(std::string* error) {
  const int num_points = static_cast<int>(point_residuals_.size());
  parts_.assign(num_points, PointPart{});
  std::vector<Undetermined> failed(std::max(1, options_.num_threads));
  ParallelFor(num_points, options_.num_threads, [&](int t, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      PointPart& part = parts_[i];
      Eigen::Matrix3d V = Eigen::Matrix3d::Zero();  // V_i = J_piᵀ J_pi
      for (int k : point_residuals_[i]) {
        const ResidualJacobian& rj = jacobians_[k];
        V += rj.J_p.transpose() * rj.J_p;
        for (size_t m = 0; m < rj.blocks.size(); ++m) {
          const int b = rj.blocks[m];
          auto it = std::find(part.blocks.begin(), part.blocks.end(), b);
          if (it == part.blocks.end()) {
            part.blocks.push_back(b);
            part.W.push_back(Eigen::MatrixXd::Zero(sizes_[b], 3));
            it = part.blocks.end() - 1;
          }
          part.W[it - part.blocks.begin()] += rj.J_c[m].transpose() * rj.J_p;  // W_i = J_cᵀ J_pi
        }
      }
      const Eigen::LLT<Eigen::Matrix3d> llt(V);
      const Eigen::Matrix3d L = llt.matrixL();
      for (int a = 0; a < 3 && failed[t].point < 0; ++a) {
        const double pivot = L(a, a) * L(a, a) / V(a, a);
        if (llt.info() != Eigen::Success || !(pivot >= options_.rank_tolerance)) {
          failed[t] = {i, -1, a, llt.info() == Eigen::Success ? pivot : 0.0};
        }
      }
      part.V_inv = llt.solve(Eigen::Matrix3d::Identity());
    }
  });
  for (const Undetermined& u : failed) {
    if (u.point >= 0 && (undetermined_.point < 0 || u.point < undetermined_.point)) undetermined_ = u;
  }
  if (undetermined_.point >= 0) {
    *error = "precision: point " + std::to_string(undetermined_.point) + " is not determined";
    return false;
  }
  return true;
}

// S = U − Σ_i W_i V_i⁻¹ W_iᵀ, lower triangle. Thread t owns the block rows
// a with a % threads == t, so no two threads write one entry.
void Precision::FormS() {
  S_.setZero(n_c_, n_c_);
  const int threads = std::max(1, std::min(options_.num_threads, static_cast<int>(sizes_.size())));
  ParallelFor(threads, threads, [&](int t, int, int) {
    auto owned = [&](int a) { return a % threads == t; };
    for (const ResidualJacobian& rj : jacobians_) {  // U = J_cᵀ J_c
      for (size_t m = 0; m < rj.blocks.size(); ++m) {
        const int a = rj.blocks[m];
        if (!owned(a)) continue;
        for (size_t l = 0; l < rj.blocks.size(); ++l) {
          const int b = rj.blocks[l];
          if (offsets_[b] > offsets_[a]) continue;
          S_.block(offsets_[a], offsets_[b], sizes_[a], sizes_[b]).noalias() +=
              rj.J_c[m].transpose() * rj.J_c[l];
        }
      }
    }
    for (const PointPart& part : parts_) {  // − W_i V_i⁻¹ W_iᵀ
      for (size_t m = 0; m < part.blocks.size(); ++m) {
        const int a = part.blocks[m];
        if (!owned(a)) continue;
        const Eigen::MatrixXd WV = part.W[m] * part.V_inv;
        for (size_t l = 0; l < part.blocks.size(); ++l) {
          const int b = part.blocks[l];
          if (offsets_[b] > offsets_[a]) continue;
          S_.block(offsets_[a], offsets_[b], sizes_[a], sizes_[b]).noalias() -=
              WV * part.W[l].transpose();
        }
      }
    }
  });
}

// Σ_cc = S⁻¹ by Cholesky (LAPACK dpotrf, dpotri), in place; the first
// relative pivot below the tolerance names the undetermined unknown.
bool Precision::InvertS(std::string* error) {
  if (n_c_ == 0) return true;
  const Eigen::VectorXd diagonal = S_.diagonal();
  const int n = n_c_;
  int info = 0;
  dpotrf_("L", &n, S_.data(), &n, &info);
  int zero = -1;
  double pivot = 0.0;
  if (info > 0) {
    zero = info - 1;  // not positive
  } else {
    for (int k = 0; k < n; ++k) {
      pivot = S_(k, k) * S_(k, k) / diagonal[k];
      if (!(pivot >= options_.rank_tolerance)) {
        zero = k;
        break;
      }
    }
  }
  if (zero >= 0 || info < 0) {
    const int b = static_cast<int>(
        std::upper_bound(offsets_.begin(), offsets_.end(), std::max(zero, 0)) - offsets_.begin() - 1);
    undetermined_ = {-1, b, std::max(zero, 0) - offsets_[b], info > 0 ? 0.0 : pivot};
    *error = "precision: unknown " + std::to_string(undetermined_.index) + " of block " +
             std::to_string(b) + " is not determined (relative pivot " +
             std::to_string(undetermined_.relative_pivot) + ")";
    S_.resize(0, 0);
    return false;
  }
  dpotri_("L", &n, S_.data(), &n, &info);
  if (info != 0) {
    *error = "precision: the inverse of the reduced system failed (LAPACK dpotri info " +
             std::to_string(info) + ")";
    return false;
  }
  for (int j = 1; j < n; ++j) {  // upper from lower
    for (int i = 0; i < j; ++i) S_(i, j) = S_(j, i);
  }
  return true;
}

// Σ_pp,i = V_i⁻¹ + V_i⁻¹ W_iᵀ Σ_cc W_i V_i⁻¹, in parallel over points.
void Precision::FormSigma_pp() {
  ParallelFor(static_cast<int>(parts_.size()), options_.num_threads, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const PointPart& part = parts_[i];
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // W_iᵀ Σ_cc W_i
      for (size_t m = 0; m < part.blocks.size(); ++m) {
        const int a = part.blocks[m];
        for (size_t l = 0; l < part.blocks.size(); ++l) {
          const int b = part.blocks[l];
          M.noalias() += part.W[m].transpose() *
                         S_.block(offsets_[a], offsets_[b], sizes_[a], sizes_[b]) * part.W[l];
        }
      }
      Sigma_pp_[i] = part.V_inv + part.V_inv * M * part.V_inv;
    }
  });
}

// J_k Q_xx J_kᵀ = J_p Σ_pp J_pᵀ + 2 sym(J_p Σ_pc J_cᵀ) + J_c Σ_cc J_cᵀ, over
// the blocks residual k reaches (Sigma_pc: its point's cross blocks, in the
// order of PointPart::blocks).
Eigen::MatrixXd Precision::CofactorOfAdjusted(int k, const std::vector<Eigen::MatrixXd>& Sigma_pc) const {
  const ResidualJacobian& rj = jacobians_[k];
  const int rows = rj.point >= 0 ? static_cast<int>(rj.J_p.rows())
                                 : (rj.J_c.empty() ? 0 : static_cast<int>(rj.J_c[0].rows()));
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(rows, rows);
  if (rj.point >= 0) {
    const PointPart& part = parts_[rj.point];
    C.noalias() += rj.J_p * Sigma_pp_[rj.point] * rj.J_p.transpose();
    for (size_t m = 0; m < rj.blocks.size(); ++m) {
      const size_t at = std::find(part.blocks.begin(), part.blocks.end(), rj.blocks[m]) - part.blocks.begin();
      const Eigen::MatrixXd X = rj.J_p * Sigma_pc[at] * rj.J_c[m].transpose();
      C += X + X.transpose();
    }
  }
  for (size_t m = 0; m < rj.blocks.size(); ++m) {
    const int a = rj.blocks[m];
    for (size_t l = 0; l < rj.blocks.size(); ++l) {
      const int b = rj.blocks[l];
      C.noalias() += rj.J_c[m] * S_.block(offsets_[a], offsets_[b], sizes_[a], sizes_[b]) *
                     rj.J_c[l].transpose();
    }
  }
  return C;
}

bool Precision::ComputeRedundancy() {
  if (S_.rows() != n_c_) return false;  // no successful Compute
  const auto start = Clock::now();
  redundancy_.assign(jacobians_.size(), Eigen::MatrixXd());
  const int num_points = static_cast<int>(parts_.size());
  ParallelFor(num_points, options_.num_threads, [&](int, int begin, int end) {
    std::vector<Eigen::MatrixXd> cross;
    for (int i = begin; i < end; ++i) {
      const PointPart& part = parts_[i];
      cross.resize(part.blocks.size());
      for (size_t m = 0; m < part.blocks.size(); ++m) cross[m] = Sigma_pc(i, part.blocks[m]);
      for (int k : point_residuals_[i]) {
        const Eigen::MatrixXd C = CofactorOfAdjusted(k, cross);
        redundancy_[k] = Eigen::MatrixXd::Identity(C.rows(), C.cols()) - C;
      }
    }
  });
  std::vector<int> pointless;
  for (size_t k = 0; k < jacobians_.size(); ++k) {
    if (jacobians_[k].point < 0) pointless.push_back(static_cast<int>(k));
  }
  const std::vector<Eigen::MatrixXd> none;
  ParallelFor(static_cast<int>(pointless.size()), options_.num_threads, [&](int, int begin, int end) {
    for (int q = begin; q < end; ++q) {
      const Eigen::MatrixXd C = CofactorOfAdjusted(pointless[q], none);
      redundancy_[pointless[q]] = Eigen::MatrixXd::Identity(C.rows(), C.cols()) - C;
    }
  });
  seconds_redundancy = SecondsSince(start);
  return true;
}

bool Precision::TransformToInnerConstraints(const std::vector<int>& datum, bool rotation,
                                            std::string* error) {
  const int m = rotation ? 7 : 4;  // translation, [rotation,] scale
  if (S_.rows() != n_c_) {
    *error = "precision: the inner constraints need a computed precision";
    return false;
  }
  const int num_points = static_cast<int>(parts_.size());
  std::vector<bool> in_datum(num_points, false);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j : datum) {
    if (j < 0 || j >= num_points) {
      *error = "precision: a datum point is not a point of the precision";
      return false;
    }
    in_datum[j] = true;
    c += point_values_[j];
  }
  if (datum.empty()) {
    *error = "precision: no datum points";
    return false;
  }
  c /= static_cast<double>(datum.size());
  double extent = 0.0;
  for (int j : datum) extent = std::max(extent, (point_values_[j] - c).norm());
  // G_i = [I | −[X_i − c]× | X_i − c] in units of the datum's extent
  // (without the rotation columns when the rotation is not a freedom).
  auto G = [&](int i) {
    const Eigen::Vector3d d = (point_values_[i] - c) / std::max(extent, 1e-300);
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(3, m);
    g.leftCols<3>().setIdentity();
    if (rotation) g.block<3, 3>(0, 3) << 0, d[2], -d[1], -d[2], 0, d[0], d[1], -d[0], 0;
    g.col(m - 1) = d;
    return g;
  };
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
  for (int j : datum) M += G(j).transpose() * G(j);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(M);
  if (!(eigen.eigenvalues()[0] > 1e-10 * eigen.eigenvalues()[m - 1])) {
    *error = "the datum points cannot fix the datum (fewer than 3, or all on one line)";
    return false;
  }
  const Eigen::MatrixXd M_inv = M.inverse();
  // Y = Σ W G through the Schur complement: r_c = −Σ_j W_j V_j⁻¹ G_j,
  // y_c = Σ_cc r_c, y_i = V_i⁻¹ (b_i − W_iᵀ y_c).
  Eigen::MatrixXd r_c = Eigen::MatrixXd::Zero(n_c_, m);
  for (int j : datum) {
    const PointPart& part = parts_[j];
    const Eigen::MatrixXd VG = part.V_inv * G(j);
    for (size_t m = 0; m < part.blocks.size(); ++m) {
      r_c.middleRows(offsets_[part.blocks[m]], sizes_[part.blocks[m]]).noalias() -= part.W[m] * VG;
    }
  }
  const Eigen::MatrixXd y_c = S_.selfadjointView<Eigen::Lower>() * r_c;
  std::vector<Eigen::MatrixXd> Y(num_points);
  ParallelFor(num_points, options_.num_threads, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const PointPart& part = parts_[i];
      Eigen::MatrixXd b = in_datum[i] ? G(i) : Eigen::MatrixXd::Zero(3, m);
      for (size_t m = 0; m < part.blocks.size(); ++m) {
        b.noalias() -= part.W[m].transpose() * y_c.middleRows(offsets_[part.blocks[m]], sizes_[part.blocks[m]]);
      }
      Y[i] = part.V_inv * b;
    }
  });
  Eigen::MatrixXd GWY = Eigen::MatrixXd::Zero(m, m);
  for (int j : datum) GWY += G(j).transpose() * Y[j];
  const Eigen::MatrixXd A = M_inv * GWY * M_inv;
  ParallelFor(num_points, options_.num_threads, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const Eigen::MatrixXd g = G(i);
      const Eigen::Matrix3d X = Y[i] * M_inv * g.transpose();
      Sigma_pp_[i] += -X - X.transpose() + g * A * g.transpose();
    }
  });
  return true;
}

double Precision::SumOfRedundancyNumbers() const {
  double sum = 0.0;
  for (const Eigen::MatrixXd& R : redundancy_) sum += R.trace();
  return sum;
}

Eigen::MatrixXd Precision::Sigma_cc(int a, int b) const {
  return S_.block(offsets_[a], offsets_[b], sizes_[a], sizes_[b]);
}

Eigen::MatrixXd Precision::Sigma_pc(int point, int b) const {
  const PointPart& part = parts_[point];
  Eigen::MatrixXd WS = Eigen::MatrixXd::Zero(3, sizes_[b]);  // W_iᵀ Σ_cc (columns of b)
  for (size_t m = 0; m < part.blocks.size(); ++m) {
    const int a = part.blocks[m];
    WS.noalias() += part.W[m].transpose() * S_.block(offsets_[a], offsets_[b], sizes_[a], sizes_[b]);
  }
  return -part.V_inv * WS;
}

}  // namespace uniat::adjust
