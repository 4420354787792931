// SPDX-License-Identifier: MIT
#include "physics/disc_setup.h"

#include <malloc.h>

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
  const double window = 0.05;
  const long stepsPerWindow = std::max(1L, std::lround(window / c.world.timeStep));
  const double start = world.time();
  const double n = static_cast<double>(std::max<std::size_t>(world.particles().size(), 1));
  while (world.time() - start < c.maxSettleTime) {
    double peak = 0.0;
    world.advanceSteps(stepsPerWindow, [&] {
      if (afterStep) afterStep(world);
      peak = std::max(peak, world.diagnostics().kineticEnergy / n);
      return true;
    });
    if (progress) progress(world);
    if (peak < c.settledKineticPerBead && world.time() - start >= c.minSettleTime - 1e-12) break;
  }
  return world.time() - start;
}

}  // namespace discsim
