// SPDX-License-Identifier: MIT
#include "physics/broadphase_bullet.h"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "physics/disc_geometry.h"
#include "physics/pair_set.h"

namespace discsim {

namespace {
constexpr int kDiscIndex = -1;
/// New sweep-and-prune proxies from this many on are inserted in bulk.
constexpr std::size_t kBulkInsertion = 64;
/// Beads farther than this from the lab origin on any axis take no part (unit: m).
constexpr double kReach = 1e4;

/// The sweep and prune's record of overlapping boxes: Bullet's pair-cache interface over a
/// PairSet of handle ids (pair_set.h), about a third of the memory of Bullet's hashed cache.
/// The sweep and prune only ever adds and removes pairs, and removes all pairs of a proxy it
/// destroys; the narrowphase services of a pair cache (btBroadphasePair records, collision
/// algorithms, filter and ghost callbacks) are not offered, and asking for them is a logic error.
class SweepPairCache : public btOverlappingPairCache {
 public:
  PairSet pairs;  ///< by m_uniqueId, which the sweep and prune sets to the handle's index

  btBroadphasePair* addOverlappingPair(btBroadphaseProxy* a, btBroadphaseProxy* b) override {
    if (needsBroadphaseCollision(a, b)) pairs.insert(id(a), id(b));
    return nullptr;  // the sweep and prune ignores it
  }
  void* removeOverlappingPair(btBroadphaseProxy* a, btBroadphaseProxy* b, btDispatcher*) override {
    pairs.erase(id(a), id(b));
    return nullptr;
  }
  void removeOverlappingPairsContainingProxy(btBroadphaseProxy* a, btDispatcher*) override {
    pairs.eraseAllWith(id(a));
  }
  void cleanProxyFromPairs(btBroadphaseProxy*, btDispatcher*) override {}  // nothing per pair
  void cleanOverlappingPair(btBroadphasePair&, btDispatcher*) override {}
  int getNumOverlappingPairs() const override { return static_cast<int>(pairs.size()); }
  bool needsBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
    return (a->m_collisionFilterGroup & b->m_collisionFilterMask) != 0 &&
           (b->m_collisionFilterGroup & a->m_collisionFilterMask) != 0;
  }
  bool hasDeferredRemoval() override { return false; }
  void sortOverlappingPairs(btDispatcher*) override {}

  btBroadphasePair* getOverlappingPairArrayPtr() override { unsupported("pair records"); }
  const btBroadphasePair* getOverlappingPairArrayPtr() const override {
    unsupported("pair records");
  }
  btBroadphasePairArray& getOverlappingPairArray() override { unsupported("pair records"); }
  btOverlapFilterCallback* getOverlapFilterCallback() override { return nullptr; }
  void setOverlapFilterCallback(btOverlapFilterCallback*) override { unsupported("filters"); }
  void processAllOverlappingPairs(btOverlapCallback*, btDispatcher*) override {
    unsupported("pair callbacks");
  }
  btBroadphasePair* findPair(btBroadphaseProxy*, btBroadphaseProxy*) override {
    unsupported("pair records");
  }
  void setInternalGhostPairCallback(btOverlappingPairCallback*) override {
    unsupported("ghost objects");
  }

 private:
  static std::uint32_t id(const btBroadphaseProxy* p) {
    return static_cast<std::uint32_t>(p->m_uniqueId);
  }
  [[noreturn]] static void unsupported(const char* what) {
    throw std::logic_error(std::string("sweep pair cache: no ") + what);
  }
};

/// Sweep and prune that takes many proxies at once. Bullet inserts a proxy by sorting each of
/// its six edges down its axis, an insertion sort costing O(N) per proxy: minutes for 100 000
/// beads, at the first build and whenever the broadphase is made again. addBulk appends all the
/// new edges, sorts each axis once and finds the overlaps with one sweep along x; the pair cache
/// then holds the same pairs as after the one-by-one insertion (overlap on all three axes, by
/// edge order), in another order, which no caller depends on.
class BulkSweepAndPrune : public bt32BitAxisSweep3 {
 public:
  using bt32BitAxisSweep3::bt32BitAxisSweep3;

  /// The proxy of a handle id (a pair's id in SweepPairCache).
  btBroadphaseProxy* proxyOf(std::uint32_t id) const { return getHandle(id); }

  struct NewProxy {
    btVector3 min, max;
    void* owner;
  };

  /// Adds the proxies (their pairs with each other and with the proxies already present) and
  /// returns their handles in the same order.
  std::vector<btBroadphaseProxy*> addBulk(const std::vector<NewProxy>& proxies) {
    if (m_raycastAccelerator) throw std::logic_error("bulk insertion needs no ray accelerator");
    if (m_numHandles + proxies.size() + 1 > m_maxHandles)
      throw std::length_error("sweep and prune: too many proxies");
    std::vector<btBroadphaseProxy*> handles;
    handles.reserve(proxies.size());
    for (const NewProxy& np : proxies) {
      unsigned mn[3], mx[3];
      quantize(mn, np.min, 0);
      quantize(mx, np.max, 1);
      const unsigned h = allocHandle();
      Handle* handle = getHandle(h);
      handle->m_uniqueId = static_cast<int>(h);
      handle->m_clientObject = np.owner;
      handle->m_collisionFilterGroup = btBroadphaseProxy::DefaultFilter;
      handle->m_collisionFilterMask = btBroadphaseProxy::AllFilter;
      handle->m_aabbMin = np.min;
      handle->m_aabbMax = np.max;
      const unsigned limit = m_numHandles * 2;  // as in addHandle: the max sentinel moves up 2
      for (int axis = 0; axis < 3; ++axis) {
        m_pHandles[0].m_maxEdges[axis] += 2;
        m_pEdges[axis][limit + 1] = m_pEdges[axis][limit - 1];
        m_pEdges[axis][limit - 1].m_pos = mn[axis];
        m_pEdges[axis][limit - 1].m_handle = h;
        m_pEdges[axis][limit].m_pos = mx[axis];
        m_pEdges[axis][limit].m_handle = h;
      }
      handles.push_back(handle);
    }
    // Each axis sorted once (edges 1 .. 2 n; 0 and 2 n + 1 are the sentinels). A min edge's
    // position has its low bit clear and a max edge's set, so a box's min sorts below its max.
    const unsigned last = m_numHandles * 2;
    for (int axis = 0; axis < 3; ++axis) {
      Edge* edges = m_pEdges[axis];
      std::sort(edges + 1, edges + last + 1, [](const Edge& a, const Edge& b) {
        return a.m_pos != b.m_pos ? a.m_pos < b.m_pos : a.m_handle < b.m_handle;
      });
      for (unsigned e = 1; e <= last; ++e) {
        Handle* handle = getHandle(edges[e].m_handle);
        if (edges[e].IsMax())
          handle->m_maxEdges[axis] = e;
        else
          handle->m_minEdges[axis] = e;
      }
    }
    // One sweep along x: a box opening while another is open overlaps it on x; the other two
    // axes are tested as Bullet tests them (testOverlap2D, by edge order).
    std::vector<unsigned> open;
    std::vector<std::size_t> slot(m_maxHandles, 0);
    const Edge* edges = m_pEdges[0];
    for (unsigned e = 1; e <= last; ++e) {
      const unsigned h = edges[e].m_handle;
      if (edges[e].IsMax()) {
        const std::size_t s = slot[h];
        open[s] = open.back();
        slot[open[s]] = s;
        open.pop_back();
        continue;
      }
      Handle* handle = getHandle(h);
      for (unsigned other : open) {
        Handle* o = getHandle(other);
        if (testOverlap2D(handle, o, 1, 2)) {
          m_pairCache->addOverlappingPair(handle, o);
          if (m_userPairCallback) m_userPairCallback->addOverlappingPair(handle, o);
        }
      }
      slot[h] = open.size();
      open.push_back(h);
    }
    return handles;
  }
};

}  // namespace

struct BulletBroadphase::Impl {
  double scale;
  BroadphaseKind kind;
  // Bullet's narrowphase never runs here, so its pools of contact manifolds and collision
  // algorithms (4096 each by default, about 10 MB) are cut to one element each.
  static btDefaultCollisionConstructionInfo noNarrowphasePools() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 1;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 1;
    return info;
  }
  btDefaultCollisionConfiguration configuration{noNarrowphasePools()};
  btCollisionDispatcher dispatcher{&configuration};
  // Created at the first update: the sweep-and-prune broadphase needs the world's bounds and a
  // handle capacity; both are re-made (and every proxy re-created) when outgrown.
  std::unique_ptr<SweepPairCache> sweepPairs;  ///< the sweep and prune's pairs (dbvt: Bullet's)
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btCollisionWorld> world;  ///< holds the pan, the kinematic body
  btVector3 boundsMin{0, 0, 0}, boundsMax{0, 0, 0};
  int capacity = 0;
  // Beads are bare broadphase proxies (88 bytes each, against 624 for a btCollisionObject):
  // Bullet never needs their shapes, only their AABBs. A proxy's client object encodes the bead
  // index (index + 1, never a valid pointer); the pan's is its btCollisionObject.
  std::vector<btBroadphaseProxy*> beads;  ///< nullptr = not in the broadphase (retired)
  std::vector<std::uint8_t> outOfPlay;    ///< this update: 1 = retired or out of reach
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
  // The frame Bullet sees (frameRotation, frameOrigin: its axes and origin in the lab frame).
  Eigen::Matrix3d frameRotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d frameOrigin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d discRotation = Eigen::Matrix3d::Identity();  ///< the pan's pose, lab frame
  Eigen::Vector3d discCentre = Eigen::Vector3d::Zero();        ///< (unit: m)

  /// A lab-frame point in Bullet's frame and units.
  btVector3 pointToBullet(const Eigen::Vector3d& x) const {
    return toBullet(frameRotation.transpose() * (x - frameOrigin));
  }
  /// Places the pan body at its pose seen from the frame.
  void placeDisc() {
    if (!disc) return;
    const Eigen::Matrix3d r = frameRotation.transpose() * discRotation;
    btMatrix3x3 basis(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1),
                      r(2, 2));
    disc->setWorldTransform(btTransform(basis, pointToBullet(discCentre)));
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
    // Destroying a proxy scans the whole pair cache for its pairs, so destroying N of them costs
    // N times the cache (minutes at 100 000 beads). The cache is emptied first (Bullet's pair by
    // pair from the back, each removal a hash lookup).
    if (sweepPairs) {
      sweepPairs->pairs.clear();
    } else {
      btOverlappingPairCache* cache = broadphase->getOverlappingPairCache();
      for (int k = cache->getNumOverlappingPairs() - 1; k >= 0; --k) {
        const btBroadphasePair& pair = cache->getOverlappingPairArray()[k];
        cache->removeOverlappingPair(pair.m_pProxy0, pair.m_pProxy1, &dispatcher);
      }
    }
    if (disc) world->removeCollisionObject(disc.get());
    if (kind == BroadphaseKind::DynamicTree)
      for (std::size_t i = 0; i < beads.size(); ++i) removeBead(i);  // each proxy its own block
    else
      // The sweep and prune keeps its handles in one array, freed with it; removing them one by
      // one would move each one's edges past all the others' (O(N^2)).
      std::fill(beads.begin(), beads.end(), nullptr);
    world.reset();
    broadphase.reset();
    sweepPairs.reset();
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
    if (kind == BroadphaseKind::SweepAndPrune) {
      // No ray-cast accelerator: by default the sweep and prune keeps a second broadphase (a
      // dynamic AABB tree) in step with every proxy for ray tests, which nothing here makes.
      sweepPairs = std::make_unique<SweepPairCache>();
      broadphase = std::make_unique<BulkSweepAndPrune>(
          boundsMin, boundsMax, capacity, sweepPairs.get(), /*disableRaycastAccelerator=*/true);
    } else {
      broadphase = std::make_unique<btDbvtBroadphase>();
    }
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
  m.discRotation = rotation;
  m.discCentre = origin + halfDepth * rotation.col(2);
  m.placeDisc();
}

void BulletBroadphase::setFrame(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin) {
  Impl& m = *impl_;
  m.frameRotation = rotation;
  m.frameOrigin = origin;
  m.placeDisc();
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
                              std::vector<int>& discBeads, PairTest test) {
  Impl& m = *impl_;
  const std::size_t n = position.size();
  if (m.beads.size() < n) m.beads.resize(n, nullptr);
  // A bead thrown absurdly far in this step (a blow-up: it has left the pan and is retired at the
  // end of the step) would stretch the bounds past what Bullet can quantise (infinite once
  // padded). Like a retired bead, it takes no part.
  std::vector<std::uint8_t>& out = m.outOfPlay;
  out.assign(lost.begin(), lost.end());
  out.resize(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!out[i] && !(position[i].allFinite() && position[i].cwiseAbs().maxCoeff() <= kReach))
      out[i] = 1;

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
    if (out[i]) continue;
    const btVector3 c = m.pointToBullet(position[i]);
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
  // Many new beads (the first build, a broadphase made again) go into the sweep and prune at
  // once; a few (beads added later) one by one.
  if (m.kind == BroadphaseKind::SweepAndPrune) {
    std::vector<BulkSweepAndPrune::NewProxy> fresh;
    std::vector<std::size_t> freshBead;
    for (std::size_t i = 0; i < n; ++i) {
      if (out[i] || m.beads[i]) continue;
      const btVector3 centre = m.pointToBullet(position[i]);
      const double half = (radius[i] + margin) * m.scale;
      const btVector3 extent(half, half, half);
      fresh.push_back({centre - extent, centre + extent, Impl::beadTag(i)});
      freshBead.push_back(i);
    }
    if (fresh.size() >= kBulkInsertion) {
      const std::vector<btBroadphaseProxy*> handles =
          static_cast<BulkSweepAndPrune*>(bp)->addBulk(fresh);
      for (std::size_t k = 0; k < handles.size(); ++k) m.beads[freshBead[k]] = handles[k];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i]) {  // a retired bead leaves the broadphase for good
      m.removeBead(i);
      continue;
    }
    const btVector3 centre = m.pointToBullet(position[i]);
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
  std::size_t beadBead = 0;
  auto take = [&](const btBroadphaseProxy* a, const btBroadphaseProxy* b) {
    int i = m.indexOf(a), j = m.indexOf(b);
    if (i == kDiscIndex || j == kDiscIndex) {
      const int bead = i == kDiscIndex ? j : i;
      if (!out[static_cast<std::size_t>(bead)]) discBeads.push_back(bead);
      return;
    }
    if (out[static_cast<std::size_t>(i)] || out[static_cast<std::size_t>(j)]) return;
    ++beadBead;
    if (test == PairTest::Spheres) {
      const std::size_t a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      const double cut = radius[a] + radius[b] + 2.0 * margin;
      if ((position[a] - position[b]).squaredNorm() >= cut * cut) return;
    }
    if (i > j) std::swap(i, j);
    beadPairs.emplace_back(i, j);
  };
  if (m.sweepPairs) {
    const auto* sap = static_cast<const BulkSweepAndPrune*>(bp);
    m.sweepPairs->pairs.forEach(
        [&](std::uint32_t a, std::uint32_t b) { take(sap->proxyOf(a), sap->proxyOf(b)); });
  } else {
    const btBroadphasePairArray& pairs = bp->getOverlappingPairCache()->getOverlappingPairArray();
    for (int k = 0; k < pairs.size(); ++k) take(pairs[k].m_pProxy0, pairs[k].m_pProxy1);
  }
  ++stats_.updates;
  stats_.cachePairs = beadBead;
}

}  // namespace discsim
