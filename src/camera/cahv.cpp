// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The CAHV family, written from the published equations (docs/cahv.md):
// CAHV: Yakimovsky & Cunningham, CGIP 7 (1978); CAHVOR and CAHVORE: Gennery,
// "Generalized camera calibration including fish-eye lenses", IJCV 68(3)
// (2006), section 2 (the model) and its perspective special case (L = 1,
// E = 0, which is CAHVOR). The Jacobians are the chain rule through these
// equations, with the implicit function theorem where a Newton solve sits in
// the chain (d theta = -(df/dzeta dzeta + df/dlambda dlambda) / f'(theta)).
#include "vo/camera/cahv.h"

#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

namespace vo {
namespace {

constexpr int kMaxNewtonIterations = 50;
constexpr double kAxisTolerance = 1e-6;  // |A|, |O| must be 1 within this

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

Status RequireUnit(const std::string& which, const char* name, const Eigen::Vector3d& v) {
  if (!v.allFinite()) return InvalidArgumentError(which + "." + name + " = " + Vec(v) + " is not finite");
  if (std::abs(v.norm() - 1.0) > kAxisTolerance) {
    std::ostringstream os;
    os << which << "." << name << " = " << Vec(v) << " has length " << v.norm()
       << "; it must be a unit vector (within " << kAxisTolerance << ")";
    return InvalidArgumentError(os.str());
  }
  return OkStatus();
}

Status RequireFinite(const std::string& which, const char* name, const Eigen::Vector3d& v) {
  if (!v.allFinite()) return InvalidArgumentError(which + "." + name + " = " + Vec(v) + " is not finite");
  return OkStatus();
}

// CAHV image of a vector q relative to C (Yakimovsky & Cunningham 1978):
// x = q.H / q.A, y = q.V / q.A; d(x, y)/dq = ((H - x A), (V - y A))^T / q.A.
bool CahvImage(const CahvModel& m, const Eigen::Vector3d& q, Eigen::Vector2d* pixel,
               ProjectJacobian* J) {
  const double alpha = q.dot(m.A);
  if (!(alpha > 0.0)) return false;
  const double x = q.dot(m.H) / alpha, y = q.dot(m.V) / alpha;
  *pixel = {x, y};
  if (J) {
    J->row(0) = (m.H - x * m.A).transpose() / alpha;
    J->row(1) = (m.V - y * m.A).transpose() / alpha;
  }
  return std::isfinite(x) && std::isfinite(y);
}

// The CAHV ray vector of a pixel, scaled so that r.A = 1:
// r = (H - x A) x (V - y A) / (A . (H x V)); A.r = 1 identically because the
// cross terms H x A and A x V are orthogonal to A. dr/dx = -(A x V) / k,
// dr/dy = (A x H) / k.
Eigen::Vector3d CahvRayVector(const CahvModel& m, const Eigen::Vector2d& pixel,
                              UnprojectJacobian* J) {
  const double k = m.A.dot(m.H.cross(m.V));
  const Eigen::Vector3d r = (m.H - pixel.x() * m.A).cross(m.V - pixel.y() * m.A) / k;
  if (J) {
    J->col(0) = -m.A.cross(m.V) / k;
    J->col(1) = m.A.cross(m.H) / k;
  }
  return r;
}

// d (q / |q|) / dq = (I - d d^T) / |q|.
Eigen::Matrix3d NormalizeJacobian(const Eigen::Vector3d& q) {
  const double n = q.norm();
  const Eigen::Vector3d d = q / n;
  return (Eigen::Matrix3d::Identity() - d * d.transpose()) / n;
}

// Gennery's image-side mapping chi(theta) by the linearity L and dchi/dtheta.
void Chi(double L, double theta, double* chi, double* dchi) {
  if (L > 1e-12) {
    const double c = std::cos(L * theta);
    *chi = std::tan(L * theta) / L;
    *dchi = 1.0 / (c * c);
  } else if (L < -1e-12) {
    *chi = std::sin(L * theta) / L;
    *dchi = std::cos(L * theta);
  } else {
    *chi = theta;
    *dchi = 1.0;
  }
}

// Its inverse theta(chi) and dtheta/dchi; false outside the domain.
bool Theta(double L, double chi, double* theta, double* dtheta) {
  const double lc = L * chi;
  if (L > 1e-12) {
    *theta = std::atan(lc) / L;
    *dtheta = 1.0 / (1.0 + lc * lc);
  } else if (L < -1e-12) {
    if (!(std::abs(lc) < 1.0)) return false;
    *theta = std::asin(lc) / L;
    *dtheta = 1.0 / std::sqrt(1.0 - lc * lc);
  } else {
    *theta = chi;
    *dtheta = 1.0;
  }
  return std::isfinite(*theta);
}

// Pupil polynomial e(theta) = e0 + e1 theta^2 + e2 theta^4 and its derivative.
double PupilPoly(const Eigen::Vector3d& E, double t) { return E[0] + t * t * (E[1] + t * t * E[2]); }
double PupilPolyDerivative(const Eigen::Vector3d& E, double t) {
  return t * (2.0 * E[1] + 4.0 * E[2] * t * t);
}

// Radial polynomial of CAHVORE's image side: (1 + mu(chi)) chi with
// mu = r0 + r1 chi^2 + r2 chi^4, its value and derivative in chi.
double RadialOut(const Eigen::Vector3d& R, double c) {
  return c * (1.0 + R[0] + c * c * (R[1] + c * c * R[2]));
}
double RadialOutDerivative(const Eigen::Vector3d& R, double c) {
  return 1.0 + R[0] + c * c * (3.0 * R[1] + 5.0 * R[2] * c * c);
}

// Solves RadialOut(R, c) = target for c >= 0 by Newton's method (tolerance
// 1e-14 relative, kMaxNewtonIterations). False when the polynomial is not
// increasing on the way or there is no convergence.
bool SolveRadial(const Eigen::Vector3d& R, double target, double* c, double* derivative) {
  double x = (1.0 + R[0]) > 0.0 ? target / (1.0 + R[0]) : target;
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    const double d = RadialOutDerivative(R, x);
    if (!(d > 0.0)) return false;
    const double step = (RadialOut(R, x) - target) / d;
    x -= step;
    if (!std::isfinite(x)) return false;
    if (std::abs(step) <= 1e-14 * std::max(1.0, std::abs(x))) {
      *c = x;
      *derivative = RadialOutDerivative(R, x);
      return x >= 0.0 && *derivative > 0.0;
    }
  }
  return false;
}

}  // namespace

// ---------------------------------------------------------------- CAHV ----

double CahvModel::hs() const { return A.cross(H).norm(); }
double CahvModel::hc() const { return A.dot(H); }
double CahvModel::vs() const { return A.cross(V).norm(); }
double CahvModel::vc() const { return A.dot(V); }

Status CahvModel::Validate(const std::string& which) const {
  VO_RETURN_IF_ERROR(RequireFinite(which, "C", C));
  VO_RETURN_IF_ERROR(RequireUnit(which, "A", A));
  VO_RETURN_IF_ERROR(RequireFinite(which, "H", H));
  VO_RETURN_IF_ERROR(RequireFinite(which, "V", V));
  if (!(hs() > 1e-9 * std::max(1.0, H.norm()))) {
    return InvalidArgumentError(which + ".H = " + Vec(H) + " is parallel to A: no horizontal scale");
  }
  if (!(vs() > 1e-9 * std::max(1.0, V.norm()))) {
    return InvalidArgumentError(which + ".V = " + Vec(V) + " is parallel to A: no vertical scale");
  }
  if (!(A.dot(H.cross(V)) > 0.0)) {
    return InvalidArgumentError(which + ": A.(H x V) <= 0: H, V, A must be right, down, forward");
  }
  if (width < 0 || height < 0) {
    return InvalidArgumentError(which + ": negative Dimensions " + std::to_string(width) + " " +
                                std::to_string(height));
  }
  return OkStatus();
}

bool CahvModel::Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
                        ProjectJacobian* J) const {
  return CahvImage(*this, P - C, pixel, J);
}

bool CahvModel::Unproject(const Eigen::Vector2d& pixel, CameraRay* ray,
                          UnprojectJacobian* J_dir) const {
  UnprojectJacobian Jr;
  const Eigen::Vector3d r = CahvRayVector(*this, pixel, J_dir ? &Jr : nullptr);
  ray->origin = C;
  ray->direction = r.normalized();
  if (J_dir) *J_dir = NormalizeJacobian(r) * Jr;
  return ray->direction.allFinite();
}

// -------------------------------------------------------------- CAHVOR ----

Status CahvorModel::Validate(const std::string& which) const {
  VO_RETURN_IF_ERROR(cahv.Validate(which));
  VO_RETURN_IF_ERROR(RequireUnit(which, "O", O));
  VO_RETURN_IF_ERROR(RequireFinite(which, "R", R));
  if (!(O.dot(cahv.A) > 0.0)) {
    return InvalidArgumentError(which + ".O = " + Vec(O) + " points away from A (O.A <= 0)");
  }
  return OkStatus();
}

bool CahvorModel::Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
                          ProjectJacobian* J) const {
  // Gennery's radial distortion about O: P' = P + mu lambda.
  const Eigen::Vector3d p = P - cahv.C;
  const double zeta = p.dot(O);
  if (!(zeta > 0.0)) return false;
  const Eigen::Vector3d lambda = p - zeta * O;
  const double tau = lambda.squaredNorm() / (zeta * zeta);
  const double mu = R[0] + tau * (R[1] + tau * R[2]);
  // The image radius (1 + mu) u, u = sqrt(tau), must still grow with u.
  if (!(1.0 + R[0] + tau * (3.0 * R[1] + 5.0 * R[2] * tau) > 0.0)) return false;
  const Eigen::Vector3d q = p + mu * lambda;
  ProjectJacobian Jq;
  if (!CahvImage(cahv, q, pixel, J ? &Jq : nullptr)) return false;
  if (J) {
    const Eigen::Matrix3d I_OO = Eigen::Matrix3d::Identity() - O * O.transpose();
    const Eigen::RowVector3d dtau =
        2.0 * lambda.transpose() / (zeta * zeta) - (2.0 * tau / zeta) * O.transpose();
    const double dmu_dtau = R[1] + 2.0 * R[2] * tau;
    const Eigen::Matrix3d dq = Eigen::Matrix3d::Identity() + mu * I_OO + lambda * (dmu_dtau * dtau);
    *J = Jq * dq;
  }
  return true;
}

bool CahvorModel::Unproject(const Eigen::Vector2d& pixel, CameraRay* ray,
                            UnprojectJacobian* J_dir) const {
  UnprojectJacobian Jr;
  const Eigen::Vector3d r = CahvRayVector(cahv, pixel, J_dir ? &Jr : nullptr);
  const double zeta = r.dot(O);
  if (!(zeta > 0.0)) return false;
  const Eigen::Vector3d lambda = r - zeta * O;
  const double l = lambda.norm();
  const double u_distorted = l / zeta;
  // Undistorted tangent u from u (1 + mu(u^2)) = u': the same polynomial as
  // CAHVORE's image side in chi (chi = tan theta when L = 1).
  double u = 0.0, gp = 1.0 + R[0];
  if (l > 0.0 && !SolveRadial(R, u_distorted, &u, &gp)) return false;
  if (!(gp > 0.0)) return false;
  const double m = 1.0 + R[0] + u * u * (R[1] + u * u * R[2]);  // 1 + mu
  if (!(m > 0.0)) return false;
  const Eigen::Vector3d q = zeta * O + lambda / m;
  ray->origin = cahv.C;
  ray->direction = q.normalized();
  if (J_dir) {
    const Eigen::Matrix3d OO = O * O.transpose();
    Eigen::Matrix3d dq = OO + (Eigen::Matrix3d::Identity() - OO) / m;
    if (l > 0.0) {
      const Eigen::RowVector3d du_distorted =
          lambda.transpose() / (l * zeta) - (u_distorted / zeta) * O.transpose();
      const double dm_du = u * (2.0 * R[1] + 4.0 * R[2] * u * u);
      dq -= (lambda / (m * m)) * ((dm_du / gp) * du_distorted);
    }
    *J_dir = NormalizeJacobian(q) * dq * Jr;
  }
  return ray->direction.allFinite();
}

// ------------------------------------------------------------- CAHVORE ----

Status CahvoreModel::Validate(const std::string& which) const {
  CahvorModel as_cahvor{cahv, O, R};
  VO_RETURN_IF_ERROR(as_cahvor.Validate(which));
  VO_RETURN_IF_ERROR(RequireFinite(which, "E", E));
  if (!std::isfinite(linearity) || linearity < -1.0 || linearity > 1.0) {
    std::ostringstream os;
    os << which << ".linearity = " << linearity << ". Violated constraint: -1 <= linearity <= 1";
    return InvalidArgumentError(os.str());
  }
  return OkStatus();
}

bool CahvoreModel::Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
                           ProjectJacobian* J) const {
  const Eigen::Vector3d p = P - cahv.C;
  const double zeta = p.dot(O);
  const Eigen::Vector3d lambda = p - zeta * O;
  const double l = lambda.norm();
  const Eigen::Matrix3d OO = O * O.transpose();
  const Eigen::Matrix3d I_OO = Eigen::Matrix3d::Identity() - OO;
  if (l == 0.0) {
    // On the axis: theta = 0, P' = zeta O; to first order lambda / chi =
    // zeta and 1 + mu = 1 + r0.
    if (!(zeta > 0.0)) return false;
    ProjectJacobian Jq;
    if (!CahvImage(cahv, p, pixel, J ? &Jq : nullptr)) return false;
    if (J) *J = Jq * (OO + (1.0 + R[0]) * I_OO);
    return true;
  }
  // The incidence angle: the ray from the pupil point C + s O, s sin(theta)
  // = (theta - sin(theta)) e(theta), reaches P, i.e. f(theta) = zeta sin -
  // lambda cos - (theta - sin) e(theta) = 0 (Gennery 2006).
  double theta = std::atan2(l, zeta), fp = 0.0;
  bool converged = false;
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    const double s = std::sin(theta), c = std::cos(theta);
    const double e = PupilPoly(E, theta), de = PupilPolyDerivative(E, theta);
    const double f = zeta * s - l * c - (theta - s) * e;
    fp = zeta * c + l * s - (1.0 - c) * e - (theta - s) * de;
    if (!(fp > 0.0)) return false;
    const double step = f / fp;
    theta -= step;
    if (!std::isfinite(theta)) return false;
    if (std::abs(step) < 1e-13) {
      converged = true;
      break;
    }
  }
  if (!converged || !(theta > 0.0) || !(theta < M_PI)) return false;
  if (std::abs(linearity) * theta >= M_PI / 2) return false;
  {
    // f' at the converged theta, for the implicit derivative.
    const double s = std::sin(theta), c = std::cos(theta);
    fp = zeta * c + l * s - (1.0 - c) * PupilPoly(E, theta) - (theta - s) * PupilPolyDerivative(E, theta);
    if (!(fp > 0.0)) return false;
  }
  double chi = 0.0, dchi = 0.0;
  Chi(linearity, theta, &chi, &dchi);
  if (!(chi > 0.0) || !(RadialOutDerivative(R, chi) > 0.0)) return false;
  const double mu = R[0] + chi * chi * (R[1] + chi * chi * R[2]);
  const double a = l / chi;
  const Eigen::Vector3d q = a * O + (1.0 + mu) * lambda;
  ProjectJacobian Jq;
  if (!CahvImage(cahv, q, pixel, J ? &Jq : nullptr)) return false;
  if (J) {
    const Eigen::RowVector3d dl = lambda.transpose() / l;
    const Eigen::RowVector3d dtheta =
        -(std::sin(theta) * O.transpose() - std::cos(theta) * dl) / fp;
    const Eigen::RowVector3d dchi_dp = dchi * dtheta;
    const Eigen::RowVector3d da = dl / chi - (l / (chi * chi)) * dchi_dp;
    const double dmu = chi * (2.0 * R[1] + 4.0 * R[2] * chi * chi);
    const Eigen::Matrix3d dq = O * da + (1.0 + mu) * I_OO + lambda * (dmu * dchi_dp);
    *J = Jq * dq;
  }
  return true;
}

bool CahvoreModel::Unproject(const Eigen::Vector2d& pixel, CameraRay* ray,
                             UnprojectJacobian* J_dir, UnprojectJacobian* J_origin) const {
  UnprojectJacobian Jr;
  const bool want_j = J_dir || J_origin;
  const Eigen::Vector3d r = CahvRayVector(cahv, pixel, want_j ? &Jr : nullptr);
  const double zeta = r.dot(O);
  if (!(zeta > 0.0)) return false;
  const Eigen::Vector3d lambda = r - zeta * O;
  const double l = lambda.norm();
  const Eigen::Matrix3d I_OO = Eigen::Matrix3d::Identity() - O * O.transpose();
  if (l == 0.0) {
    if (!(1.0 + R[0] > 0.0)) return false;
    ray->origin = cahv.C;
    ray->direction = O;
    if (J_dir) *J_dir = I_OO / (zeta * (1.0 + R[0])) * Jr;
    if (J_origin) J_origin->setZero();
    return true;
  }
  const double chi_distorted = l / zeta;
  double chi = 0.0, dradial = 0.0;
  if (!SolveRadial(R, chi_distorted, &chi, &dradial)) return false;
  double theta = 0.0, dtheta_dchi = 0.0;
  if (!Theta(linearity, chi, &theta, &dtheta_dchi)) return false;
  if (!(theta > 0.0) || !(theta < M_PI)) return false;
  const double st = std::sin(theta), ct = std::cos(theta);
  // Pupil shift s = (theta / sin(theta) - 1) e(theta); the factor by its
  // series near 0 (theta^2/6 + 7 theta^4/360), where the quotient cancels.
  double g = 0.0, dg = 0.0;
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    g = t2 / 6.0 + 7.0 * t2 * t2 / 360.0;
    dg = theta / 3.0 + 7.0 * t2 * theta / 90.0;
  } else {
    g = theta / st - 1.0;
    dg = (st - theta * ct) / (st * st);
  }
  const double s = g * PupilPoly(E, theta);
  const Eigen::Vector3d lhat = lambda / l;
  ray->origin = cahv.C + s * O;
  ray->direction = st * lhat + ct * O;
  if (want_j) {
    const Eigen::RowVector3d dchi_distorted =
        lhat.transpose() / zeta - (chi_distorted / zeta) * O.transpose();
    const Eigen::RowVector3d dtheta = (dtheta_dchi / dradial) * dchi_distorted;
    if (J_dir) {
      const Eigen::Matrix3d dlhat = (Eigen::Matrix3d::Identity() - lhat * lhat.transpose()) * I_OO / l;
      const Eigen::Matrix3d dd = (ct * lhat - st * O) * dtheta + st * dlhat;
      *J_dir = dd * Jr;
    }
    if (J_origin) {
      const double ds = dg * PupilPoly(E, theta) + g * PupilPolyDerivative(E, theta);
      *J_origin = (O * (ds * dtheta)) * Jr;
    }
  }
  return ray->direction.allFinite() && ray->origin.allFinite();
}

// -------------------------------------------------------------- family ----

const char* CahvKindName(CahvKind kind) {
  switch (kind) {
    case CahvKind::kCahv: return "CAHV";
    case CahvKind::kCahvor: return "CAHVOR";
    case CahvKind::kCahvore: return "CAHVORE";
  }
  return "?";
}

CahvKind CahvFamilyModel::kind() const { return static_cast<CahvKind>(model.index()); }

const CahvModel& CahvFamilyModel::cahv() const {
  if (const auto* m = std::get_if<CahvModel>(&model)) return *m;
  if (const auto* m = std::get_if<CahvorModel>(&model)) return m->cahv;
  return std::get<CahvoreModel>(model).cahv;
}

Status CahvFamilyModel::Validate(const std::string& which) const {
  return std::visit([&](const auto& m) { return m.Validate(which); }, model);
}

bool CahvFamilyModel::Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
                              ProjectJacobian* J) const {
  return std::visit([&](const auto& m) { return m.Project(P, pixel, J); }, model);
}

bool CahvFamilyModel::Unproject(const Eigen::Vector2d& pixel, CameraRay* ray) const {
  return std::visit([&](const auto& m) { return m.Unproject(pixel, ray); }, model);
}

}  // namespace vo
