// SPDX-License-Identifier: MIT
#include "physics/broadphase_bullet.h"

#include <btBulletCollisionCommon.h>

#include <cmath>
#include <stdexcept>

#include "physics/disc_geometry.h"

namespace discsim {

namespace {
constexpr int kDiscIndex = -1;
}

struct BulletBroadphase::Impl {
  double scale;
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  btSphereShape unitSphere{1.0};
  std::vector<std::unique_ptr<btCollisionObject>> beads;
  std::unique_ptr<btCylinderShapeZ> discShape;
  std::unique_ptr<btCollisionObject> disc;
  btVector3 discAabbMin, discAabbMax;

  explicit Impl(double s) : scale(s) {}
  ~Impl() {
    for (auto& b : beads) world.removeCollisionObject(b.get());
    if (disc) world.removeCollisionObject(disc.get());
  }
  btVector3 toBullet(const Eigen::Vector3d& v) const {
    return btVector3(v.x() * scale, v.y() * scale, v.z() * scale);
  }
  void addBead(int index) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(&unitSphere);
    object->setUserIndex(index);
    object->setActivationState(DISABLE_DEACTIVATION);
    object->setCollisionFlags(object->getCollisionFlags() |
                              btCollisionObject::CF_NO_CONTACT_RESPONSE);
    world.addCollisionObject(object.get());
    beads.push_back(std::move(object));
  }
};

BulletBroadphase::BulletBroadphase(double scale) : impl_(std::make_unique<Impl>(scale)) {
  if (!(scale > 0.0)) throw std::invalid_argument("broadphase scale must be > 0");
}

BulletBroadphase::~BulletBroadphase() = default;

void BulletBroadphase::setDisc(const DiscSpec& spec) {
  Impl& m = *impl_;
  if (m.disc) m.world.removeCollisionObject(m.disc.get());
  const double outer = (spec.radius + 2.0 * spec.lipRadius) * m.scale;
  const double halfDepth = 0.5 * (spec.depth + spec.lipRadius) * m.scale;
  m.discShape = std::make_unique<btCylinderShapeZ>(btVector3(outer, outer, halfDepth));
  m.disc = std::make_unique<btCollisionObject>();
  m.disc->setCollisionShape(m.discShape.get());
  m.disc->setUserIndex(kDiscIndex);
  m.disc->setCollisionFlags(m.disc->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                            btCollisionObject::CF_NO_CONTACT_RESPONSE);
  m.disc->setActivationState(DISABLE_DEACTIVATION);
  m.world.addCollisionObject(m.disc.get());
  DiscGeometry geometry(spec);
  setDiscPose(geometry.bodyRotation(), spec.origin);
}

void BulletBroadphase::setDiscPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin) {
  Impl& m = *impl_;
  if (!m.disc) return;
  // The cylinder shape is centred, so its centre sits half the depth up the axis from the base.
  const double halfDepth = m.discShape->getHalfExtentsWithMargin().z() / m.scale;
  const Eigen::Vector3d centre = origin + halfDepth * rotation.col(2);
  btMatrix3x3 basis(rotation(0, 0), rotation(0, 1), rotation(0, 2), rotation(1, 0), rotation(1, 1),
                    rotation(1, 2), rotation(2, 0), rotation(2, 1), rotation(2, 2));
  m.disc->setWorldTransform(btTransform(basis, m.toBullet(centre)));
}

void BulletBroadphase::update(const std::vector<Eigen::Vector3d>& position,
                              const std::vector<double>& radius,
                              const std::vector<std::uint8_t>& lost, double margin,
                              std::vector<std::pair<int, int>>& beadPairs,
                              std::vector<int>& discBeads) {
  Impl& m = *impl_;
  while (m.beads.size() < position.size()) m.addBead(static_cast<int>(m.beads.size()));
  btDispatcher* dispatcher = &m.dispatcher;
  btBroadphaseInterface* bp = m.world.getBroadphase();

  // The pan's AABB is the exact one of its cylinder (the pan is axisymmetric, so spinning does
  // not change it); Bullet's own getAabb would be a box-rotated estimate.
  if (m.disc) {
    btVector3 mn, mx;
    m.discShape->getAabb(m.disc->getWorldTransform(), mn, mx);
    bp->setAabb(m.disc->getBroadphaseHandle(), mn, mx, dispatcher);
  }
  for (std::size_t i = 0; i < position.size(); ++i) {
    btCollisionObject* object = m.beads[i].get();
    btVector3 centre = m.toBullet(position[i]);
    double half = (radius[i] + margin) * m.scale;
    if (lost[i]) {  // park retired beads far from everything, each in its own place
      centre = btVector3(1.0e7 + 10.0 * static_cast<double>(i), 1.0e7, 1.0e7);
      half = 1.0;
    }
    const btVector3 extent(half, half, half);
    bp->setAabb(object->getBroadphaseHandle(), centre - extent, centre + extent, dispatcher);
  }
  bp->calculateOverlappingPairs(dispatcher);

  beadPairs.clear();
  discBeads.clear();
  btOverlappingPairCache* cache = bp->getOverlappingPairCache();
  const btBroadphasePairArray& pairs = cache->getOverlappingPairArray();
  std::size_t beadBead = 0;
  for (int k = 0; k < pairs.size(); ++k) {
    const auto* a = static_cast<const btCollisionObject*>(pairs[k].m_pProxy0->m_clientObject);
    const auto* b = static_cast<const btCollisionObject*>(pairs[k].m_pProxy1->m_clientObject);
    int i = a->getUserIndex(), j = b->getUserIndex();
    if (i == kDiscIndex || j == kDiscIndex) {
      const int bead = i == kDiscIndex ? j : i;
      if (!lost[bead]) discBeads.push_back(bead);
      continue;
    }
    if (lost[i] || lost[j]) continue;
    ++beadBead;
    if (i > j) std::swap(i, j);
    beadPairs.emplace_back(i, j);
  }
  ++stats_.updates;
  stats_.cachePairs = beadBead;
}

}  // namespace discsim
