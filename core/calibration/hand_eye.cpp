// Hand-eye calibration (camera on the tool): OpenCV's closed forms, selection by held-out
// reprojection error, and a joint Ceres refinement of T_T_C and T_B_board.
#include "core/calibration/hand_eye.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "core/common/input_error.hpp"

namespace drawerbench::calibration {

namespace {

constexpr double kDeg = 180.0 / M_PI;

struct UsableSample {
  std::size_t index;  // into the caller's samples
  const HandEyeSample* sample;
  Eigen::Isometry3d T_C_board;  // from PnP on this sample alone
};

Eigen::Isometry3d make_iso(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

// Mean of rigid transforms: the quaternion eigen-average and the translations' mean.
Eigen::Isometry3d average(const std::vector<Eigen::Isometry3d>& Ts) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const auto& T : Ts) {
    const Eigen::Quaterniond q(T.linear());
    const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    M += v * v.transpose();
    t += T.translation();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d v = es.eigenvectors().col(3);
  const Eigen::Quaterniond q(v(0), v(1), v(2), v(3));
  return make_iso(q.normalized().toRotationMatrix(), t / static_cast<double>(Ts.size()));
}

Eigen::Isometry3d board_in_base(const std::vector<const UsableSample*>& use,
                                const Eigen::Isometry3d& T_T_C) {
  std::vector<Eigen::Isometry3d> Ts;
  for (const UsableSample* u : use) Ts.push_back(u->sample->T_B_T * T_T_C * u->T_C_board);
  return average(Ts);
}

// Per-sample residuals (pixels) with the board's pose predicted from T_T_C and T_B_board.
std::pair<double, double> sample_error(const UsableSample& u, const CameraIntrinsics& k,
                                       const Eigen::Isometry3d& T_T_C,
                                       const Eigen::Isometry3d& T_B_board) {
  const Eigen::Isometry3d T_C_board = (u.sample->T_B_T * T_T_C).inverse() * T_B_board;
  const BoardDetection& d = u.sample->detection;
  double sum = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Eigen::Vector3d p = T_C_board * d.object_points[i];
    const double e = p.z() > 1e-6 ? (k.project(p) - d.image_points[i]).norm() : 1e3;
    sum += e * e;
    worst = std::max(worst, e);
  }
  return {std::sqrt(sum / std::max<std::size_t>(1, d.size())), worst};
}

double rms_over(const std::vector<const UsableSample*>& use, const CameraIntrinsics& k,
                const Eigen::Isometry3d& T_T_C, const Eigen::Isometry3d& T_B_board) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const UsableSample* u : use) {
    const double e = sample_error(*u, k, T_T_C, T_B_board).first;
    sum += e * e * static_cast<double>(u->sample->detection.size());
    n += u->sample->detection.size();
  }
  return std::sqrt(sum / std::max<std::size_t>(1, n));
}

struct ClosedForm {
  const char* name;
  cv::HandEyeCalibrationMethod method;
};
constexpr ClosedForm kMethods[] = {{"TSAI", cv::CALIB_HAND_EYE_TSAI},
                                   {"PARK", cv::CALIB_HAND_EYE_PARK},
                                   {"HORAUD", cv::CALIB_HAND_EYE_HORAUD},
                                   {"ANDREFF", cv::CALIB_HAND_EYE_ANDREFF},
                                   {"DANIILIDIS", cv::CALIB_HAND_EYE_DANIILIDIS}};

std::optional<Eigen::Isometry3d> closed_form(const std::vector<const UsableSample*>& use,
                                             cv::HandEyeCalibrationMethod method) {
  std::vector<cv::Mat> R_g2b, t_g2b, R_t2c, t_t2c;
  for (const UsableSample* u : use) {
    cv::Mat R, t;
    cv::eigen2cv(Eigen::Matrix3d(u->sample->T_B_T.linear()), R);
    cv::eigen2cv(Eigen::Vector3d(u->sample->T_B_T.translation()), t);
    R_g2b.push_back(R);
    t_g2b.push_back(t);
    cv::Mat Rc, tc;
    cv::eigen2cv(Eigen::Matrix3d(u->T_C_board.linear()), Rc);
    cv::eigen2cv(Eigen::Vector3d(u->T_C_board.translation()), tc);
    R_t2c.push_back(Rc);
    t_t2c.push_back(tc);
  }
  cv::Mat R, t;
  try {
    cv::calibrateHandEye(R_g2b, t_g2b, R_t2c, t_t2c, R, t, method);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (R.empty() || t.empty()) return std::nullopt;
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(t, te);
  if (!Re.allFinite() || !te.allFinite()) return std::nullopt;
  // Re-orthonormalise (some methods return a slightly non-orthogonal matrix).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Re, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Ro = svd.matrixU() * svd.matrixV().transpose();
  if (Ro.determinant() < 0) return std::nullopt;
  return make_iso(Ro, te);
}

// Corner reprojection for the refinement; parameters: T_C_T and T_B_board as angle-axis +
// translation.
struct CornerResidual {
  CornerResidual(const Eigen::Isometry3d& T_T_B, const Eigen::Vector3d& point,
                 const Eigen::Vector2d& pixel, const CameraIntrinsics& intrinsics)
      : R(T_T_B.linear()), t(T_T_B.translation()), P(point), uv(pixel), k(intrinsics) {}

  template <typename T>
  bool operator()(const T* c, const T* b, T* residual) const {
    const T Pb[3] = {T(P.x()), T(P.y()), T(P.z())};
    T pB[3];
    ceres::AngleAxisRotatePoint(b, Pb, pB);
    for (int i = 0; i < 3; ++i) pB[i] += b[3 + i];
    T pT[3];
    for (int r = 0; r < 3; ++r) {
      pT[r] = T(R(r, 0)) * pB[0] + T(R(r, 1)) * pB[1] + T(R(r, 2)) * pB[2] + T(t(r));
    }
    T pC[3];
    ceres::AngleAxisRotatePoint(c, pT, pC);
    for (int i = 0; i < 3; ++i) pC[i] += c[3 + i];
    const T x = pC[0] / pC[2], y = pC[1] / pC[2];
    const T r2 = x * x + y * y;
    const auto& d = k.distortion;
    const T radial = T(1.0) + r2 * (T(d[0]) + r2 * (T(d[1]) + r2 * T(d[4])));
    const T xd = x * radial + T(2.0 * d[2]) * x * y + T(d[3]) * (r2 + T(2.0) * x * x);
    const T yd = y * radial + T(d[2]) * (r2 + T(2.0) * y * y) + T(2.0 * d[3]) * x * y;
    residual[0] = T(k.fx) * xd + T(k.cx) - T(uv.x());
    residual[1] = T(k.fy) * yd + T(k.cy) - T(uv.y());
    return true;
  }

  Eigen::Matrix3d R;
  Eigen::Vector3d t, P;
  Eigen::Vector2d uv;
  CameraIntrinsics k;
};

void to_params(const Eigen::Isometry3d& T, double* p) {
  const Eigen::AngleAxisd aa(T.linear());
  const Eigen::Vector3d v = aa.axis() * aa.angle();
  for (int i = 0; i < 3; ++i) {
    p[i] = v(i);
    p[3 + i] = T.translation()(i);
  }
}

Eigen::Isometry3d from_params(const double* p) {
  const Eigen::Vector3d v(p[0], p[1], p[2]);
  const double a = v.norm();
  const Eigen::Matrix3d R =
      a < 1e-12 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, v / a).toRotationMatrix();
  return make_iso(R, Eigen::Vector3d(p[3], p[4], p[5]));
}

struct Refined {
  Eigen::Isometry3d T_T_C, T_B_board;
  bool converged = false;
  double sigma_t = 0.0, sigma_r_deg = 0.0;
};

Refined refine(const std::vector<const UsableSample*>& use, const CameraIntrinsics& k,
               const Eigen::Isometry3d& T_T_C0, const Eigen::Isometry3d& T_B_board0, double huber) {
  double c[6], b[6];
  to_params(T_T_C0.inverse(), c);
  to_params(T_B_board0, b);
  ceres::Problem problem;
  std::size_t residuals = 0;
  for (const UsableSample* u : use) {
    const Eigen::Isometry3d T_T_B = u->sample->T_B_T.inverse();
    const BoardDetection& d = u->sample->detection;
    for (std::size_t i = 0; i < d.size(); ++i) {
      auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 2, 6, 6>(
          new CornerResidual(T_T_B, d.object_points[i], d.image_points[i], k));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(huber), c, b);
      residuals += 2;
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  Refined out;
  out.converged = summary.IsSolutionUsable();
  out.T_T_C = from_params(c).inverse();
  out.T_B_board = from_params(b);
  // Uncertainty: (J^T J)^-1 scaled by the residuals' variance, carried to T_T_C's translation
  // by a numerical Jacobian (T_T_C is the inverse of the parameterised T_C_T).
  ceres::Covariance::Options co;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{c, c}};
  if (residuals > 12 && covariance.Compute(blocks, &problem)) {
    double cov[36];
    covariance.GetCovarianceBlock(c, c, cov);
    const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> S(cov);
    const double s2 = 2.0 * summary.final_cost / static_cast<double>(residuals - 12);
    Eigen::Matrix<double, 3, 6> J;
    const Eigen::Vector3d t0 = from_params(c).inverse().translation();
    for (int j = 0; j < 6; ++j) {
      double p[6];
      std::copy(c, c + 6, p);
      p[j] += 1e-7;
      J.col(j) = (from_params(p).inverse().translation() - t0) / 1e-7;
    }
    const Eigen::Matrix3d St = J * S * J.transpose() * s2;
    out.sigma_t = std::sqrt(std::max(0.0, St.trace()));
    out.sigma_r_deg = std::sqrt(std::max(0.0, S.topLeftCorner<3, 3>().trace() * s2)) * kDeg;
  }
  return out;
}

std::string axis_name(const Eigen::Vector3d& v) {
  Eigen::Index i = 0;
  v.cwiseAbs().maxCoeff(&i);
  return std::string("the tool's ") + "xyz"[i] + " axis";
}

}  // namespace

double rotation_difference_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * kDeg;
}

double translation_difference_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

DiversityReport check_pose_diversity(const std::vector<Eigen::Isometry3d>& T_B_T,
                                     double min_rotation_deg) {
  DiversityReport r;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < T_B_T.size(); ++i) {
    for (std::size_t j = i + 1; j < T_B_T.size(); ++j) {
      // The motion between the two samples, in the tool frame of the first.
      const Eigen::AngleAxisd aa(T_B_T[i].linear().transpose() * T_B_T[j].linear());
      const double deg = aa.angle() * kDeg;
      r.max_rotation_deg = std::max(r.max_rotation_deg, deg);
      if (deg < 2.0) continue;
      scatter += deg * deg * aa.axis() * aa.axis().transpose();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (ev(2) > 0) r.axis_spread = Eigen::Vector3d(1.0, ev(1) / ev(2), ev(0) / ev(2));
  std::ostringstream hint;
  if (T_B_T.size() < 3) {
    hint << "at least 3 samples with different orientations are needed (15 recommended)";
  } else if (r.max_rotation_deg < min_rotation_deg) {
    hint << "the orientations differ by at most " << std::lround(r.max_rotation_deg)
         << " degrees; tilt the tool by at least " << min_rotation_deg
         << " degrees about its x and y axes between samples";
  } else if (r.axis_spread(1) < 0.05) {
    hint << "every rotation between samples is about nearly the same axis ("
         << axis_name(es.eigenvectors().col(2)) << "); add samples rotated about "
         << axis_name(es.eigenvectors().col(1)) << " or " << axis_name(es.eigenvectors().col(0));
  }
  r.sufficient = hint.str().empty();
  if (r.sufficient && r.axis_spread(2) < 0.02) {
    // Two axes are enough in theory; a third makes the result less sensitive to noise.
    hint << "good enough; a few samples rotated about " << axis_name(es.eigenvectors().col(0))
         << " would make it more robust";
  }
  r.hint = hint.str();
  return r;
}

HandEyeResult solve_hand_eye(const std::vector<HandEyeSample>& samples, const CameraIntrinsics& k,
                             const HandEyeOptions& o) {
  HandEyeResult result;
  std::vector<UsableSample> usable;
  std::string unusable;
  result.samples.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    result.samples[i].name =
        samples[i].name.empty() ? "sample " + std::to_string(i) : samples[i].name;
    result.samples[i].corners = samples[i].detection.size();
    const Eigen::Matrix4d m = samples[i].T_B_T.matrix();
    if (!m.allFinite()) {
      unusable += "\n  " + result.samples[i].name + ": robot pose is not finite";
      result.samples[i].outlier = true;
      continue;
    }
    const auto T_C_board = board_pose(samples[i].detection, k);
    if (!T_C_board) {
      unusable +=
          "\n  " + result.samples[i].name + ": " +
          (samples[i].detection.problem.empty() ? "no board pose" : samples[i].detection.problem);
      result.samples[i].outlier = true;
      continue;
    }
    usable.push_back({i, &samples[i], *T_C_board});
  }
  if (usable.size() < std::max<std::size_t>(o.min_samples, 3)) {
    throw InputError("hand-eye", "samples",
                     std::to_string(usable.size()) + " of " + std::to_string(samples.size()) +
                         " samples are usable, at least " +
                         std::to_string(std::max<std::size_t>(o.min_samples, 3)) + " are needed" +
                         unusable,
                     "collect more samples with the board in full view (15 recommended)");
  }
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& u : usable) poses.push_back(u.sample->T_B_T);
  result.diversity = check_pose_diversity(poses, o.min_rotation_deg);
  if (!result.diversity.sufficient) {
    throw InputError("hand-eye", "samples",
                     "the robot's orientations are degenerate: " + result.diversity.hint,
                     "collect samples with the tool tilted about different axes");
  }
  std::vector<const UsableSample*> all;
  for (const auto& u : usable) all.push_back(&u);

  // Closed forms, each judged on all samples and by leave-one-out prediction.
  double best = std::numeric_limits<double>::infinity();
  const MethodResult* best_method = nullptr;
  for (const ClosedForm& m : kMethods) {
    MethodResult mr;
    mr.method = m.name;
    const auto T = closed_form(all, m.method);
    if (!T) {
      mr.error = "OpenCV returned no solution";
      result.methods.push_back(mr);
      continue;
    }
    mr.ok = true;
    mr.T_T_C = *T;
    mr.fit_px = rms_over(all, k, *T, board_in_base(all, *T));
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t h = 0; h < all.size(); ++h) {
      std::vector<const UsableSample*> train;
      for (std::size_t j = 0; j < all.size(); ++j) {
        if (j != h) train.push_back(all[j]);
      }
      const auto Th = closed_form(train, m.method);
      const double e = Th ? sample_error(*all[h], k, *Th, board_in_base(train, *Th)).first : 1e3;
      sum += e * e * static_cast<double>(all[h]->sample->detection.size());
      n += all[h]->sample->detection.size();
    }
    mr.heldout_px = std::sqrt(sum / static_cast<double>(std::max<std::size_t>(1, n)));
    result.methods.push_back(mr);
  }
  for (const auto& mr : result.methods) {
    if (mr.ok && mr.heldout_px < best) {
      best = mr.heldout_px;
      best_method = &mr;
    }
  }
  if (best_method == nullptr) {
    throw InputError("hand-eye", "samples", "none of OpenCV's five methods found a solution",
                     "check that the robot poses belong to the images (same order, TCP pose in "
                     "the base frame)");
  }
  result.initial_method = best_method->method;
  result.method = best_method->method;
  result.T_T_C = best_method->T_T_C;
  result.T_B_board = board_in_base(all, result.T_T_C);

  std::vector<const UsableSample*> inliers = all;
  if (o.refine) {
    Refined r = refine(inliers, k, result.T_T_C, result.T_B_board, o.huber_px);
    // Outlier samples (a stale pose, a bad detection) are left out of a second refinement.
    std::vector<double> errs;
    for (const UsableSample* u : inliers)
      errs.push_back(sample_error(*u, k, r.T_T_C, r.T_B_board).first);
    std::vector<double> sorted = errs;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(o.outlier_factor * sorted[sorted.size() / 2], o.outlier_floor_px);
    std::vector<const UsableSample*> kept;
    for (std::size_t i = 0; i < inliers.size(); ++i) {
      if (errs[i] <= limit) kept.push_back(inliers[i]);
    }
    if (kept.size() < inliers.size() && kept.size() >= std::max<std::size_t>(o.min_samples, 3)) {
      inliers = kept;
      r = refine(inliers, k, r.T_T_C, r.T_B_board, o.huber_px);
    }
    if (r.converged) {
      result.T_T_C = r.T_T_C;
      result.T_B_board = r.T_B_board;
      result.method = "refined";
      result.sigma_translation_m = r.sigma_t;
      result.sigma_rotation_deg = r.sigma_r_deg;
    }
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& u : usable) {
    const auto [rms, worst] = sample_error(u, k, result.T_T_C, result.T_B_board);
    SampleResidual& sr = result.samples[u.index];
    sr.rms_px = rms;
    sr.max_px = worst;
    sr.outlier = std::find(inliers.begin(), inliers.end(), &u) == inliers.end();
    if (!sr.outlier) {
      sum += rms * rms * static_cast<double>(u.sample->detection.size());
      n += u.sample->detection.size();
    }
  }
  result.corners = n;
  result.reprojection_px = std::sqrt(sum / static_cast<double>(std::max<std::size_t>(1, n)));
  return result;
}

}  // namespace drawerbench::calibration
