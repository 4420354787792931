// SPDX-License-Identifier: MIT
#include "render/scene.h"

#include <cmath>
#include <stdexcept>

namespace discsim::render {

void Scene::validate() const {
  const std::size_t n = position.size();
  if (radius.size() != n)
    throw std::invalid_argument("scene: " + std::to_string(radius.size()) + " radii for " +
                                std::to_string(n) + " beads");
  if (!velocity.empty() && velocity.size() != n)
    throw std::invalid_argument("scene: velocity size != bead count");
  if (!contacts.empty() && contacts.size() != n)
    throw std::invalid_argument("scene: contacts size != bead count");
  for (std::size_t i = 0; i < n; ++i) {
    if (!position[i].allFinite() || !std::isfinite(radius[i]) || !(radius[i] > 0.0))
      throw std::invalid_argument("scene: bead " + std::to_string(i) +
                                  " has a non-finite position or a radius <= 0");
    if (!velocity.empty() && !velocity[i].allFinite())
      throw std::invalid_argument("scene: bead " + std::to_string(i) +
                                  " has a non-finite velocity");
  }
  if (!(pan.radius > 0.0) || !(pan.depth > 0.0) || !(pan.lipRadius >= 0.0) ||
      !std::isfinite(pan.inclination) || !std::isfinite(pan.spinAngle) ||
      !std::isfinite(pan.angularSpeed) || !pan.origin.allFinite())
    throw std::invalid_argument("scene: pan geometry must be finite with radius, depth > 0");
}

}  // namespace discsim::render
