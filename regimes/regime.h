// SPDX-License-Identifier: MIT
// The flow regimes of a rotating drum or disc, after Mellmann (2001), "The transverse motion of
// solids in rotating cylinders - forms of motion and transition behavior", Powder Technol.
// 118:251-270, as the study uses them (../shared/reference/rotating-disc-study.md section 6):
//   slipping      the bed does not follow the wall: it slides against it as a rigid block;
//   slumping      the bed is carried up as a block and avalanches periodically (the surface angle
//                 jumps back and forth in time);
//   rolling       a flat, inclined free surface; a passive layer carried by the wall as a rigid
//                 body and a thin active layer rolling down the surface;
//   cascading     the surface bends into a kidney shape, more of the disc is used;
//   cataracting   beads leave the bed and fly across the disc;
//   centrifuging  the bed is held against the rim all round and turns with it.
// Both classifiers (from particles: regimes/regime_classifier.h, from images: regimes/image_*.h)
// give one of these labels under these names.
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace discsim {

enum class FlowRegime { Slipping, Slumping, Rolling, Cascading, Cataracting, Centrifuging };

inline constexpr std::array<FlowRegime, 6> kAllRegimes = {
    FlowRegime::Slipping,  FlowRegime::Slumping,    FlowRegime::Rolling,
    FlowRegime::Cascading, FlowRegime::Cataracting, FlowRegime::Centrifuging};

/// Lower-case name as written in summary.json, classify and compare output ("rolling", ...).
constexpr std::string_view regimeName(FlowRegime r) {
  switch (r) {
    case FlowRegime::Slipping:
      return "slipping";
    case FlowRegime::Slumping:
      return "slumping";
    case FlowRegime::Rolling:
      return "rolling";
    case FlowRegime::Cascading:
      return "cascading";
    case FlowRegime::Cataracting:
      return "cataracting";
    case FlowRegime::Centrifuging:
      return "centrifuging";
  }
  return "?";
}

/// The regime of a name written by regimeName; nullopt for anything else.
inline std::optional<FlowRegime> regimeFromName(std::string_view name) {
  for (FlowRegime r : kAllRegimes)
    if (regimeName(r) == name) return r;
  return std::nullopt;
}

/// Position in the order of increasing speed (slipping 0 ... centrifuging 5): neighbours in this
/// order are the regimes a speed sweep passes through one after the other.
constexpr int regimeOrder(FlowRegime r) { return static_cast<int>(r); }

}  // namespace discsim
