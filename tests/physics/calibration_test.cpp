// The study's three parameter measurements as virtual experiments recover their inputs (2 %).
#include "physics/calibration.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace discsim {
namespace {

struct Case {
  const char* name;
  bool particleParticle;
};

class Calibration : public ::testing::TestWithParam<Case> {
 protected:
  MaterialSet materials = studyMeasuredSet();
  const InteractionParams& input() const {
    return GetParam().particleParticle ? materials.particleParticle : materials.particleWall;
  }
  CalibrationSettings settings() const {
    CalibrationSettings c;
    c.particleParticle = GetParam().particleParticle;
    return c;
  }
};

TEST_P(Calibration, DropTestFrom50mmRecoversRestitution) {
  const DropResult r = dropTest(materials, settings(), 0.05);
  std::printf("[%s] drop 50 mm: V0 %.4f m/s, V1 %.4f m/s, e %.4f (input %.3f)\n", GetParam().name,
              r.impactSpeed, r.reboundSpeed, r.restitution, input().restitution);
  EXPECT_NEAR(r.impactSpeed, std::sqrt(2 * 9.81 * 0.05), 0.01);
  EXPECT_NEAR(r.restitution / input().restitution, 1.0, 0.02);
}

TEST_P(Calibration, SlowlyTiltedPlaneRecoversStaticFriction) {
  const InclineResult r = inclineTest(materials, settings(), 0.05);
  std::printf("[%s] incline: slides at %.3f deg, tan = %.4f (input mu_s %.3f)\n", GetParam().name,
              r.slideAngle * 180 / M_PI, r.staticFriction, input().staticFriction);
  EXPECT_NEAR(r.staticFriction / input().staticFriction, 1.0, 0.02);
}

TEST_P(Calibration, RollingLauncherRecoversRollingFriction) {
  const RollResult r = rollTest(materials, settings(), 0.01, 5.0 * M_PI / 180.0);
  std::printf("[%s] roll: h0 %.4f m, D_r %.4f m, h0/D_r %.5f (input mu_R %.3f), %.2f s\n",
              GetParam().name, r.releaseHeight, r.distance, r.rollingFriction,
              input().rollingFriction, r.time);
  EXPECT_NEAR(r.rollingFriction / input().rollingFriction, 1.0, 0.02);
}

INSTANTIATE_TEST_SUITE_P(StudyMaterials, Calibration,
                         ::testing::Values(Case{"pw", false}, Case{"pp", true}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace discsim
