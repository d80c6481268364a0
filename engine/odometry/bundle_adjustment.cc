#include "odometry/bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>

#include "core/error.h"

namespace semap {
namespace {

// Residual of one stereo observation: left (u, v) and, when matched, the right column.
struct StereoReprojection {
  StereoReprojection(const StereoRig& rig, const StereoObservation& o)
      : fx(rig.left.fx),
        fy(rig.left.fy),
        cx(rig.left.cx),
        cy(rig.left.cy),
        bf(rig.baseline_m * rig.left.fx),
        u(o.u),
        v(o.v),
        u_right(o.u_right) {}

  template <typename T>
  bool operator()(const T* const pose, const T* const point, T* residual) const {
    // pose: angle-axis (3) then translation (3), cam_from_world.
    T p[3];
    ceres::AngleAxisRotatePoint(pose, point, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    if (p[2] < T(0.1)) p[2] = T(0.1);
    const T inv_z = T(1) / p[2];
    const T pu = T(fx) * p[0] * inv_z + T(cx);
    residual[0] = pu - T(u);
    residual[1] = T(fy) * p[1] * inv_z + T(cy) - T(v);
    residual[2] = u_right >= 0 ? (pu - T(bf) * inv_z) - T(u_right) : T(0);
    return true;
  }

  double fx, fy, cx, cy, bf, u, v, u_right;
};

std::array<double, 6> ToParameters(const Pose& cam_from_world) {
  std::array<double, 6> x{};
  const Mat3 r = cam_from_world.linear();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(r.data()), x.data());
  x[3] = cam_from_world.translation().x();
  x[4] = cam_from_world.translation().y();
  x[5] = cam_from_world.translation().z();
  return x;
}

Pose FromParameters(const std::array<double, 6>& x) {
  Mat3 r;
  ceres::AngleAxisToRotationMatrix(x.data(), ceres::ColumnMajorAdapter3x3(r.data()));
  Pose pose = Pose::Identity();
  pose.linear() = r;
  pose.translation() = Vec3(x[3], x[4], x[5]);
  return pose;
}

}  // namespace

BundleSummary SolveBundle(const StereoRig& rig, BundleProblem& problem,
                          const BundleOptions& options) {
  SEMAP_CHECK(problem.fixed.size() == problem.cam_from_world.size());
  std::vector<std::array<double, 6>> poses;
  for (const Pose& p : problem.cam_from_world) poses.push_back(ToParameters(p));
  std::vector<std::array<double, 3>> points;
  for (const Vec3& p : problem.points_in_world) points.push_back({p.x(), p.y(), p.z()});

  ceres::Problem ceres_problem;
  for (const StereoObservation& o : problem.observations) {
    auto* cost = new ceres::AutoDiffCostFunction<StereoReprojection, 3, 6, 3>(
        new StereoReprojection(rig, o));
    ceres_problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_px),
                                   poses[o.frame].data(), points[o.point].data());
  }
  for (size_t i = 0; i < poses.size(); ++i) {
    if (problem.fixed[i] && ceres_problem.HasParameterBlock(poses[i].data())) {
      ceres_problem.SetParameterBlockConstant(poses[i].data());
    }
  }
  if (problem.points_fixed) {
    for (auto& point : points) {
      if (ceres_problem.HasParameterBlock(point.data())) {
        ceres_problem.SetParameterBlockConstant(point.data());
      }
    }
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = problem.points_fixed ? ceres::DENSE_QR : ceres::SPARSE_SCHUR;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.threads;
  solver.minimizer_progress_to_stdout = false;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &ceres_problem, &summary);

  for (size_t i = 0; i < poses.size(); ++i) problem.cam_from_world[i] = FromParameters(poses[i]);
  for (size_t i = 0; i < points.size(); ++i) {
    problem.points_in_world[i] = Vec3(points[i][0], points[i][1], points[i][2]);
  }
  const double n = std::max<size_t>(problem.observations.size(), 1);
  BundleSummary out;
  out.initial_rms_px = std::sqrt(2 * summary.initial_cost / n);
  out.final_rms_px = std::sqrt(2 * summary.final_cost / n);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  return out;
}

}  // namespace semap
