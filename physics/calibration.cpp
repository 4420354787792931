// SPDX-License-Identifier: MIT
#include "physics/calibration.h"

#include <cmath>
#include <stdexcept>

#include "physics/world.h"

namespace discsim {

namespace {
constexpr double kGravity = 9.81;

WorldSettings worldSettings(const CalibrationSettings& c) {
  WorldSettings s;
  s.timeStep = c.timeStep;
  s.rollingModel = c.rollingModel;
  return s;
}
}  // namespace

DropResult dropTest(const MaterialSet& ms, const CalibrationSettings& c, double height) {
  World world(ms, worldSettings(c));
  const double r = c.beadRadius;
  ParticleStore& p = world.particles();
  std::size_t bead = 0;
  bool touching = false;
  auto inContact = [&](const World& w) {
    return c.particleParticle ? w.diagnostics().contactsPP > 0 : w.diagnostics().contactsPW > 0;
  };
  if (c.particleParticle) {
    const std::size_t target = p.add(Eigen::Vector3d::Zero(), r, ms.particle.density);
    p.fix(target);
    bead = p.add(Eigen::Vector3d(0.0, 0.0, 2.0 * r + height), r, ms.particle.density);
  } else {
    PlaneWall plate;
    world.addPlane(plate);
    bead = p.add(Eigen::Vector3d(0.0, 0.0, r + height), r, ms.particle.density);
  }
  DropResult out;
  double previousVz = 0.0;
  const long maxSteps = std::lround((std::sqrt(2.0 * height / kGravity) + 0.1) / c.timeStep);
  for (long s = 0; s < maxSteps; ++s) {
    previousVz = p.velocity[bead].z();
    world.step();
    const bool now = inContact(world);
    if (now && !touching) out.impactSpeed = -previousVz;
    if (!now && touching) {
      out.reboundSpeed = p.velocity[bead].z();
      out.restitution = out.reboundSpeed / out.impactSpeed;
      return out;
    }
    touching = now;
  }
  throw std::runtime_error("drop test: the bead did not rebound");
}

InclineResult inclineTest(const MaterialSet& ms, const CalibrationSettings& c, double tiltRate) {
  World world(ms, worldSettings(c));
  PlaneWall plate;
  plate.particleMaterial = c.particleParticle;
  world.addPlane(plate);
  const double r = c.beadRadius;
  ParticleStore& p = world.particles();
  const std::size_t bead = p.add(Eigen::Vector3d(0.0, 0.0, r), r, ms.particle.density);
  p.lockRotation(bead);
  world.advance(0.2);  // settle onto the plate
  InclineResult out;
  double angle = 0.0;
  while (angle < 1.5) {
    angle += tiltRate * c.timeStep;
    world.setGravity(Eigen::Vector3d(kGravity * std::sin(angle), 0.0, -kGravity * std::cos(angle)));
    world.step();
    const Eigen::Vector3d v = p.velocity[bead];
    if (std::hypot(v.x(), v.y()) > 1.0e-3) {
      out.slideAngle = angle;
      out.staticFriction = std::tan(angle);
      return out;
    }
  }
  throw std::runtime_error("incline test: the bead never slid below 86 degrees");
}

RollResult rollTest(const MaterialSet& ms, const CalibrationSettings& c, double h0, double ramp) {
  World world(ms, worldSettings(c));
  const double r = c.beadRadius;
  PlaneWall flat;
  flat.particleMaterial = c.particleParticle;
  world.addPlane(flat);
  PlaneWall slope = flat;  // surface z = -x tan(ramp) for x < 0
  slope.normal = Eigen::Vector3d(std::sin(ramp), 0.0, std::cos(ramp));
  world.addPlane(slope);
  // Release point: centre r from the ramp surface, lowest point h0 above the flat plate.
  const double surfaceX = -(h0 + r - r * std::cos(ramp)) / std::tan(ramp);
  const Eigen::Vector3d surface(surfaceX, 0.0, -surfaceX * std::tan(ramp));
  const Eigen::Vector3d start = surface + r * slope.normal;
  ParticleStore& p = world.particles();
  const std::size_t bead = p.add(start, r, ms.particle.density);
  RollResult out;
  out.releaseHeight = start.z() - r;
  const double maxTime = 100.0;
  double still = 0.0;
  while (world.time() < maxTime) {
    world.step();
    if (p.position[bead].x() > 0.0 && p.velocity[bead].norm() < 1.0e-5 &&
        p.angularVelocity[bead].norm() < 1.0e-5 / r) {
      still += c.timeStep;
      if (still > 0.05) break;
    } else {
      still = 0.0;
    }
  }
  if (world.time() >= maxTime) throw std::runtime_error("roll test: the bead did not stop");
  out.distance = p.position[bead].x() - start.x();
  out.rollingFriction = out.releaseHeight / out.distance;
  out.time = world.time();
  return out;
}

}  // namespace discsim
