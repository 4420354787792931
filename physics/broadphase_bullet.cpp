// SPDX-License-Identifier: MIT
#include "physics/broadphase_bullet.h"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "physics/disc_geometry.h"

namespace discsim {

namespace {
constexpr int kDiscIndex = -1;
}

struct BulletBroadphase::Impl {
  double scale;
  BroadphaseKind kind;
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  // Created at the first update: the sweep-and-prune broadphase needs the world's bounds and a
  // handle capacity; both are re-made (and every proxy re-created) when outgrown.
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btCollisionWorld> world;  ///< holds the pan, the kinematic body
  btVector3 boundsMin{0, 0, 0}, boundsMax{0, 0, 0};
  int capacity = 0;
  // Beads are bare broadphase proxies (88 bytes each, against 624 for a btCollisionObject):
  // Bullet never needs their shapes, only their AABBs. A proxy's client object encodes the bead
  // index (index + 1, never a valid pointer); the pan's is its btCollisionObject.
  std::vector<btBroadphaseProxy*> beads;  ///< nullptr = not in the broadphase (retired)
  std::unique_ptr<btCylinderShapeZ> discShape;
  std::unique_ptr<btCollisionObject> disc;

  Impl(double s, BroadphaseKind k) : scale(s), kind(k) {}
  ~Impl() { clearWorld(); }

  static void* beadTag(std::size_t i) {
    return reinterpret_cast<void*>(static_cast<std::uintptr_t>(i) + 1);
  }
  int indexOf(const btBroadphaseProxy* proxy) const {
    if (disc && proxy->m_clientObject == disc.get()) return kDiscIndex;
    return static_cast<int>(reinterpret_cast<std::uintptr_t>(proxy->m_clientObject) - 1);
  }
  btVector3 toBullet(const Eigen::Vector3d& v) const {
    return btVector3(v.x() * scale, v.y() * scale, v.z() * scale);
  }
  void removeBead(std::size_t i) {
    if (!beads[i]) return;
    broadphase->destroyProxy(beads[i], &dispatcher);
    beads[i] = nullptr;
  }
  void clearWorld() {
    if (!world) return;
    for (std::size_t i = 0; i < beads.size(); ++i) removeBead(i);
    if (disc) world->removeCollisionObject(disc.get());
    world.reset();
    broadphase.reset();
  }
  bool insideBounds(const btVector3& mn, const btVector3& mx) const {
    for (int a = 0; a < 3; ++a)
      if (mn[a] < boundsMin[a] || mx[a] > boundsMax[a]) return false;
    return true;
  }
  /// (Re)creates the broadphase for `count` objects inside [mn, mx] (Bullet units).
  void makeWorld(btVector3 mn, btVector3 mx, int count) {
    clearWorld();
    const btVector3 extent = mx - mn;
    const double pad = std::max(0.5 * extent.length(), 10.0);  // 10 Bullet units = 0.1 m
    boundsMin = mn - btVector3(pad, pad, pad);
    boundsMax = mx + btVector3(pad, pad, pad);
    // Handles are preallocated (about 130 bytes each, plus 48 bytes of edges): room for an
    // eighth more objects than now, beyond that the broadphase is made again.
    capacity = std::max(count + count / 8 + 16, 1024);
    if (kind == BroadphaseKind::SweepAndPrune)
      // No ray-cast accelerator: by default the sweep and prune keeps a second broadphase (a
      // dynamic AABB tree) in step with every proxy for ray tests, which nothing here makes.
      broadphase = std::make_unique<bt32BitAxisSweep3>(boundsMin, boundsMax, capacity, nullptr,
                                                       /*disableRaycastAccelerator=*/true);
    else
      broadphase = std::make_unique<btDbvtBroadphase>();
    world = std::make_unique<btCollisionWorld>(&dispatcher, broadphase.get(), &configuration);
    if (disc) world->addCollisionObject(disc.get());
  }
};

BulletBroadphase::BulletBroadphase(double scale, BroadphaseKind kind)
    : impl_(std::make_unique<Impl>(scale, kind)) {
  if (!(scale > 0.0)) throw std::invalid_argument("broadphase scale must be > 0");
}

BulletBroadphase::~BulletBroadphase() = default;

void BulletBroadphase::setDisc(const DiscSpec& spec) {
  Impl& m = *impl_;
  if (m.disc && m.world) m.world->removeCollisionObject(m.disc.get());
  const double outer = (spec.radius + 2.0 * spec.lipRadius) * m.scale;
  const double halfDepth = 0.5 * (spec.depth + spec.lipRadius) * m.scale;
  m.discShape = std::make_unique<btCylinderShapeZ>(btVector3(outer, outer, halfDepth));
  m.disc = std::make_unique<btCollisionObject>();
  m.disc->setCollisionShape(m.discShape.get());
  m.disc->setUserIndex(kDiscIndex);
  m.disc->setCollisionFlags(m.disc->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                            btCollisionObject::CF_NO_CONTACT_RESPONSE);
  m.disc->setActivationState(DISABLE_DEACTIVATION);
  DiscGeometry geometry(spec);
  setDiscPose(geometry.bodyRotation(), spec.origin);
  m.clearWorld();  // the bounds include the pan: made again at the next update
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

void BulletBroadphase::permute(const std::vector<int>& newOfOld) {
  Impl& m = *impl_;
  std::vector<btBroadphaseProxy*> beads(std::max(m.beads.size(), newOfOld.size()), nullptr);
  for (std::size_t i = 0; i < m.beads.size() && i < newOfOld.size(); ++i) {
    btBroadphaseProxy* proxy = m.beads[i];
    if (!proxy) continue;
    const std::size_t k = static_cast<std::size_t>(newOfOld[i]);
    proxy->m_clientObject = Impl::beadTag(k);
    beads[k] = proxy;
  }
  m.beads.swap(beads);
}

void BulletBroadphase::update(const std::vector<Eigen::Vector3d>& position,
                              const std::vector<double>& radius,
                              const std::vector<std::uint8_t>& lost, double margin,
                              std::vector<std::pair<int, int>>& beadPairs,
                              std::vector<int>& discBeads) {
  Impl& m = *impl_;
  const std::size_t n = position.size();
  if (m.beads.size() < n) m.beads.resize(n, nullptr);

  // Bounds of everything that takes part; a broadphase that no longer holds them is re-made.
  btVector3 mn(1e300, 1e300, 1e300), mx(-1e300, -1e300, -1e300);
  btVector3 discMin(0, 0, 0), discMax(0, 0, 0);
  if (m.disc) {
    // The exact AABB of the pan's cylinder (axisymmetric, so spinning does not change it);
    // Bullet's own getAabb would be a box-rotated estimate.
    m.discShape->getAabb(m.disc->getWorldTransform(), discMin, discMax);
    mn.setMin(discMin);
    mx.setMax(discMax);
  }
  int active = m.disc ? 1 : 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (lost[i]) continue;
    const btVector3 c = m.toBullet(position[i]);
    const double h = (radius[i] + margin) * m.scale;
    mn.setMin(c - btVector3(h, h, h));
    mx.setMax(c + btVector3(h, h, h));
    ++active;
  }
  if (!m.world || static_cast<int>(n) + 1 > m.capacity || (active > 0 && !m.insideBounds(mn, mx)))
    m.makeWorld(mn, mx, static_cast<int>(n) + 1);

  btDispatcher* dispatcher = &m.dispatcher;
  btBroadphaseInterface* bp = m.broadphase.get();
  if (m.disc) bp->setAabb(m.disc->getBroadphaseHandle(), discMin, discMax, dispatcher);
  for (std::size_t i = 0; i < n; ++i) {
    if (lost[i]) {  // a retired bead leaves the broadphase for good
      m.removeBead(i);
      continue;
    }
    const btVector3 centre = m.toBullet(position[i]);
    const double half = (radius[i] + margin) * m.scale;
    const btVector3 extent(half, half, half);
    if (!m.beads[i])
      m.beads[i] = bp->createProxy(centre - extent, centre + extent, SPHERE_SHAPE_PROXYTYPE,
                                   Impl::beadTag(i), btBroadphaseProxy::DefaultFilter,
                                   btBroadphaseProxy::AllFilter, dispatcher);
    else
      bp->setAabb(m.beads[i], centre - extent, centre + extent, dispatcher);
  }
  bp->calculateOverlappingPairs(dispatcher);

  beadPairs.clear();
  discBeads.clear();
  btOverlappingPairCache* cache = bp->getOverlappingPairCache();
  const btBroadphasePairArray& pairs = cache->getOverlappingPairArray();
  std::size_t beadBead = 0;
  for (int k = 0; k < pairs.size(); ++k) {
    int i = m.indexOf(pairs[k].m_pProxy0), j = m.indexOf(pairs[k].m_pProxy1);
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
