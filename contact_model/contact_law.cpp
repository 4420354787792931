// SPDX-License-Identifier: MIT
#include "contact_model/contact_law.h"

namespace discsim {

PairParams makePairParams(const Material& a, const Material& b, const InteractionParams& p) {
  PairParams out;
  out.effectiveYoungs =
      mixing::effectiveYoungs(a.youngsModulus(), a.poissonRatio, b.youngsModulus(), b.poissonRatio);
  out.effectiveShear =
      mixing::effectiveShear(a.shearModulus, a.poissonRatio, b.shearModulus, b.poissonRatio);
  out.beta = damping::betaFromRestitution(p.restitution);
  out.staticFriction = p.staticFriction;
  out.rollingFriction = p.rollingFriction;
  out.tangentialDampingRatio = damping::tangentialRatio(out.effectiveYoungs, out.effectiveShear);
  return out;
}

}  // namespace discsim
