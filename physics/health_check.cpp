// SPDX-License-Identifier: MIT
#include "physics/health_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace discsim {

namespace {

std::string format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

std::string vec(const Eigen::Vector3d& v) {
  return format("(%.6g, %.6g, %.6g)", v.x(), v.y(), v.z());
}

const char* featureName(int f) {
  switch (f) {
    case static_cast<int>(DiscFeature::Base):
      return "pan base";
    case static_cast<int>(DiscFeature::Rim):
      return "pan rim";
    case static_cast<int>(DiscFeature::Lip):
      return "pan lip";
  }
  return "pan";
}

/// The deepest contact of bead i (pp over the Verlet list, then the pan): partner and overlap / d.
std::pair<std::string, double> deepestContact(const World& world, std::size_t i) {
  const ParticleStore& p = world.particles();
  const NeighborList& list = world.neighbors();
  std::string partner;
  double best = 0.0;
  if (!p.position[i].allFinite()) return {partner, best};
  for (std::size_t a = 0; a + 1 < list.rowStart.size() && a < p.size(); ++a)
    for (int k = list.rowStart[a]; k < list.rowStart[a + 1]; ++k) {
      const auto b = static_cast<std::size_t>(list.partner[static_cast<std::size_t>(k)]);
      if (a != i && b != i) continue;
      const std::size_t other = a == i ? b : a;
      if (p.lost[other] || !p.position[other].allFinite()) continue;
      const double overlap =
          p.radius[i] + p.radius[other] - (p.position[i] - p.position[other]).norm();
      const double ratio = overlap / (2.0 * std::min(p.radius[i], p.radius[other]));
      if (overlap > 0.0 && ratio > best) best = ratio, partner = format("bead %d", p.id[other]);
    }
  if (const DiscGeometry* disc = world.disc()) {
    std::array<WallContact, kDiscFeatureCount> found;
    const int count = disc->contacts(p.position[i], p.radius[i], found);
    for (int c = 0; c < count; ++c) {
      const double ratio = 0.5 * found[static_cast<std::size_t>(c)].overlap / p.radius[i];
      if (ratio > best)
        best = ratio, partner = featureName(found[static_cast<std::size_t>(c)].feature);
    }
  }
  return {partner, best};
}

double beadKinetic(const ParticleStore& p, std::size_t i) {
  return 0.5 * p.mass[i] * p.velocity[i].squaredNorm() +
         0.5 * p.inertia[i] * p.angularVelocity[i].squaredNorm();
}

}  // namespace

const char* healthEventName(HealthEvent e) {
  switch (e) {
    case HealthEvent::None:
      return "healthy";
    case HealthEvent::NonFinite:
      return "NaN or infinite state";
    case HealthEvent::Escaped:
      return "bead escaped through a wall";
    case HealthEvent::EnergyBlowUp:
      return "kinetic energy blow-up";
    case HealthEvent::Overlap:
      return "overlap far beyond sane";
  }
  return "?";
}

HealthCheck::HealthCheck(const World& world, double spinSpeed, HealthLimits limits)
    : limits_(limits), spinSpeed_(std::fabs(spinSpeed)) {
  const ParticleStore& p = world.particles();
  seen_.assign(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) seen_[static_cast<std::size_t>(p.id[i])] = p.lost[i];
  seenLost_ = world.diagnostics().beadsLost;
  seenNonFinite_ = world.diagnostics().nonFinite;
}

double HealthCheck::beadEnergyBound(const World& world, double mass) const {
  const DiscGeometry* disc = world.disc();
  if (!disc) return std::numeric_limits<double>::infinity();
  const DiscSpec& s = disc->spec();
  const double omega = std::max(spinSpeed_, std::fabs(disc->angularSpeed()));
  const double vRim = omega * s.radius;
  const double g = world.settings().gravity.norm();
  const double height = s.depth + 4.0 * s.radius;  // H = L + 2D
  return limits_.energySafety * mass * (vRim * vRim + 2.0 * g * height);
}

double HealthCheck::energyBound(const World& world) const {
  const ParticleStore& p = world.particles();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.lost[i]) mass += p.mass[i];
  return beadEnergyBound(world, mass);
}

HealthReport HealthCheck::report(const World& world, HealthEvent e, long bead,
                                 const std::string& what) {
  HealthReport r;
  r.event = e;
  r.bead = bead;
  const ParticleStore& p = world.particles();
  const StepDiagnostics& d = world.diagnostics();
  std::string text = format("numerical failure at t = %.6f s (step %ld): %s: ", d.time, d.step,
                            healthEventName(e)) +
                     what;
  if (bead >= 0) {
    const auto i = static_cast<std::size_t>(bead);
    r.position = p.position[i];
    r.velocity = p.velocity[i];
    const auto [partner, ratio] = deepestContact(world, i);
    r.partner = partner;
    r.overlapRatio = ratio;
    text += format("; bead %d at %s m", p.id[i], vec(r.position).c_str());
    if (const DiscGeometry* disc = world.disc()) {
      const Eigen::Vector3d l = disc->toPan(r.position);
      text += format(" (pan frame: %.4g m from the axis, %.4g m above the base)",
                     std::hypot(l.x(), l.y()), l.z());
    }
    text += p.lost[i] ? ", retired (velocity no longer known)"
                      : format(", velocity %s m/s (|v| = %.4g m/s), angular velocity %s rad/s",
                               vec(r.velocity).c_str(), r.velocity.norm(),
                               vec(p.angularVelocity[i]).c_str());
    text += partner.empty() ? ", no contact"
                            : format(", deepest contact with %s, overlap %.4g %% d",
                                     partner.c_str(), 100.0 * ratio);
  }
  text += format("; this step's max overlap %.4g %% d, KE %.6g J (bound %.6g J)",
                 100.0 * d.maxOverlapRatio, d.kineticEnergy, energyBound(world));
  const TimeStepCheck dt = world.timeStepCheck();
  text += "; time step: " + dt.message;
  if (!dt.ok) text += " -- the time step is above its stability limit";
  r.message = text;
  return r;
}

HealthReport HealthCheck::classifyRetired(const World& world) {
  const ParticleStore& p = world.particles();
  const StepDiagnostics& d = world.diagnostics();
  const DiscGeometry* disc = world.disc();
  const bool newNonFinite = d.nonFinite > seenNonFinite_;
  // A NaN spreads to the beads touching its bead within one step (through their contact forces);
  // only the bead where it started has a non-finite position by then, so it is named first.
  if (newNonFinite)
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.lost[i] && !seen_[static_cast<std::size_t>(p.id[i])] && !p.position[i].allFinite())
        return report(
            world, HealthEvent::NonFinite, static_cast<long>(i),
            format("%d bead(s) with a non-finite state this step", d.nonFinite - seenNonFinite_));
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.lost[i] || seen_[static_cast<std::size_t>(p.id[i])]) continue;
    const Eigen::Vector3d& x = p.position[i];
    // World retires a bead for a non-finite state or for leaving the pan (!contains): a finite
    // bead still inside the pan was retired for a NaN in its velocity or spin.
    const bool nonFinite = !x.allFinite() || (disc && newNonFinite && disc->contains(x));
    if (nonFinite)
      return report(
          world, HealthEvent::NonFinite, static_cast<long>(i),
          format("%d bead(s) with a non-finite state this step", d.nonFinite - seenNonFinite_));
    if (disc) {
      const DiscSpec& s = disc->spec();
      const Eigen::Vector3d l = disc->toPan(x);
      const double rho = std::hypot(l.x(), l.y());
      if (l.z() < 0.0)
        return report(
            world, HealthEvent::Escaped, static_cast<long>(i),
            format("its centre passed through the base (%.4g mm below it)", -1e3 * l.z()));
      if (l.z() < s.depth - p.radius[i] && rho > s.radius)
        return report(world, HealthEvent::Escaped, static_cast<long>(i),
                      format("its centre passed through the rim (%.4g mm outside its inner "
                             "face, %.4g mm below the lip)",
                             1e3 * (rho - s.radius), 1e3 * (s.depth - l.z())));
    }
    seen_[static_cast<std::size_t>(p.id[i])] =
        1;  // spilled over the lip (or flew out of the open side): lost, not a failure
  }
  if (newNonFinite)  // counted, but no bead to show (cannot happen with World's retirement)
    return report(world, HealthEvent::NonFinite, -1, "non-finite state counted this step");
  seenLost_ = d.beadsLost;
  return {};
}

HealthReport HealthCheck::check(const World& world) {
  const ParticleStore& p = world.particles();
  const StepDiagnostics& d = world.diagnostics();
  if (seen_.size() != p.size()) seen_.resize(p.size(), 0);
  if (d.nonFinite != seenNonFinite_ || d.beadsLost != seenLost_)
    if (HealthReport r = classifyRetired(world)) return r;
  if (!std::isfinite(d.kineticEnergy) || !std::isfinite(d.potentialEnergy))
    return report(world, HealthEvent::NonFinite, -1, "the bed's energy is not finite");

  // Overlap: the step's maximum is known; find the contact only when it is too deep.
  if (d.maxOverlapRatio > limits_.maxOverlapRatio) {
    long worst = -1;
    double deepest = 0.0;
    const NeighborList& list = world.neighbors();
    for (std::size_t i = 0; i + 1 < list.rowStart.size() && i < p.size(); ++i)
      for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(list.partner[static_cast<std::size_t>(k)]);
        if (p.lost[i] || p.lost[j]) continue;
        const double overlap = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
        const double ratio = overlap / (2.0 * std::min(p.radius[i], p.radius[j]));
        if (ratio > deepest) deepest = ratio, worst = static_cast<long>(i);
      }
    if (const DiscGeometry* disc = world.disc()) {
      std::array<WallContact, kDiscFeatureCount> found;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.lost[i]) continue;
        const int count = disc->contacts(p.position[i], p.radius[i], found);
        for (int c = 0; c < count; ++c) {
          const double ratio = 0.5 * found[static_cast<std::size_t>(c)].overlap / p.radius[i];
          if (ratio > deepest) deepest = ratio, worst = static_cast<long>(i);
        }
      }
    }
    return report(world, HealthEvent::Overlap, worst,
                  format("overlap %.4g %% d, above the %.4g %% d limit", 100.0 * d.maxOverlapRatio,
                         100.0 * limits_.maxOverlapRatio));
  }

  // Each bead's kinetic energy against its bound (a single runaway bead would hide in the bed's
  // total). World keeps the largest energy per kilogram of the step's active beads, so no scan
  // is needed: the bound is perKg * m for every bead.
  const double perKg = beadEnergyBound(world, 1.0);
  const double activeMass = d.activeMass;
  if (d.maxSpecificKinetic > perKg && d.maxSpecificKineticBead >= 0) {
    const auto i = static_cast<std::size_t>(d.maxSpecificKineticBead);
    const double e = beadKinetic(p, i);
    return report(world, HealthEvent::EnergyBlowUp, static_cast<long>(i),
                  format("bead kinetic energy %.6g J above its bound %.6g J = %g m (v_rim^2 + "
                         "2 g H)",
                         e, perKg * p.mass[i], limits_.energySafety));
  }
  if (d.kineticEnergy > perKg * activeMass)
    return report(world, HealthEvent::EnergyBlowUp, -1,
                  format("total kinetic energy %.6g J above its bound %.6g J", d.kineticEnergy,
                         perKg * activeMass));
  return {};
}

}  // namespace discsim
