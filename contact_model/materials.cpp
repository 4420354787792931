// SPDX-License-Identifier: MIT
#include "contact_model/materials.h"

#include <cmath>
#include <stdexcept>

namespace discsim {

Material glassBeads() { return Material{"glass", 2455.0, 1.0e6, 0.22}; }

Material stainlessSteel() { return Material{"stainless steel", 8000.0, 7.0e10, 0.30}; }

MaterialSet studyMeasuredSet() { return MaterialSet{}; }

namespace {
void checkMaterial(const Material& m, const std::string& key) {
  if (!(m.density > 0.0)) throw std::invalid_argument(key + ".density must be > 0 kg/m^3");
  if (!(m.shearModulus > 0.0)) throw std::invalid_argument(key + ".shear_modulus must be > 0 Pa");
  if (!(m.poissonRatio > -1.0 && m.poissonRatio < 0.5))
    throw std::invalid_argument(key + ".poisson must be in (-1, 0.5)");
}
void checkInteraction(const InteractionParams& p, const std::string& key) {
  if (!(p.restitution > 0.0 && p.restitution <= 1.0))
    throw std::invalid_argument(key + ".restitution must be in (0, 1]");
  if (!(p.staticFriction >= 0.0) || !std::isfinite(p.staticFriction))
    throw std::invalid_argument(key + ".static_friction must be >= 0");
  if (!(p.rollingFriction >= 0.0) || !std::isfinite(p.rollingFriction))
    throw std::invalid_argument(key + ".rolling_friction must be >= 0");
}
}  // namespace

void validate(const MaterialSet& set) {
  checkMaterial(set.particle, "particle");
  checkMaterial(set.wall, "wall");
  checkInteraction(set.particleParticle, "pp");
  checkInteraction(set.particleWall, "pw");
}

}  // namespace discsim
