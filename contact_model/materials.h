// SPDX-License-Identifier: MIT
// Materials and the pairwise interaction parameters of the rotating-disc study.
//
// Elastic constants follow the study's Table 2 (shear modulus G and Poisson's ratio nu given;
// Young's modulus derived as E = 2 G (1 + nu)). The measured interaction set is the study's
// Table 6 ("experimental" DEM parameters), used for every run unless a design varies it.
// Source: KONA Powder and Particle Journal 2024, doi 10.14356/kona.2024016, sections 2-3 of
// ../shared/reference/rotating-disc-study.md.
#pragma once

#include <limits>
#include <string>

namespace discsim {

/// Isotropic elastic solid.
struct Material {
  std::string name;
  double density = 2455.0;      ///< mass density (unit: kg/m^3)
  double shearModulus = 1.0e6;  ///< G (unit: Pa); +inf for a rigid body
  double poissonRatio = 0.22;   ///< nu (dimensionless)

  /// E = 2 G (1 + nu) (unit: Pa).
  double youngsModulus() const { return 2.0 * shearModulus * (1.0 + poissonRatio); }

  /// A material from E rather than G (the Chung & Ooi benchmarks give E).
  static Material fromYoungs(std::string name, double youngs, double poisson, double density) {
    return Material{std::move(name), density, youngs / (2.0 * (1.0 + poisson)), poisson};
  }
  /// An infinitely stiff wall (E = G = +inf): the plate terms drop out of the mixing rules.
  static Material rigid(double poisson = 0.3) {
    return Material{"rigid", std::numeric_limits<double>::infinity(),
                    std::numeric_limits<double>::infinity(), poisson};
  }
};

/// Glass beads of the study: G = 1 MPa (deliberately soft), nu = 0.22, rho = 2455 kg/m^3.
Material glassBeads();
/// Stainless steel pan of the study: G = 70 GPa, nu = 0.30, rho = 8000 kg/m^3.
Material stainlessSteel();

/// Interaction parameters of one pair of surfaces.
struct InteractionParams {
  double restitution = 0.9;        ///< coefficient of restitution e, (0, 1]
  double staticFriction = 0.62;    ///< Coulomb friction coefficient mu_s, >= 0
  double rollingFriction = 0.014;  ///< rolling friction coefficient mu_R, >= 0
};

/// Particle material, wall material and the two interaction sets (pp and pw).
struct MaterialSet {
  Material particle = glassBeads();
  Material wall = stainlessSteel();
  InteractionParams particleParticle{0.900, 0.620, 0.014};
  InteractionParams particleWall{0.690, 0.330, 0.013};
};

/// The study's measured set (Table 6): the default for every run.
MaterialSet studyMeasuredSet();

/// Checks a set once at load time; throws std::invalid_argument naming the parameter and its range.
void validate(const MaterialSet& set);

}  // namespace discsim
