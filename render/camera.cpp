// SPDX-License-Identifier: MIT
#include "render/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace discsim::render {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

View parseView(const std::string& name) {
  if (name == "front") return View::Front;
  if (name == "side") return View::Side;
  if (name == "oblique") return View::Oblique;
  throw std::invalid_argument("view '" + name + "' unknown: front, side or oblique");
}

const char* viewName(View view) {
  switch (view) {
    case View::Front:
      return "front";
    case View::Side:
      return "side";
    case View::Oblique:
      return "oblique";
  }
  return "?";
}

Eigen::Matrix4d Camera::viewMatrix() const {
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d Camera::projectionMatrix() const {
  const double t = 1.0 / std::tan(0.5 * fovY);
  const double aspect = static_cast<double>(width) / height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = -(farPlane + nearPlane) / (farPlane - nearPlane);
  p(2, 3) = -2.0 * farPlane * nearPlane / (farPlane - nearPlane);
  p(3, 2) = -1.0;
  return p;
}

double Camera::focalPixels() const { return 0.5 * height / std::tan(0.5 * fovY); }

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector4d clip = projectionMatrix() * viewMatrix() * world.homogeneous();
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return {0.5 * (x + 1.0) * width, 0.5 * (1.0 - y) * height};
}

Camera makeCamera(const PanPose& pan, const CameraOptions& options, int width, int height) {
  if (!(options.fovDeg > 1.0 && options.fovDeg < 150.0))
    throw std::invalid_argument("field of view " + std::to_string(options.fovDeg) +
                                " deg out of range (1, 150)");
  if (!(options.distance >= 0.0) || !std::isfinite(options.distance))
    throw std::invalid_argument("camera distance must be >= 0 m (0 = automatic)");
  if (width <= 0 || height <= 0) throw std::invalid_argument("image size must be positive");
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fovY = options.fovDeg * kDeg;
  const double aspect = static_cast<double>(width) / height;
  // Half the narrower field of view: what must hold the pan.
  const double tanHalf = std::tan(0.5 * cam.fovY) * std::min(1.0, aspect);
  const double halfAngle = std::atan(tanHalf);
  const double outer = pan.radius + 2.0 * pan.lipRadius;  // the lip's outer circle
  const double depth = pan.depth;
  // The pan with room above the lip for flying beads: a sphere about the mid-depth centre.
  const double bound = std::sqrt(outer * outer + 0.25 * depth * depth);
  const Eigen::Vector3d e1 = pan.across(), e2 = pan.upSlope(), e3 = pan.axis();
  const Eigen::Vector3d mid = pan.toWorld({0.0, 0.0, 0.5 * depth});

  double distance = options.distance;
  switch (options.view) {
    case View::Front: {
      cam.target = pan.origin;
      if (distance == 0.0) distance = depth + 1.02 * outer / tanHalf;
      cam.eye = pan.origin + distance * e3;
      cam.up = e2;
      break;
    }
    case View::Side: {
      cam.target = mid;
      if (distance == 0.0) distance = 1.03 * bound / std::sin(halfAngle);
      cam.eye = mid + distance * e1;
      cam.up = Eigen::Vector3d::UnitZ();
      break;
    }
    case View::Oblique: {
      cam.target = mid;
      if (distance == 0.0) distance = 1.03 * bound / std::sin(halfAngle);
      const Eigen::Vector3d azimuth = (std::cos(35 * kDeg) * e3 + std::sin(35 * kDeg) * e1);
      Eigen::Vector3d lift =
          Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(azimuth) * azimuth;
      lift.normalize();
      const Eigen::Vector3d dir = std::cos(20 * kDeg) * azimuth + std::sin(20 * kDeg) * lift;
      cam.eye = mid + distance * dir;
      cam.up = (Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(dir) * dir).normalized();
      break;
    }
  }
  // Depth range: everything within the pan's reach of the target (beads may fly above the lip).
  const double reach = std::sqrt(outer * outer + depth * depth) + 0.1;
  cam.nearPlane = std::max(1e-3, distance - reach);
  cam.farPlane = distance + reach;
  return cam;
}

}  // namespace discsim::render
