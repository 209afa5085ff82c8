// SPDX-License-Identifier: Apache-2.0
// Analytic Jacobians of the residuals (paper eqs. 11-12, corrected) against Ceres' automatic
// differentiation, and the motor-frame roll/pitch manifold.
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <random>

#include "pipeline/residuals.hpp"

namespace limo::detail {
namespace {

// Residual as a function of the tangent step (dphi[3], dtrans[3], ddt[1]) around a state,
// written generically so Ceres can differentiate it.
struct PairFunctor {
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
  double dt, dt_ref;
  Eigen::Vector3d n;
  PointObservation a, b;

  template <typename T>
  Eigen::Matrix<T, 3, 1> Base(const PointObservation& o,
                              const T* dphi,
                              const T* dtr,
                              const T* ddt) const {
    T R0[9], Rd[9];
    const Eigen::Matrix3d Rq = q.toRotationMatrix();
    for (int i = 0; i < 9; ++i) R0[i] = T(Rq(i % 3, i / 3));  // column-major
    ceres::AngleAxisToRotationMatrix(dphi, Rd);               // column-major
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> A(Rd), B(R0);
    const Eigen::Matrix<T, 3, 3> R = A * B;  // Exp(dphi) * R: left, motor-frame perturbation
    const Eigen::Matrix<T, 3, 1> pm =
        R * o.p_lidar.cast<T>() + (t.cast<T>() + Eigen::Matrix<T, 3, 1>(dtr[0], dtr[1], dtr[2]));
    const T th = T(o.theta) + T(o.omega_excess) * (T(dt) + ddt[0] - T(dt_ref));
    return Eigen::Matrix<T, 3, 1>(
        cos(th) * pm.x() - sin(th) * pm.y(), sin(th) * pm.x() + cos(th) * pm.y(), pm.z());
  }
  template <typename T>
  bool operator()(const T* dphi, const T* dtr, const T* ddt, T* r) const {
    r[0] = n.cast<T>().dot(Base(a, dphi, dtr, ddt) - Base(b, dphi, dtr, ddt));
    return true;
  }
};

PointObservation RandomObservation(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PointObservation o;
  o.p_lidar = Eigen::Vector3d(u(*rng), u(*rng), u(*rng)) * 8.0;
  o.theta = 3.0 * u(*rng);
  o.omega_excess = 0.3 * u(*rng);
  return MakeObservation(o.p_lidar, o.theta, o.omega_excess);
}

// Analytic tangent Jacobian (7 columns) of a cost function with blocks (q, t, dt).
Eigen::MatrixXd TangentJacobian(
    const ceres::CostFunction& cost, double* q, double* t, double* dt, int rows) {
  double* params[3] = {q, t, dt};
  std::vector<double> r(static_cast<std::size_t>(rows));
  std::vector<double> Jq(4 * rows), Jt(3 * rows), Jd(rows);
  double* jac[3] = {Jq.data(), Jt.data(), Jd.data()};
  EXPECT_TRUE(cost.Evaluate(params, r.data(), jac));
  // Full 3-axis left perturbation Jacobian: the manifold keeps its first two columns.
  const Eigen::Matrix<double, 4, 3> P = LeftPerturbationJacobian(Eigen::Map<Eigen::Quaterniond>(q));
  Eigen::MatrixXd J(rows, 7);
  for (int i = 0; i < rows; ++i) {
    J.block<1, 3>(i, 0) = Eigen::Map<Eigen::Matrix<double, 1, 4>>(Jq.data() + 4 * i) * P;
    J.block<1, 3>(i, 3) = Eigen::Map<Eigen::Matrix<double, 1, 3>>(Jt.data() + 3 * i);
    J(i, 6) = Jd[static_cast<std::size_t>(i)];
  }
  return J;
}

template <typename Functor, int kRows>
Eigen::MatrixXd AutoJacobian(Functor* f) {
  ceres::AutoDiffCostFunction<Functor, kRows, 3, 3, 1> ad(f, ceres::DO_NOT_TAKE_OWNERSHIP);
  double z3a[3] = {0, 0, 0}, z3b[3] = {0, 0, 0}, z1[1] = {0};
  double* params[3] = {z3a, z3b, z1};
  double r[kRows], J0[3 * kRows], J1[3 * kRows], J2[kRows];
  double* jac[3] = {J0, J1, J2};
  EXPECT_TRUE(ad.Evaluate(params, r, jac));
  Eigen::MatrixXd J(kRows, 7);
  for (int i = 0; i < kRows; ++i) {
    for (int c = 0; c < 3; ++c) J(i, c) = J0[3 * i + c];
    for (int c = 0; c < 3; ++c) J(i, 3 + c) = J1[3 * i + c];
    J(i, 6) = J2[i];
  }
  return J;
}

TEST(PointPairResidual, AnalyticJacobianMatchesAutodiff) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    auto* f = new PairFunctor;
    f->q = Eigen::Quaterniond(
        Eigen::AngleAxisd(-1.05 + 0.05 * trial, Eigen::Vector3d(0.1, 1, 0.2).normalized()));
    f->t = Eigen::Vector3d(0.02, -0.03, 0.1);
    f->dt = 0.004;
    f->dt_ref = 0.001;
    f->n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    f->a = RandomObservation(&rng);
    f->b = RandomObservation(&rng);
    PointPairResidual cost(f->n, f->a, f->b, f->dt_ref);
    double q[4], t[3], dt[1] = {f->dt};
    Eigen::Map<Eigen::Quaterniond>(q).coeffs() = f->q.coeffs();
    Eigen::Map<Eigen::Vector3d> t_map(t);
    t_map = f->t;
    const Eigen::MatrixXd analytic = TangentJacobian(cost, q, t, dt, 1);
    const Eigen::MatrixXd automatic = AutoJacobian<PairFunctor, 1>(f);
    EXPECT_LT((analytic - automatic).cwiseAbs().maxCoeff(), 1e-9) << analytic << "\n" << automatic;
    // z translation is a gauge: its column is exactly zero.
    EXPECT_EQ(analytic(0, 5), 0.0);
    delete f;
  }
}

struct PlaneFunctor {
  PairFunctor base;  // state and point model
  std::vector<PointObservation> points;
  // Residuals as a function of (dphi, dtrans, ddt, normal) with the normal in ambient form.
  template <typename T>
  bool operator()(const T* dphi, const T* dtr, const T* ddt, const T* normal, T* r) const {
    const int n = static_cast<int>(points.size());
    std::vector<Eigen::Matrix<T, 3, 1>> b(static_cast<std::size_t>(n));
    Eigen::Matrix<T, 3, 1> c = Eigen::Matrix<T, 3, 1>::Zero();
    for (int j = 0; j < n; ++j) {
      b[static_cast<std::size_t>(j)] =
          base.Base(points[static_cast<std::size_t>(j)], dphi, dtr, ddt);
      c += b[static_cast<std::size_t>(j)];
    }
    c /= T(n);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> nn(normal);
    for (int j = 0; j < n; ++j) r[j] = nn.dot(b[static_cast<std::size_t>(j)] - c);
    return true;
  }
};

TEST(PointToPlaneResidual, AnalyticJacobianMatchesAutodiffInsideHuber) {
  std::mt19937 rng(5);
  PlaneFunctor f;
  f.base.q = Eigen::Quaterniond(Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitY()));
  f.base.t = Eigen::Vector3d(0.01, 0.02, 0.0);
  f.base.dt = 0.002;
  f.base.dt_ref = 0.0;
  const Eigen::Vector3d normal = Eigen::Vector3d(0, 0.6, 0.8);
  for (int j = 0; j < 6; ++j) f.points.push_back(RandomObservation(&rng));
  // A huge Huber scale keeps every residual quadratic, so the rows equal the plain residuals.
  PointToPlaneResidual cost(f.points, 1.0, 1e6, 0.0);
  double q[4], t[3], dt[1] = {f.base.dt}, n[3] = {normal.x(), normal.y(), normal.z()};
  Eigen::Map<Eigen::Quaterniond>(q).coeffs() = f.base.q.coeffs();
  Eigen::Map<Eigen::Vector3d> t_map(t);
  t_map = f.base.t;
  double* params[4] = {q, t, dt, n};
  double r[6], Jq[24], Jt[18], Jd[6], Jn[18];
  double* jac[4] = {Jq, Jt, Jd, Jn};
  ASSERT_TRUE(cost.Evaluate(params, r, jac));
  ceres::AutoDiffCostFunction<PlaneFunctor, 6, 3, 3, 1, 3> ad(&f, ceres::DO_NOT_TAKE_OWNERSHIP);
  double z3a[3] = {0, 0, 0}, z3b[3] = {0, 0, 0}, z1[1] = {0};
  double* ad_params[4] = {z3a, z3b, z1, n};
  double ar[6], A0[18], A1[18], A2[6], A3[18];
  double* ad_jac[4] = {A0, A1, A2, A3};
  ASSERT_TRUE(ad.Evaluate(ad_params, ar, ad_jac));
  const Eigen::Matrix<double, 4, 3> P = LeftPerturbationJacobian(f.base.q);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r[i], ar[i], 1e-12);
    const Eigen::RowVector3d rot = Eigen::Map<Eigen::Matrix<double, 1, 4>>(Jq + 4 * i) * P;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(rot(c), A0[3 * i + c], 1e-9);
      EXPECT_NEAR(Jt[3 * i + c], A1[3 * i + c], 1e-9);
      EXPECT_NEAR(Jn[3 * i + c], A3[3 * i + c], 1e-9);
    }
    EXPECT_NEAR(Jd[i], A2[i], 1e-9);
  }
}

TEST(PointToPlaneResidual, HuberRowsReproduceTheRobustCostAndGradient) {
  std::mt19937 rng(9);
  std::vector<PointObservation> pts;
  for (int j = 0; j < 8; ++j) pts.push_back(RandomObservation(&rng));
  const double huber = 0.5, weight = 0.7;
  PointToPlaneResidual robust(pts, weight, huber, 0.0);
  PointToPlaneResidual plain(pts, 1.0, 1e9, 0.0);
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 3).normalized();
  double q[4] = {0, 0, 0, 1}, t[3] = {0.1, 0.2, 0.3}, dt[1] = {0.0}, nn[3] = {n.x(), n.y(), n.z()};
  double* params[4] = {q, t, dt, nn};
  std::vector<double> rr(8), rp(8);
  ASSERT_TRUE(robust.Evaluate(params, rr.data(), nullptr));
  ASSERT_TRUE(plain.Evaluate(params, rp.data(), nullptr));
  int outside = 0;
  for (std::size_t j = 0; j < 8; ++j) {
    const double e = rp[j];
    const double rho = std::abs(e) <= huber ? e * e : 2 * huber * std::abs(e) - huber * huber;
    EXPECT_NEAR(rr[j] * rr[j], weight * rho, 1e-12);
    outside += std::abs(e) > huber;
  }
  EXPECT_GT(outside, 0);  // the test exercises the linear branch
}

TEST(MotorRollPitchManifold, PlusMinusAndJacobians) {
  MotorRollPitchManifold m;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(-1.047, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()));
  double x[4], y[4], d[2] = {0.01, -0.02}, back[2];
  Eigen::Map<Eigen::Quaterniond>(x).coeffs() = q0.coeffs();
  ASSERT_TRUE(m.Plus(x, d, y));
  ASSERT_TRUE(m.Minus(y, x, back));
  EXPECT_NEAR(back[0], d[0], 1e-12);
  EXPECT_NEAR(back[1], d[1], 1e-12);
  // Plus is a left rotation about motor x and y: R' R^T has no z component.
  const Eigen::Quaterniond dq = Eigen::Map<Eigen::Quaterniond>(y) * q0.conjugate();
  EXPECT_NEAR(dq.z(), 0.0, 1e-12);
  // PlusJacobian by central differences; MinusJacobian * PlusJacobian = identity.
  double P[8], M[8];
  ASSERT_TRUE(m.PlusJacobian(x, P));
  ASSERT_TRUE(m.MinusJacobian(x, M));
  for (int c = 0; c < 2; ++c) {
    double dp[2] = {0, 0}, dm[2] = {0, 0}, yp[4], ym[4];
    dp[c] = 1e-6;
    dm[c] = -1e-6;
    m.Plus(x, dp, yp);
    m.Plus(x, dm, ym);
    for (int r = 0; r < 4; ++r) EXPECT_NEAR((yp[r] - ym[r]) / 2e-6, P[2 * r + c], 1e-8);
  }
  const Eigen::Map<Eigen::Matrix<double, 4, 2, Eigen::RowMajor>> PJ(P);
  const Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> MJ(M);
  EXPECT_LT(((MJ * PJ) - Eigen::Matrix2d::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace limo::detail
