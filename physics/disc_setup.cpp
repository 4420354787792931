// SPDX-License-Identifier: MIT
#include "physics/disc_setup.h"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "physics/filling.h"

namespace discsim {

std::unique_ptr<World> makeDiscWorld(const DiscCase& c) {
  // glibc serves blocks of 128 KiB and more by mmap, but raises that threshold (up to 32 MiB)
  // each time such a block is freed. The lists, histories and Bullet's handles are freed and made
  // again at every list build, so after the first builds they would come from the heap, and the
  // freed ones stay resident between builds (about 500 bytes a bead at 5 000 to 20 000 beads). A
  // fixed threshold keeps every large array mapped on its own and handed back when freed. The
  // setting is the process's; it only changes where glibc puts memory, never what is computed.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  auto world = std::make_unique<World>(c.materials, c.world);
  DiscSpec spec = c.disc;
  spec.angularSpeed = 0.0;
  world->setDisc(spec);
  const long n = beadsForFillDegree(c.fillFraction, spec, c.solidFraction, c.beadDiameter);
  const double r = 0.5 * c.beadDiameter;
  const std::vector<Eigen::Vector3d> sites = fillPan(*world->disc(), n, r, c.insertionGap, c.seed);
  world->particles().reserve(sites.size());
  for (const auto& x : sites) world->particles().add(x, r, c.materials.particle.density);
  // The filling's lattice of candidate sites (about 600 bytes a bead, freed by now) would stay
  // resident in the heap for the whole run: handed back to the system.
  malloc_trim(0);
  return world;
}

double settleBed(World& world, const DiscCase& c, const std::function<void(const World&)>& progress,
                 const std::function<void(const World&)>& afterStep) {
  world.disc()->setAngularSpeed(0.0);
  // Whole steps, not the world's clock: the clock is a running sum of dt, so after 2 500 steps of
  // 4e-5 s it reads just under 0.1 s, and a cap of 0.1 s tested against it ran one window more
  // (0.15 s). The last window is cut short so that the cap is met exactly.
  const double dt = c.world.timeStep;
  const long stepsPerWindow = std::max(1L, std::lround(0.05 / dt));
  const long maxSteps = std::max(0L, std::lround(c.maxSettleTime / dt));
  const long minSteps = std::max(0L, std::lround(c.minSettleTime / dt));
  const double n = static_cast<double>(std::max<std::size_t>(world.particles().size(), 1));
  long done = 0;
  while (done < maxSteps) {
    const long steps = std::min(stepsPerWindow, maxSteps - done);
    double peak = 0.0;
    world.advanceSteps(steps, [&] {
      if (afterStep) afterStep(world);
      peak = std::max(peak, world.diagnostics().kineticEnergy / n);
      return true;
    });
    done += steps;
    if (progress) progress(world);
    if (peak < c.settledKineticPerBead && done >= minSteps) break;
  }
  return static_cast<double>(done) * dt;
}

}  // namespace discsim
