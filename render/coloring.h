// SPDX-License-Identifier: MIT
// How beads are coloured: the colourings, their colour scales, and the active/passive rule.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/scene.h"

namespace discsim::render {

/// photo: glass beads on steel as a photo shows them; speed: |v| on a colour scale; layer:
/// active (orange) / passive (blue); contacts: contacts per bead on a discrete scale.
enum class Coloring { Photo, Speed, Layer, Contacts };
/// "photo", "speed", "layer", "contacts"; throws std::invalid_argument naming the valid ones.
Coloring parseColoring(const std::string& name);
const char* coloringName(Coloring coloring);

using Rgb = std::array<float, 3>;  ///< linear-light components in [0, 1]

/// The colour scale of a coloring (speed, contacts): values [min, max] over the bar, the last
/// bin of a discrete scale meaning "max or more".
struct ColorScale {
  double min = 0.0, max = 1.0;
  bool discrete = false;  ///< integer bins min .. max (contacts)
  std::string label;      ///< e.g. "speed (m/s)"
  /// The colour of a value (clamped to the scale).
  Rgb color(double value) const;
};

/// The perceptually ordered rainbow (Google's "Turbo", polynomial fit) at t in [0, 1]: dark blue
/// -> cyan -> green -> yellow -> red, the look of DEM post-processors' speed plots.
Rgb turbo(double t);

/// Active/passive rule, the velocity profile's (regimes/velocity_profile.h): a bead is passive
/// when it moves with the wall, v . w > 0 with w the pan's material velocity Omega e3 x r at the
/// bead's centre, and active otherwise (flowing back down against the wall's motion, or at rest
/// where the wall moves). With the pan at rest (Omega = 0), or without velocities, every bead is
/// passive. Returns 1 = passive, 0 = active, one per bead.
std::vector<std::uint8_t> passiveBeads(const Scene& scene);

/// Speed scale: 0 to `max` if > 0, else to the 99th percentile (nearest rank) of the speeds (fliers
/// do not flatten the scale) rounded up to 1, 2, 2.5 or 5 x 10^k (at least 0.01 m/s).
ColorScale speedScale(const Scene& scene, double max = 0.0);
/// Contacts scale: 0 .. 8 ("8 or more").
ColorScale contactScale();

/// One colour per bead for the coloring, linear light (photo: pale green glass, each bead a
/// little lighter or darker, as real beads are).
std::vector<Rgb> beadColors(const Scene& scene, Coloring coloring, const ColorScale& scale);

}  // namespace discsim::render
