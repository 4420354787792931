// SPDX-License-Identifier: MIT
#include "render/coloring.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace discsim::render {

Coloring parseColoring(const std::string& name) {
  if (name == "photo") return Coloring::Photo;
  if (name == "speed") return Coloring::Speed;
  if (name == "layer") return Coloring::Layer;
  if (name == "contacts") return Coloring::Contacts;
  throw std::invalid_argument("colouring '" + name + "' unknown: photo, speed, layer or contacts");
}

const char* coloringName(Coloring coloring) {
  switch (coloring) {
    case Coloring::Photo:
      return "photo";
    case Coloring::Speed:
      return "speed";
    case Coloring::Layer:
      return "layer";
    case Coloring::Contacts:
      return "contacts";
  }
  return "?";
}

Rgb turbo(double t) {
  // Polynomial approximation of Turbo (A. Mikhailov, Google AI blog 2019, Apache-2.0 shader).
  t = std::clamp(t, 0.0, 1.0);
  const double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
  const double r = 0.13572138 + 4.61539260 * t - 42.66032258 * t2 + 132.13108234 * t3 -
                   152.94239396 * t4 + 59.28637943 * t5;
  const double g = 0.09140261 + 2.19418839 * t + 4.84296658 * t2 - 14.18503333 * t3 +
                   4.27729857 * t4 + 2.82956604 * t5;
  const double b = 0.10667330 + 12.64194608 * t - 60.58204836 * t2 + 110.36276771 * t3 -
                   89.90310912 * t4 + 27.34824973 * t5;
  // The fit is in display (sRGB) values; the renderer works in linear light.
  auto lin = [](double c) { return static_cast<float>(std::pow(std::clamp(c, 0.0, 1.0), 2.2)); };
  return {lin(r), lin(g), lin(b)};
}

Rgb ColorScale::color(double value) const {
  if (!std::isfinite(value)) value = min;
  if (discrete) {
    const double bins = std::max(1.0, max - min);
    const double k = std::clamp(std::round(value) - min, 0.0, bins);
    return turbo(0.05 + 0.9 * k / bins);
  }
  return turbo((value - min) / std::max(max - min, 1e-300));
}

std::vector<std::uint8_t> passiveBeads(const Scene& scene) {
  std::vector<std::uint8_t> passive(scene.size(), 1);
  if (scene.velocity.empty() || scene.pan.angularSpeed == 0.0) return passive;
  for (std::size_t i = 0; i < scene.size(); ++i)
    passive[i] = scene.velocity[i].dot(scene.pan.wallVelocity(scene.position[i])) > 0.0 ? 1 : 0;
  return passive;
}

ColorScale speedScale(const Scene& scene, double max) {
  ColorScale s;
  s.label = "speed (m/s)";
  if (max > 0.0) {
    s.max = max;
    return s;
  }
  std::vector<double> speeds;
  speeds.reserve(scene.velocity.size());
  for (const auto& v : scene.velocity) speeds.push_back(v.norm());
  double p99 = 0.0;
  if (!speeds.empty()) {
    // Nearest rank: the ceil(0.99 n)-th smallest.
    const std::size_t k = static_cast<std::size_t>(std::ceil(0.99 * speeds.size())) - 1;
    std::nth_element(speeds.begin(), speeds.begin() + static_cast<std::ptrdiff_t>(k), speeds.end());
    p99 = speeds[k];
  }
  p99 = std::max(p99, 0.01);
  const double decade = std::pow(10.0, std::floor(std::log10(p99)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * decade >= p99 * (1 - 1e-12)) {
      s.max = m * decade;
      break;
    }
  return s;
}

ColorScale contactScale() {
  ColorScale s;
  s.min = 0;
  s.max = 8;
  s.discrete = true;
  s.label = "contacts";
  return s;
}

std::vector<Rgb> beadColors(const Scene& scene, Coloring coloring, const ColorScale& scale) {
  const std::size_t n = scene.size();
  std::vector<Rgb> colors(n);
  switch (coloring) {
    case Coloring::Photo:
      for (std::size_t i = 0; i < n; ++i) {
        // Soda-lime glass: pale green-grey; +-8 % brightness from a hash of the index.
        std::uint32_t h = static_cast<std::uint32_t>(i) * 2654435761u;
        h ^= h >> 15;
        const float f = 0.92f + 0.16f * static_cast<float>(h % 1000u) / 1000.0f;
        colors[i] = {0.50f * f, 0.60f * f, 0.55f * f};
      }
      break;
    case Coloring::Speed:
      for (std::size_t i = 0; i < n; ++i)
        colors[i] = scale.color(scene.velocity.empty() ? 0.0 : scene.velocity[i].norm());
      break;
    case Coloring::Layer: {
      const auto passive = passiveBeads(scene);
      for (std::size_t i = 0; i < n; ++i)
        colors[i] = passive[i] ? Rgb{0.05f, 0.20f, 0.65f} : Rgb{0.95f, 0.35f, 0.02f};
      break;
    }
    case Coloring::Contacts:
      for (std::size_t i = 0; i < n; ++i)
        colors[i] = scale.color(scene.contacts.empty() ? 0.0 : scene.contacts[i]);
      break;
  }
  return colors;
}

}  // namespace discsim::render
