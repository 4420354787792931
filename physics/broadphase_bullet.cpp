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
#include "physics/release_memory.h"

namespace discsim {

namespace {
constexpr int kDiscIndex = -1;
/// Ghosts past a tile's keep distance are removed once this many (or a 64th of its members, if
/// more) have gathered.
constexpr std::size_t kGhostsRemovedTogether = 32;
/// Beads farther than this from the lab origin on any axis take no part (unit: m).
constexpr double kReach = 1e4;
/// A group's box spans at most this many of the widest bead's boxes on each axis when made
/// (the beads of a run that would stretch it further start a new group).
constexpr double kGroupSpanInBoxes = 4.0;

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

/// Sweep and prune that takes and gives back many proxies at once. Bullet inserts a proxy by
/// sorting each of its six edges down its axis, and removes one by sorting its edges up past all
/// the edges above: each costs O(N), with a write to the handle of every edge passed. That is
/// minutes for 100 000 beads at the first build, and a pass over a tile per ghost that comes or
/// goes (many while a bed settles, about one a build at 100 000 beads once it turns; Bullet's
/// removal also scans the whole pair cache each time). Here a batch costs one pass over each
/// axis, O(N + k log k) for k proxies:
///  - addBulk sorts the new edges, merges them into each axis from the back, and finds the new
///    boxes' overlaps with one sweep along x (a new box is tested against every open box, an old
///    one against the open new ones);
///  - removeBulk drops the gone edges from each axis in one compaction, and their pairs from the
///    cache in one scan.
/// The pair cache then holds the same pairs as after Bullet's one-by-one insertions and removals
/// (boxes overlapping on all three axes, by edge order): a min edge's position is even and a max
/// edge's odd, so ties between positions never decide an overlap.
class BulkSweepAndPrune : public bt32BitAxisSweep3 {
 public:
  BulkSweepAndPrune(const btVector3& worldMin, const btVector3& worldMax, unsigned maxHandles,
                    SweepPairCache* cache)
      : bt32BitAxisSweep3(worldMin, worldMax, maxHandles, cache,
                          /*disableRaycastAccelerator=*/true),
        cache_(cache) {}

  struct NewProxy {
    btVector3 min, max;
    void* owner;
  };

  /// Adds the proxies (their pairs with each other and with the proxies already present) and
  /// returns their handles in the same order.
  std::vector<btBroadphaseProxy*> addBulk(const std::vector<NewProxy>& proxies) {
    std::vector<btBroadphaseProxy*> handles;
    if (proxies.empty()) return handles;
    if (m_numHandles + proxies.size() + 1 > m_maxHandles)
      throw std::length_error("sweep and prune: too many proxies");
    const unsigned oldLast = m_numHandles * 2;         // edges 1 .. oldLast, then the max sentinel
    std::vector<std::uint8_t> fresh(m_maxHandles, 0);  // per handle, 1 = new
    handles.reserve(proxies.size());
    std::vector<Edge> added[3];
    for (std::vector<Edge>& a : added) a.reserve(2 * proxies.size());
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
      fresh[h] = 1;
      for (int axis = 0; axis < 3; ++axis) {
        Edge e;
        e.m_pos = mn[axis];
        e.m_handle = h;
        added[axis].push_back(e);
        e.m_pos = mx[axis];
        added[axis].push_back(e);
      }
      handles.push_back(handle);
    }
    const unsigned last = m_numHandles * 2;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<Edge>& in = added[axis];
      std::sort(in.begin(), in.end(), [](const Edge& a, const Edge& b) {
        return a.m_pos != b.m_pos ? a.m_pos < b.m_pos : a.m_handle < b.m_handle;
      });
      // Merged from the back, so that no edge is overwritten before it is moved; at equal
      // positions the new edge goes above the old, as Bullet's insertion sort leaves it. Below
      // the lowest new edge nothing moves.
      Edge* edges = m_pEdges[axis];
      edges[last + 1] = edges[oldLast + 1];  // the max sentinel
      long a = static_cast<long>(oldLast), b = static_cast<long>(in.size()) - 1;
      unsigned w = last;
      while (b >= 0) {
        if (a >= 1 && edges[a].m_pos > in[static_cast<std::size_t>(b)].m_pos)
          edges[w--] = edges[a--];
        else
          edges[w--] = in[static_cast<std::size_t>(b--)];
      }
      for (unsigned e = w + 1; e <= last; ++e) {
        Handle* handle = getHandle(edges[e].m_handle);
        if (edges[e].IsMax())
          handle->m_maxEdges[axis] = e;
        else
          handle->m_minEdges[axis] = e;
      }
      m_pHandles[0].m_maxEdges[axis] = last + 1;
    }
    // One sweep along x: a box opening while another is open overlaps it on x; the other two
    // axes are tested as Bullet tests them (testOverlap2D, by edge order). Pairs of two old
    // boxes are in the cache already.
    std::vector<unsigned> open, openNew;
    std::vector<std::uint32_t> slot(m_maxHandles), slotNew(m_maxHandles);  // place in the sets
    auto drop = [](std::vector<unsigned>& set, std::vector<std::uint32_t>& at, unsigned h) {
      const std::uint32_t s = at[h];
      set[s] = set.back();
      at[set[s]] = s;
      set.pop_back();
    };
    const Edge* edges = m_pEdges[0];
    for (unsigned e = 1; e <= last; ++e) {
      const unsigned h = edges[e].m_handle;
      const bool isNew = fresh[h] != 0;
      if (edges[e].IsMax()) {
        drop(open, slot, h);
        if (isNew) drop(openNew, slotNew, h);
        continue;
      }
      Handle* handle = getHandle(h);
      for (unsigned other : isNew ? open : openNew) {
        Handle* o = getHandle(other);
        if (testOverlap2D(handle, o, 1, 2)) {
          m_pairCache->addOverlappingPair(handle, o);
          if (m_userPairCallback) m_userPairCallback->addOverlappingPair(handle, o);
        }
      }
      slot[h] = static_cast<std::uint32_t>(open.size());
      open.push_back(h);
      if (isNew) {
        slotNew[h] = static_cast<std::uint32_t>(openNew.size());
        openNew.push_back(h);
      }
    }
    return handles;
  }

  /// Removes the proxies and all their pairs.
  void removeBulk(const std::vector<btBroadphaseProxy*>& proxies) {
    if (proxies.empty()) return;
    std::vector<std::uint8_t> mark(m_maxHandles, 0);  // per handle, 1 = to remove
    for (const btBroadphaseProxy* p : proxies) mark[static_cast<std::size_t>(p->m_uniqueId)] = 1;
    const std::uint8_t* gone = mark.data();
    cache_->pairs.eraseIf([gone](std::uint32_t a, std::uint32_t b) { return gone[a] || gone[b]; });
    const unsigned last = m_numHandles * 2;
    for (int axis = 0; axis < 3; ++axis) {
      Edge* edges = m_pEdges[axis];
      unsigned w = 1;
      for (unsigned e = 1; e <= last; ++e) {
        const unsigned h = edges[e].m_handle;
        if (gone[h]) continue;
        if (w != e) {
          edges[w] = edges[e];
          Handle* handle = getHandle(h);
          if (edges[w].IsMax())
            handle->m_maxEdges[axis] = w;
          else
            handle->m_minEdges[axis] = w;
        }
        ++w;
      }
      edges[w] = edges[last + 1];  // the max sentinel
      m_pHandles[0].m_maxEdges[axis] = w;
    }
    for (const btBroadphaseProxy* p : proxies) freeHandle(static_cast<unsigned>(p->m_uniqueId));
  }

 private:
  SweepPairCache* cache_;
};

}  // namespace

/// One tile of the space: a broadphase of its own holding the beads within the ghost reach of
/// its region (see the header), and the pan.
struct Tile {
  std::unique_ptr<SweepPairCache> sweepPairs;  ///< the sweep and prune's pairs (dbvt: Bullet's)
  std::unique_ptr<btBroadphaseInterface> broadphase;
  btBroadphaseProxy* disc = nullptr;  ///< the pan's proxy here
  /// An item (a group of beads, or one bead: BulletBroadphase::setGroupSize) held here: its index
  /// and proxy. By increasing item; a list rather than a slot per item, so that memory grows with
  /// the items held, not with items times tiles.
  struct Member {
    std::uint32_t item;
    btBroadphaseProxy* proxy;
  };
  std::vector<Member> members;
  static bool byItem(const Member& a, const Member& b) { return a.item < b.item; }
  /// Sweep and prune only: the item (or kDiscIndex) of each handle id, set at each update from
  /// the members, so that the read-out looks a pair's items up in 4 bytes a handle instead of in
  /// Bullet's 128-byte handles (scattered: a cache miss per lookup). Stale for free handles,
  /// which hold no pairs.
  std::vector<int> itemOfHandle;
  int capacity = 0;  ///< sweep and prune handles (0: no limit)
  // The region, on the two cut axes (Bullet units): lo[a] <= x < hi[a].
  double lo[2] = {-HUGE_VAL, -HUGE_VAL}, hi[2] = {HUGE_VAL, HUGE_VAL};
  bool full = false;  ///< this update needed more handles than the capacity
  std::size_t homes = 0;
  // This update's output: the pairs and pan beads whose (lower) item lives here.
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> discBeads;
  std::size_t beadBead = 0;   ///< bead pairs read out (tested, with groups)
  std::size_t itemPairs = 0;  ///< pairs of items (proxies) read out
  /// With groups, this update's pairs of items (lower item living here first), then the same
  /// by lower item (CSR: rows by item, partners).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> itemPairList;
  std::vector<std::uint32_t> itemRow, itemPartner;
  // The last update's output sizes: the next one reserves a little more than these, so that
  // output freed between builds (releaseOutput) is mapped once, not grown by doubling.
  std::size_t lastPairs = 0, lastDiscBeads = 0;
  std::size_t added = 0, removed = 0;  ///< proxies added and removed by this update
  /// This update's items in play that may lie within reach of the region (a superset: the
  /// exact test is made here), by increasing item: one pass over the items finds them for all
  /// tiles, so that no tile scans the whole bed.
  std::vector<std::uint32_t> near;

  /// Removes the proxies and their pairs: the sweep and prune all at once (removeBulk).
  void removeProxies(const std::vector<btBroadphaseProxy*>& proxies, btDispatcher& dispatcher) {
    if (sweepPairs) {
      static_cast<BulkSweepAndPrune*>(broadphase.get())->removeBulk(proxies);
      return;
    }
    for (btBroadphaseProxy* p : proxies) broadphase->destroyProxy(p, &dispatcher);
  }

  /// How far a point lies outside the region (Chebyshev, on the cut axes; 0 inside).
  double gap(const btVector3& c, const int axis[2]) const {
    double d = 0.0;
    for (int a = 0; a < 2; ++a) {
      const double x = c[axis[a]];
      d = std::max(d, std::max(lo[a] - x, x - hi[a]));
    }
    return d;
  }
};

struct BulletBroadphase::Impl {
  static constexpr std::size_t kBeadsPerTile = BulletBroadphase::kBeadsPerTile;
  static constexpr std::size_t kMaxTiles = BulletBroadphase::kMaxTiles;
  static constexpr int kMaxGroupSize = BulletBroadphase::kMaxGroupSize;
  double scale;
  BroadphaseKind kind;
  int tilesWanted = 0;  ///< 0 = one per thread, more for large beds (tileCount)
  int threads = 1;
  int group = 1;  ///< beads per proxy, at most (setGroupSize)
  ParallelFor parallelFor;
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
  // Created at the first update: the sweep and prune needs the world's bounds and a handle
  // capacity; the tiles are made again (every proxy re-created) when outgrown or unbalanced.
  std::vector<std::unique_ptr<Tile>> tiles;
  std::unique_ptr<btCollisionWorld> world;  ///< holds the pan (kinematic body) in tile 0
  btVector3 boundsMin{0, 0, 0}, boundsMax{0, 0, 0};
  int cutAxis[2] = {0, 1};  ///< the axes the tiles are cut along (Bullet frame)
  /// The grid's cuts on each cut axis (increasing): tile a * (cuts[1].size() + 1) + b spans
  /// [cuts[0][a - 1], cuts[0][a]) x [cuts[1][b - 1], cuts[1][b]), unbounded at the ends.
  std::vector<double> cuts[2];
  double imbalanceAtCut = 0.0;  ///< busiest tile's home beads over the mean (0: not yet known)
  bool recut = false;           ///< re-make the tiles at the next update
  // Per bead, this update (Bullet frame and units): centre; whether out of play.
  std::vector<btVector3> centre;
  std::vector<std::uint8_t> outOfPlay;  ///< 1 = retired or out of reach
  // Per item, this update: its box (the union of its beads' boxes in play; Bullet frame and
  // units), whether out of play (no bead in play), home tile (-1: out of play).
  std::vector<btVector3> itemMin, itemMax;
  std::vector<std::uint8_t> itemOut;
  std::vector<int> home;
  /// Item g holds beads itemStart[g] .. itemStart[g + 1] - 1: a run of at most `group`
  /// consecutive beads, cut short where the next bead would stretch its box past the group span.
  /// Kept from one update to the next (the items' proxies with them) until the tiles are made
  /// again; beads added since are grouped into new items at the end.
  std::vector<std::uint32_t> itemStart{0};
  btVector3 itemCentre(std::size_t g) const { return 0.5 * (itemMin[g] + itemMax[g]); }
  std::size_t beadBegin(std::size_t g) const { return itemStart[g]; }
  std::size_t beadEnd(std::size_t g) const { return itemStart[g + 1]; }

  /// An empty box (lo > hi on every axis: a union with it is the other box).
  static void emptyBox(btVector3& lo, btVector3& hi) {
    lo = btVector3(HUGE_VAL, HUGE_VAL, HUGE_VAL);
    hi = -lo;
  }
  /// Bead i's box this update, centre +- (radius + margin) (Bullet units); empty out of play.
  void beadBox(std::size_t i, const std::vector<double>& radius, double margin, btVector3& lo,
               btVector3& hi) const {
    if (outOfPlay[i]) return emptyBox(lo, hi);
    const double h = (radius[i] + margin) * scale;
    lo = centre[i] - btVector3(h, h, h);
    hi = centre[i] + btVector3(h, h, h);
  }

  /// Groups beads from `first` on (the items before them kept), by this update's centres: an item
  /// ends after `group` beads, or before a bead in play whose box would take the item's box past
  /// `span` (Bullet units) on an axis. Beads out of play join the run without widening it.
  void groupBeads(std::size_t first, const std::vector<double>& radius, double margin,
                  double span) {
    const std::size_t n = centre.size();
    itemStart.resize(static_cast<std::size_t>(
        std::upper_bound(itemStart.begin(), itemStart.end(), first) - itemStart.begin()));
    if (itemStart.back() != first) itemStart.push_back(static_cast<std::uint32_t>(first));
    btVector3 lo, hi;  // the current item's box
    emptyBox(lo, hi);
    std::size_t start = first;
    for (std::size_t i = first; i < n; ++i) {
      btVector3 beadLo, beadHi;
      beadBox(i, radius, margin, beadLo, beadHi);
      btVector3 boxLo = lo, boxHi = hi;
      boxLo.setMin(beadLo);
      boxHi.setMax(beadHi);
      const btVector3 extent = boxHi - boxLo;
      const bool tooWide =
          !outOfPlay[i] && (extent.x() > span || extent.y() > span || extent.z() > span);
      if ((i - start == static_cast<std::size_t>(group) || tooWide) && i > start) {
        itemStart.push_back(static_cast<std::uint32_t>(i));
        start = i;
        boxLo = beadLo;
        boxHi = beadHi;
      }
      lo = boxLo;
      hi = boxHi;
    }
    if (n > start) itemStart.push_back(static_cast<std::uint32_t>(n));
  }
  std::unique_ptr<btCylinderShapeZ> discShape;
  std::unique_ptr<btCollisionObject> disc;
  btVector3 discMin{0, 0, 0}, discMax{0, 0, 0};  ///< the pan's AABB this update

  Impl(double s, BroadphaseKind k) : scale(s), kind(k) {}
  ~Impl() { clearWorld(); }

  static void* itemTag(std::size_t i) {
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
  void clearWorld() {
    if (!world) return;
    for (auto& tile : tiles) {
      Tile& t = *tile;
      // Destroying a proxy scans the whole pair cache for its pairs, so destroying N of them
      // costs N times the cache (minutes at 100 000 beads). The cache is emptied first
      // (Bullet's pair by pair from the back, each removal a hash lookup).
      if (t.sweepPairs) {
        t.sweepPairs->pairs.clear();
      } else {
        btOverlappingPairCache* cache = t.broadphase->getOverlappingPairCache();
        for (int k = cache->getNumOverlappingPairs() - 1; k >= 0; --k) {
          const btBroadphasePair& pair = cache->getOverlappingPairArray()[k];
          cache->removeOverlappingPair(pair.m_pProxy0, pair.m_pProxy1, &dispatcher);
        }
      }
      if (kind == BroadphaseKind::DynamicTree)
        for (const Tile::Member& b : t.members)  // each its own block
          t.broadphase->destroyProxy(b.proxy, &dispatcher);
      // The sweep and prune keeps its handles in one array, freed with it; removing them one by
      // one would move each one's edges past all the others' (O(N^2)).
    }
    if (disc) world->removeCollisionObject(disc.get());
    world.reset();
    tiles.clear();
  }
  bool insideBounds(const btVector3& mn, const btVector3& mx) const {
    for (int a = 0; a < 3; ++a)
      if (mn[a] < boundsMin[a] || mx[a] > boundsMax[a]) return false;
    return true;
  }

  /// Cuts at the quantiles of the items' centres on one axis into at most `parts` intervals,
  /// none narrower than minWidth (Bullet units).
  std::vector<double> quantileCuts(int axis, int parts, double minWidth) const {
    std::vector<double> x;
    for (std::size_t i = 0; i < itemOut.size(); ++i)
      if (!itemOut[i]) x.push_back(itemCentre(i)[axis]);
    std::vector<double> cuts;
    if (parts <= 1 || x.size() < 2) return cuts;
    std::sort(x.begin(), x.end());
    for (int k = 1; k < parts; ++k) {
      const double c = x[x.size() * static_cast<std::size_t>(k) / static_cast<std::size_t>(parts)];
      if (c - x.front() < 0.5 * minWidth || x.back() - c < 0.5 * minWidth) continue;
      if (!cuts.empty() && c - cuts.back() < minWidth) continue;
      cuts.push_back(c);
    }
    return cuts;
  }

  /// The tile count for `active` items: tilesWanted, or (0) one per thread and one per
  /// kBeadsPerTile items, whichever is more.
  int tileCount(std::size_t active) const {
    if (kind == BroadphaseKind::DynamicTree) return 1;
    if (tilesWanted > 0) return tilesWanted;
    int bySize = static_cast<int>(std::min<std::size_t>(active / kBeadsPerTile, kMaxTiles));
    if (bySize > 3) bySize &= ~1;  // even, so that the grid can be near square (no 13 x 1)
    return std::max(std::max(threads, bySize), 1);
  }

  /// (Re)makes the tiles around the items' centres (this update's), inside [mn, mx] (Bullet
  /// units); `reach` is the ghost reach of a new member.
  void makeWorld(btVector3 mn, btVector3 mx, double reach, double keep) {
    clearWorld();
    const btVector3 extent = mx - mn;
    const double pad = std::max(0.5 * extent.length(), 10.0);  // 10 Bullet units = 0.1 m
    boundsMin = mn - btVector3(pad, pad, pad);
    boundsMax = mx + btVector3(pad, pad, pad);
    std::size_t active = 0;
    btVector3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
    for (std::size_t i = 0; i < itemOut.size(); ++i) {
      if (itemOut[i]) continue;
      ++active;
      lo.setMin(itemCentre(i));
      hi.setMax(itemCentre(i));
    }
    // The cut axes: the beds's two longest; the tile grid as near square as the count allows.
    double spread[3];
    for (int a = 0; a < 3; ++a) spread[a] = active > 0 ? hi[a] - lo[a] : 0.0;
    int order[3] = {0, 1, 2};
    std::sort(order, order + 3, [&](int a, int b) { return spread[a] > spread[b]; });
    cutAxis[0] = order[0];
    cutAxis[1] = order[1];
    const int count = tileCount(active);
    int parts0 = count, parts1 = 1;
    double best = HUGE_VAL;
    for (int p0 = 1; p0 <= count; ++p0) {
      if (count % p0 != 0) continue;
      const int p1 = count / p0;
      const double a = std::max(spread[order[0]] / p0, 1e-9),
                   b = std::max(spread[order[1]] / p1, 1e-9);
      const double skew = std::abs(std::log(a / b));
      if (skew < best) best = skew, parts0 = p0, parts1 = p1;
    }
    const double minWidth = keep;  // no tile narrower than a ghost band
    cuts[0] = quantileCuts(cutAxis[0], parts0, minWidth);
    cuts[1] = quantileCuts(cutAxis[1], parts1, minWidth);
    const std::vector<double>& cuts0 = cuts[0];
    const std::vector<double>& cuts1 = cuts[1];
    const std::size_t n0 = cuts0.size() + 1, n1 = cuts1.size() + 1;
    if (disc) discShape->getAabb(disc->getWorldTransform(), discMin, discMax);
    for (std::size_t a = 0; a < n0; ++a)
      for (std::size_t b = 0; b < n1; ++b) {
        auto tile = std::make_unique<Tile>();
        Tile& t = *tile;
        t.lo[0] = a > 0 ? cuts0[a - 1] : -HUGE_VAL;
        t.hi[0] = a + 1 < n0 ? cuts0[a] : HUGE_VAL;
        t.lo[1] = b > 0 ? cuts1[b - 1] : -HUGE_VAL;
        t.hi[1] = b + 1 < n1 ? cuts1[b] : HUGE_VAL;
        if (kind == BroadphaseKind::SweepAndPrune) {
          int members = 0;
          for (std::size_t i = 0; i < itemOut.size(); ++i)
            if (!itemOut[i] && t.gap(itemCentre(i), cutAxis) <= reach) ++members;
          // Handles are preallocated (about 130 bytes each, plus 48 bytes of edges): room for a
          // quarter more than now (an eighth for one tile), beyond that the tiles are re-made.
          const int room = n0 * n1 == 1 ? members / 8 : members / 4;
          t.capacity = std::max(members + room + 16, 1024);
          // No ray-cast accelerator: by default the sweep and prune keeps a second broadphase (a
          // dynamic AABB tree) in step with every proxy for ray tests, which nothing here makes.
          t.sweepPairs = std::make_unique<SweepPairCache>();
          t.broadphase = std::make_unique<BulkSweepAndPrune>(boundsMin, boundsMax, t.capacity,
                                                             t.sweepPairs.get());
        } else {
          t.broadphase = std::make_unique<btDbvtBroadphase>();
        }
        tiles.push_back(std::move(tile));
      }
    world =
        std::make_unique<btCollisionWorld>(&dispatcher, tiles[0]->broadphase.get(), &configuration);
    if (disc) {
      world->addCollisionObject(disc.get());
      btBroadphaseProxy* proxy = disc->getBroadphaseHandle();
      tiles[0]->disc = proxy;
      for (std::size_t k = 1; k < tiles.size(); ++k)
        tiles[k]->disc = tiles[k]->broadphase->createProxy(
            discMin, discMax, CYLINDER_SHAPE_PROXYTYPE, disc.get(), proxy->m_collisionFilterGroup,
            proxy->m_collisionFilterMask, &dispatcher);
    }
    recut = false;
    imbalanceAtCut = 0.0;  // set from the first update's home counts
  }

  /// The tile whose region holds point c (lo <= x < hi on both cut axes).
  int homeOf(const btVector3& c) const {
    const std::size_t a = static_cast<std::size_t>(
        std::upper_bound(cuts[0].begin(), cuts[0].end(), c[cutAxis[0]]) - cuts[0].begin());
    const std::size_t b = static_cast<std::size_t>(
        std::upper_bound(cuts[1].begin(), cuts[1].end(), c[cutAxis[1]]) - cuts[1].begin());
    return static_cast<int>(a * (cuts[1].size() + 1) + b);
  }

  /// Each item's home, and each tile's near list and home count: the tiles whose regions come
  /// within `reach` of the item (at most two along each cut axis), found by bisection on the
  /// cuts, with a margin for rounding (updateTile makes the exact test).
  void assignItems(double reach) {
    const std::size_t n = itemOut.size();
    const double wide = reach * (1.0 + 1e-6) + 1e-6;
    for (auto& t : tiles) {
      t->near.clear();
      t->homes = 0;
    }
    home.assign(n, -1);
    const std::size_t stride = cuts[1].size() + 1;
    for (std::size_t i = 0; i < n; ++i) {
      if (itemOut[i]) continue;
      const btVector3 c = itemCentre(i);
      const int own = homeOf(c);
      home[i] = own;
      ++tiles[static_cast<std::size_t>(own)]->homes;
      std::size_t first[2], last[2];  // tile ranges within reach, on each cut axis
      for (int a = 0; a < 2; ++a) {
        const double x = c[cutAxis[a]];
        // Tile r spans [cuts[r - 1], cuts[r]): within reach if cuts[r] >= x - reach and
        // cuts[r - 1] <= x + reach.
        first[a] = static_cast<std::size_t>(
            std::lower_bound(cuts[a].begin(), cuts[a].end(), x - wide) - cuts[a].begin());
        last[a] = static_cast<std::size_t>(
            std::upper_bound(cuts[a].begin(), cuts[a].end(), x + wide) - cuts[a].begin());
      }
      for (std::size_t a = first[0]; a <= last[0]; ++a)
        for (std::size_t b = first[1]; b <= last[1]; ++b)
          tiles[a * stride + b]->near.push_back(static_cast<std::uint32_t>(i));
    }
  }

  /// The beads of item `of` in play whose boxes meet item `against`'s box, into out; their count.
  int sift(std::size_t of, std::size_t against, double margin, const std::vector<double>& radius,
           std::uint32_t* out) const {
    const btVector3& lo = itemMin[against];
    const btVector3& hi = itemMax[against];
    const double loX = lo.x(), loY = lo.y(), loZ = lo.z(), hiX = hi.x(), hiY = hi.y(), hiZ = hi.z();
    int count = 0;
    for (std::size_t u = beadBegin(of); u < beadEnd(of); ++u) {
      const double h = (radius[u] + margin) * scale;
      const btVector3& c = centre[u];
      // Every test made, combined with & rather than &&: whether a bead meets the box is close
      // to a coin toss, so a branch per test would mispredict often.
      const bool meets = (outOfPlay[u] == 0) & (c.x() + h >= loX) & (c.x() - h <= hiX) &
                         (c.y() + h >= loY) & (c.y() - h <= hiY) & (c.z() + h >= loZ) &
                         (c.z() - h <= hiZ);
      out[count] = static_cast<std::uint32_t>(u);
      count += meets ? 1 : 0;
    }
    return count;
  }

  /// Brings tile k's proxies to this update's items and reads out the pairs it owns.
  void updateTile(std::size_t k, const std::vector<double>& radius, double margin, double reach,
                  double keep, PairTest test, const std::vector<Eigen::Vector3d>& position) {
    Tile& t = *tiles[k];
    btBroadphaseInterface* bp = t.broadphase.get();
    const std::size_t n = itemOut.size();
    if (t.disc) bp->setAabb(t.disc, discMin, discMax, &dispatcher);
    std::vector<BulkSweepAndPrune::NewProxy> fresh;
    std::vector<std::uint32_t> freshItem;
    std::vector<btBroadphaseProxy*> gone;  // removed together, after the pass
    std::size_t beyond = 0;                // members now past the keep distance
    // One pass over the member list and, in step, the items near the region (both by increasing
    // item): members retired or beyond the keep distance leave, the others get their boxes,
    // items within reach that are not members yet are collected. Kept members are compacted in
    // place.
    constexpr std::size_t kNone = ~std::size_t{0};
    std::size_t read = 0, write = 0, next = 0;
    const std::size_t held = t.members.size(), nearby = t.near.size();
    while (read < held || next < nearby) {
      const std::size_t m = read < held ? t.members[read].item : kNone;
      const std::size_t c = next < nearby ? t.near[next] : kNone;
      const std::size_t i = std::min(m, c);
      next += c == i ? 1 : 0;
      btBroadphaseProxy* proxy = m == i ? t.members[read++].proxy : nullptr;
      if (i >= n || itemOut[i]) {  // a retired item (or one past the item count) leaves
        if (proxy) gone.push_back(proxy);
        continue;
      }
      const double d = t.gap(itemCentre(i), cutAxis);
      if (proxy) {
        bp->setAabb(proxy, itemMin[i], itemMax[i], &dispatcher);
        t.members[write++] = {static_cast<std::uint32_t>(i), proxy};
        beyond += d > keep ? 1 : 0;
      } else if (d <= reach) {
        fresh.push_back({itemMin[i], itemMax[i], itemTag(i)});
        freshItem.push_back(static_cast<std::uint32_t>(i));
      }
    }
    t.members.resize(write);
    // Ghosts past the keep distance leave together, once enough of them have gathered: a removal
    // costs a pass over the tile's edges and pairs however many go (removeBulk), and a ghost kept
    // a little longer costs only its box's update. Until then they stay members (correct, if
    // idle: a pair is reported by its lower item's home tile alone).
    if (beyond >= std::max<std::size_t>(kGhostsRemovedTogether, write / 64)) {
      std::size_t kept = 0;
      for (const Tile::Member& m : t.members) {
        if (t.gap(itemCentre(m.item), cutAxis) > keep)
          gone.push_back(m.proxy);
        else
          t.members[kept++] = m;
      }
      t.members.resize(kept);
    }
    t.removeProxies(gone, dispatcher);
    t.removed = gone.size();
    if (t.capacity > 0 && static_cast<int>(t.members.size() + fresh.size()) + 2 > t.capacity) {
      t.full = true;  // the tiles are made again
      return;
    }
    // The new items (all of them at the first build, ghosts moving into reach later) go into the
    // sweep and prune at once.
    t.added = fresh.size();
    std::vector<btBroadphaseProxy*> handles;
    if (t.sweepPairs) {
      handles = static_cast<BulkSweepAndPrune*>(bp)->addBulk(fresh);
    } else {
      handles.reserve(fresh.size());
      for (const BulkSweepAndPrune::NewProxy& f : fresh)
        handles.push_back(bp->createProxy(f.min, f.max, SPHERE_SHAPE_PROXYTYPE, f.owner,
                                          btBroadphaseProxy::DefaultFilter,
                                          btBroadphaseProxy::AllFilter, &dispatcher));
    }
    const std::size_t stayed = t.members.size();
    for (std::size_t f = 0; f < handles.size(); ++f)
      t.members.push_back({freshItem[f], handles[f]});
    std::inplace_merge(t.members.begin(), t.members.begin() + static_cast<long>(stayed),
                       t.members.end(), Tile::byItem);
    bp->calculateOverlappingPairs(&dispatcher);
    if (t.sweepPairs) {
      t.itemOfHandle.resize(static_cast<std::size_t>(t.capacity));
      for (const Tile::Member& m : t.members)
        t.itemOfHandle[static_cast<std::size_t>(m.proxy->m_uniqueId)] = static_cast<int>(m.item);
      if (t.disc) t.itemOfHandle[static_cast<std::size_t>(t.disc->m_uniqueId)] = kDiscIndex;
    }

    // Read-out: a pair is this tile's if its lower item lives here, a pan pair if its item does.
    t.pairs.clear();
    t.discBeads.clear();
    reserveWithHeadroom(t.pairs, t.lastPairs);
    reserveWithHeadroom(t.discBeads, t.lastDiscBeads);
    t.beadBead = 0;
    t.itemPairs = 0;
    t.itemPairList.clear();
    const int self = static_cast<int>(k);
    // Whether a bead pair (a < b, both in play) of two overlapping items, or of one item, is
    // listed. (A NaN distance is listed: the pair loop drops it.)
    auto keepPair = [&](std::size_t a, std::size_t b) {
      if (test == PairTest::Spheres) {
        const double cut = radius[a] + radius[b] + 2.0 * margin;
        return !((position[a] - position[b]).squaredNorm() >= cut * cut);
      }
      if (group > 1) {  // the bead boxes (with a proxy per bead, Bullet's own answer)
        const double reachAB = (radius[a] + radius[b] + 2.0 * margin) * scale;
        const btVector3 gap = (centre[a] - centre[b]).absolute();
        return !((gap.x() > reachAB) | (gap.y() > reachAB) | (gap.z() > reachAB));
      }
      return true;
    };
    auto beadPair = [&](std::size_t a, std::size_t b) {
      ++t.beadBead;
      if (keepPair(a, b)) t.pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
    };
    auto take = [&](int i, int j) {
      if (i == kDiscIndex || j == kDiscIndex) {
        const std::size_t item = static_cast<std::size_t>(i == kDiscIndex ? j : i);
        if (itemOut[item] || home[item] != self) return;
        for (std::size_t bead = beadBegin(item); bead < beadEnd(item); ++bead)
          if (!outOfPlay[bead]) t.discBeads.push_back(static_cast<int>(bead));
        return;
      }
      if (i > j) std::swap(i, j);
      const std::size_t a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      if (itemOut[a] || itemOut[b] || home[a] != self) return;
      ++t.itemPairs;
      if (group == 1)  // the item is the bead
        beadPair(a, b);
      else  // read out below, by item
        t.itemPairList.emplace_back(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
    };
    if (t.sweepPairs) {
      const int* itemOf = t.itemOfHandle.data();
      t.sweepPairs->pairs.forEach(
          [&](std::uint32_t a, std::uint32_t b) { take(itemOf[a], itemOf[b]); });
    } else {
      const btBroadphasePairArray& pairs = bp->getOverlappingPairCache()->getOverlappingPairArray();
      for (int p = 0; p < pairs.size(); ++p)
        take(indexOf(pairs[p].m_pProxy0), indexOf(pairs[p].m_pProxy1));
    }
    // With groups, each item living here in turn (by increasing item, so that its beads and
    // its partners' stay in cache): the pairs within it, then those with its partners. Only a
    // bead whose box meets the other item's box can pair with one of its beads: each item's beads
    // are first sifted against the other's box. Item a's beads all come before item b's.
    if (group > 1) {
      const std::size_t items = itemOut.size();
      std::vector<std::uint32_t>& row = t.itemRow;
      row.assign(items + 1, 0);
      for (const auto& ab : t.itemPairList) ++row[ab.first + 1];
      for (std::size_t a = 0; a < items; ++a) row[a + 1] += row[a];
      std::vector<std::uint32_t>& partner = t.itemPartner;
      partner.resize(t.itemPairList.size());
      for (const auto& ab : t.itemPairList) partner[row[ab.first]++] = ab.second;
      for (std::size_t a = items; a > 0; --a) row[a] = row[a - 1];
      row[0] = 0;
      std::uint32_t fromA[kMaxGroupSize], fromB[kMaxGroupSize];
      // An item pair's bead pairs are all tested and written here, the count advancing past
      // the kept ones (no branch on the answer, which is close to a coin toss), then appended.
      std::pair<int, int> found[kMaxGroupSize * kMaxGroupSize];
      auto testAll = [&](const std::uint32_t* us, int nu, const std::uint32_t* vs, int nv,
                         bool within) {
        int kept = 0;
        for (int x = 0; x < nu; ++x)
          for (int y = within ? x + 1 : 0; y < nv; ++y) {
            found[kept] = {static_cast<int>(us[x]), static_cast<int>(vs[y])};
            kept += keepPair(us[x], vs[y]) ? 1 : 0;
          }
        t.beadBead += static_cast<std::size_t>(within ? nu * (nu - 1) / 2 : nu * nv);
        t.pairs.insert(t.pairs.end(), found, found + kept);
      };
      for (const Tile::Member& m : t.members) {
        const std::size_t a = m.item;
        if (home[a] != self) continue;
        int inA = 0;  // the item's beads in play, in order
        for (std::size_t u = beadBegin(a); u < beadEnd(a); ++u) {
          fromA[inA] = static_cast<std::uint32_t>(u);
          inA += outOfPlay[u] ? 0 : 1;
        }
        testAll(fromA, inA, fromA, inA, true);
        for (std::uint32_t p = row[a]; p < row[a + 1]; ++p) {
          const std::size_t b = partner[p];
          inA = sift(a, b, margin, radius, fromA);
          if (inA == 0) continue;
          const int inB = sift(b, a, margin, radius, fromB);
          testAll(fromA, inA, fromB, inB, false);
        }
      }
    }
    trimToHeadroom(t.pairs);
    t.lastPairs = t.pairs.size();
    t.lastDiscBeads = t.discBeads.size();
  }
};

BulletBroadphase::BulletBroadphase(double scale, BroadphaseKind kind)
    : impl_(std::make_unique<Impl>(scale, kind)) {
  if (!(scale > 0.0)) throw std::invalid_argument("broadphase scale must be > 0");
}

BulletBroadphase::~BulletBroadphase() = default;

void BulletBroadphase::setDisc(const DiscSpec& spec) {
  Impl& m = *impl_;
  m.clearWorld();  // the bounds include the pan: made again at the next update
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

void BulletBroadphase::remakeTiles() { impl_->recut = true; }

void BulletBroadphase::setTiles(int tiles) {
  if (tiles < 0 || tiles > kMaxTiles)
    throw std::invalid_argument("broadphase tiles must be in [0, " + std::to_string(kMaxTiles) +
                                "]");
  impl_->tilesWanted = tiles;
  impl_->recut = true;
}

void BulletBroadphase::setGroupSize(int beads) {
  if (beads < 1 || beads > kMaxGroupSize)
    throw std::invalid_argument("broadphase group size must be in [1, " +
                                std::to_string(kMaxGroupSize) + "]");
  if (beads != impl_->group) impl_->recut = true;
  impl_->group = beads;
}

int BulletBroadphase::groupSize() const { return impl_->group; }

void BulletBroadphase::setParallelFor(int threads, ParallelFor parallelFor) {
  impl_->threads = std::max(threads, 1);
  impl_->parallelFor = std::move(parallelFor);
  impl_->recut = true;
}

void BulletBroadphase::releaseOutput() {
  Impl& m = *impl_;
  for (auto& tile : m.tiles) {
    releaseMemory(tile->pairs);
    releaseMemory(tile->discBeads);
    releaseMemory(tile->near);
    releaseMemory(tile->itemPairList);
    releaseMemory(tile->itemRow);
    releaseMemory(tile->itemPartner);
  }
  releaseMemory(m.centre);
  releaseMemory(m.home);
  releaseMemory(m.outOfPlay);
  releaseMemory(m.itemMin);
  releaseMemory(m.itemMax);
  releaseMemory(m.itemOut);
}

std::size_t BulletBroadphase::outputBytes() const {
  const Impl& m = *impl_;
  std::size_t bytes = m.centre.capacity() * sizeof(btVector3) + m.home.capacity() * sizeof(int) +
                      m.outOfPlay.capacity() +
                      (m.itemMin.capacity() + m.itemMax.capacity()) * sizeof(btVector3) +
                      m.itemOut.capacity();
  for (const auto& tile : m.tiles)
    bytes += tile->pairs.capacity() * sizeof(std::pair<int, int>) +
             tile->discBeads.capacity() * sizeof(int) +
             (tile->near.capacity() + tile->itemRow.capacity() + tile->itemPartner.capacity()) *
                 sizeof(std::uint32_t) +
             tile->itemPairList.capacity() * sizeof(tile->itemPairList[0]);
  return bytes;
}

int BulletBroadphase::tileCount() const { return static_cast<int>(impl_->tiles.size()); }

void BulletBroadphase::permute(const std::vector<int>& newOfOld) {
  Impl& m = *impl_;
  if (m.group > 1) {  // the runs of beads change: every item is new
    m.recut = true;
    return;
  }
  for (auto& tile : m.tiles) {
    std::vector<Tile::Member>& members = tile->members;
    std::vector<btBroadphaseProxy*> gone;
    std::size_t write = 0;
    for (const Tile::Member& b : members) {
      if (b.item >= newOfOld.size()) {  // not renumbered: gone
        gone.push_back(b.proxy);
        continue;
      }
      const std::size_t k = static_cast<std::size_t>(newOfOld[b.item]);
      b.proxy->m_clientObject = Impl::itemTag(k);
      members[write++] = {static_cast<std::uint32_t>(k), b.proxy};
    }
    members.resize(write);
    tile->removeProxies(gone, m.dispatcher);
    std::sort(members.begin(), members.end(), Tile::byItem);
  }
}

void BulletBroadphase::update(const std::vector<Eigen::Vector3d>& position,
                              const std::vector<double>& radius,
                              const std::vector<std::uint8_t>& lost, double margin,
                              std::vector<std::pair<int, int>>& beadPairs,
                              std::vector<int>& discBeads, PairTest test) {
  std::vector<PairSpan> parts;
  update(position, radius, lost, margin, parts, discBeads, test);
  std::size_t total = 0;
  for (const PairSpan& part : parts) total += part.size();
  beadPairs.clear();
  beadPairs.reserve(total);
  for (const PairSpan& part : parts) beadPairs.insert(beadPairs.end(), part.begin(), part.end());
}

void BulletBroadphase::update(const std::vector<Eigen::Vector3d>& position,
                              const std::vector<double>& radius,
                              const std::vector<std::uint8_t>& lost, double margin,
                              std::vector<PairSpan>& beadPairs, std::vector<int>& discBeads,
                              PairTest test) {
  Impl& m = *impl_;
  const std::size_t n = position.size();
  // A bead thrown absurdly far in this step (a blow-up: it has left the pan and is retired at the
  // end of the step) would stretch the bounds past what Bullet can quantise (infinite once
  // padded). Like a retired bead, it takes no part.
  std::vector<std::uint8_t>& out = m.outOfPlay;
  out.assign(lost.begin(), lost.end());
  out.resize(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!out[i] && !(position[i].allFinite() && position[i].cwiseAbs().maxCoeff() <= kReach))
      out[i] = 1;

  // Bounds of everything that takes part; tiles that no longer hold them are re-made.
  btVector3 mn(1e300, 1e300, 1e300), mx(-1e300, -1e300, -1e300);
  if (m.disc) {
    // The exact AABB of the pan's cylinder (axisymmetric, so spinning does not change it);
    // Bullet's own getAabb would be a box-rotated estimate.
    m.discShape->getAabb(m.disc->getWorldTransform(), m.discMin, m.discMax);
    mn.setMin(m.discMin);
    mx.setMax(m.discMax);
  }
  m.centre.resize(n);
  double boxMax = 0.0;  // the widest bead box in play (Bullet units)
  for (std::size_t i = 0; i < n; ++i) {
    if (out[i]) continue;
    m.centre[i] = m.pointToBullet(position[i]);
    boxMax = std::max(boxMax, 2.0 * (radius[i] + margin) * m.scale);
  }
  // The items: grouped again with the tiles (which hold them), or when one has spread past twice
  // the group span since (its beads parted: the sweep and prune would pair it with a crowd);
  // beads added since the last update are grouped at the end.
  const double span = kGroupSpanInBoxes * boxMax;
  const bool remake = !m.world || m.recut || m.itemStart.back() > n;
  if (remake) m.recut = true;
  m.groupBeads(remake ? 0 : m.itemStart.back(), radius, margin, span);
  double halfMax = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t items = m.itemStart.size() - 1;
    m.itemMin.resize(items);
    m.itemMax.resize(items);
    m.itemOut.assign(items, 1);
    for (std::size_t item = 0; item < items; ++item) {
      Impl::emptyBox(m.itemMin[item], m.itemMax[item]);
      for (std::size_t i = m.beadBegin(item); i < m.beadEnd(item); ++i) {
        if (out[i]) continue;
        btVector3 lo, hi;
        m.beadBox(i, radius, margin, lo, hi);
        m.itemMin[item].setMin(lo);
        m.itemMax[item].setMax(hi);
        m.itemOut[item] = 0;
      }
    }
    // Ghost reach: a pair of overlapping boxes, one of an item living in a tile, has both items
    // in it (their centres are at most the sum of their half-sizes apart on each axis; with a
    // rounding allowance); a ghost leaves a tile only past 1.5 times the reach.
    halfMax = 0.0;
    for (std::size_t i = 0; i < items; ++i) {
      if (m.itemOut[i]) continue;
      const btVector3 half = 0.5 * (m.itemMax[i] - m.itemMin[i]);
      halfMax = std::max(halfMax, std::max(half.x(), std::max(half.y(), half.z())));
    }
    if (m.recut || m.group == 1 || !(halfMax > span)) break;
    m.recut = true;  // an item spread past twice the span: all grouped again
    ++stats_.regroups;
    m.groupBeads(0, radius, margin, span);
  }
  int active = m.disc ? 1 : 0;
  for (std::size_t i = 0; i < m.itemOut.size(); ++i) {
    if (m.itemOut[i]) continue;
    mn.setMin(m.itemMin[i]);
    mx.setMax(m.itemMax[i]);
    ++active;
  }
  const double reach = 2.0 * halfMax * (1.0 + 1e-9) + 1e-9;
  const double keep = 1.5 * reach;
  if (!m.world || m.recut || (active > 0 && !m.insideBounds(mn, mx)))
    m.makeWorld(mn, mx, reach, keep);

  for (int attempt = 0;; ++attempt) {
    m.assignItems(reach);
    auto job = [&](int k) {
      m.updateTile(static_cast<std::size_t>(k), radius, margin, reach, keep, test, position);
    };
    const int count = static_cast<int>(m.tiles.size());
    if (m.parallelFor && count > 1)
      m.parallelFor(count, job);
    else
      for (int k = 0; k < count; ++k) job(k);
    bool full = false;
    for (const auto& t : m.tiles) full = full || t->full;
    if (!full) break;
    if (attempt > 0) throw std::logic_error("broadphase: tiles made again are still full");
    m.makeWorld(mn, mx, reach, keep);
  }

  std::size_t pan = 0, beadBead = 0, homes = 0, busiest = 0, itemPairs = 0;
  for (const auto& t : m.tiles) {
    stats_.proxiesAdded += static_cast<long>(t->added);
    stats_.proxiesRemoved += static_cast<long>(t->removed);
    pan += t->discBeads.size();
    beadBead += t->beadBead;
    itemPairs += t->itemPairs;
    homes += t->homes;
    busiest = std::max(busiest, t->homes);
  }
  // Each tile keeps its pairs (the caller reads them where they are: one copy of the pairs in
  // all); the pan's beads, a few per cent of the beads, are gathered.
  beadPairs.clear();
  discBeads.clear();
  discBeads.reserve(pan);
  for (const auto& t : m.tiles) {
    if (!t->pairs.empty()) beadPairs.emplace_back(t->pairs);
    discBeads.insert(discBeads.end(), t->discBeads.begin(), t->discBeads.end());
  }
  // The bed moves across the tiles (it turns with the pan in the pan's frame): when the busiest
  // tile's share of the beads has grown by a fifth since the cut, the tiles are cut again.
  if (m.tiles.size() > 1 && homes > 0) {
    const double mean = static_cast<double>(homes) / static_cast<double>(m.tiles.size());
    const double imbalance = static_cast<double>(busiest) / mean;
    if (m.imbalanceAtCut == 0.0)
      m.imbalanceAtCut = imbalance;
    else if (static_cast<double>(busiest) > 1.2 * m.imbalanceAtCut * mean + 64.0)
      m.recut = true;
  }
  ++stats_.updates;
  stats_.cachePairs = beadBead;
  stats_.groupPairs = itemPairs;
}

}  // namespace discsim
