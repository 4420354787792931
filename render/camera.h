// SPDX-License-Identifier: MIT
// The camera model: a pinhole (perspective) camera placed relative to the pan, with its
// matrices for OpenGL and the projection of world points to pixels (the tests' ground truth).
//
// Views:
//   front    the lab photo view: on the pan axis, looking along -e3 into the pan from the open
//            side, image up = e2 (up the slope), so the lowest point of the rim is at the bottom
//            centre and the direction of rotation (Omega > 0) is counter-clockwise; by default
//            at the distance where the lip's outer circle fills the frame (2 % margin).
//   side     horizontal, along -e1 (world -x) onto the pan's mid-depth centre, world z up: the
//            base and rim appear tilted by the inclination; the half of the pan nearer to the
//            camera (pan e1 > 0) is cut away so that the bed shows.
//   oblique  from above the open side, 35 deg off the axis towards +e1 and raised 20 deg.
// `distance` is from the eye to the point looked at (front: the base centre; side, oblique:
// the pan's mid-depth centre); 0 = automatic (the pan fills the frame).
#pragma once

#include <Eigen/Core>
#include <string>

#include "render/scene.h"

namespace discsim::render {

enum class View { Front, Side, Oblique };
/// "front", "side", "oblique"; throws std::invalid_argument naming the valid ones.
View parseView(const std::string& name);
const char* viewName(View view);

struct CameraOptions {
  View view = View::Front;
  double fovDeg = 20.0;   ///< vertical field of view (unit: degrees), in (1, 150); a normal lens
  double distance = 0.0;  ///< eye to target (unit: m); 0 = automatic
};

struct Camera {
  Eigen::Vector3d eye, target, up;   ///< world frame (unit: m); up is unit and normal to the view
  double fovY = 0.3490658503988659;  ///< vertical field of view (unit: rad)
  int width = 1024, height = 1024;   ///< (unit: pixels)
  double nearPlane = 0.01, farPlane = 10.0;  ///< (unit: m)

  Eigen::Matrix4d viewMatrix() const;        ///< world -> eye (OpenGL: looking along -z)
  Eigen::Matrix4d projectionMatrix() const;  ///< eye -> clip (OpenGL conventions)
  /// Focal length (unit: pixels): a unit-distance offset of 1 m seen straight on spans this.
  double focalPixels() const;
  /// Pixel coordinates of a world point: x to the right, y down from the top-left corner,
  /// pixel (i, j) covering [i, i+1) x [j, j+1) (its centre at i + 0.5, j + 0.5).
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;
};

/// The camera for a view of `pan` in an image of width x height pixels. Throws
/// std::invalid_argument for a field of view outside (1, 150) deg or a negative distance.
Camera makeCamera(const PanPose& pan, const CameraOptions& options, int width, int height);

}  // namespace discsim::render
