// SPDX-License-Identifier: MIT
#include "physics/world.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "physics/broadphase_bullet.h"
#include "physics/thread_pool.h"
#include "physics/verlet_kernels.h"

namespace discsim {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

World::World(const MaterialSet& materials, const WorldSettings& settings)
    : materials_(materials),
      settings_(settings),
      broadphase_(
          std::make_unique<BulletBroadphase>(settings.broadphaseScale, settings.broadphase)),
      pool_(std::make_unique<ThreadPool>(std::max(1, settings.threads))) {
  validate(materials_);
  if (!(settings_.timeStep > 0.0)) throw std::invalid_argument("time step must be > 0 s");
  if (!(settings_.skin > 0.0)) throw std::invalid_argument("skin must be > 0 m");
  if (settings_.forceBlockLevels < 0 || settings_.forceBlockLevels > 7)
    throw std::invalid_argument("force block levels must be in [0, 7]");
  if (settings_.reorderInterval < 0) throw std::invalid_argument("reorder interval must be >= 0");
  if (!(settings_.pairWatchInSkins > 0.0 && settings_.pairWatchInSkins <= 1.0))
    throw std::invalid_argument("pair watch level must be in (0, 1] skins");
  if (!(settings_.nearSkinInSkins >= 0.0 && settings_.nearSkinInSkins < 1.0))
    throw std::invalid_argument("near skin must be in [0, 1) skins");
  broadphase_->setTiles(settings_.broadphaseTiles);
  broadphase_->setGroupSize(settings_.broadphaseGroup);
  broadphase_->setParallelFor(pool_->size(),
                              [this](int count, const std::function<void(int)>& body) {
                                // Tile k on thread k mod T, so that each tile's sweep and prune
                                // stays in one cache.
                                const int threads = pool_->size();
                                pool_->run(
                                    [&](int t) {
                                      for (int k = t; k < count; k += threads) body(k);
                                    },
                                    std::min(threads, count));
                              });
  // Only epsd2's rolling spring is contact state; edem and cdt keep the tangential spring alone.
  neighbors_.history.withRollingTorque = settings_.rollingModel == rolling::Model::Epsd2;
  panHistory_.withRollingTorque = neighbors_.history.withRollingTorque;
  planeHistory_.withRollingTorque = neighbors_.history.withRollingTorque;
  pp_ = makePairParams(materials_.particle, materials_.particle, materials_.particleParticle);
  pw_ = makePairParams(materials_.particle, materials_.wall, materials_.particleWall);
  switch (settings_.rollingModel) {
    case rolling::Model::Edem:
      computeForcesFn_ = &World::computeForces<rolling::Model::Edem>;
      break;
    case rolling::Model::Cdt:
      computeForcesFn_ = &World::computeForces<rolling::Model::Cdt>;
      break;
    case rolling::Model::Epsd2:
      computeForcesFn_ = &World::computeForces<rolling::Model::Epsd2>;
      break;
  }
}

World::~World() = default;

void World::setDisc(const DiscSpec& spec) {
  disc_.emplace(spec);
  broadphase_->setDisc(spec);
  prepared_ = false;
}

int World::addPlane(const PlaneWall& plane) {
  PlaneWall p = plane;
  p.normal.normalize();
  planes_.push_back(p);
  prepared_ = false;
  return static_cast<int>(planes_.size()) - 1;
}

void World::invalidateNeighbors() { neighborsStale_ = true; }

ParticleStore& World::particles() {
  // The caller may move beads by hand: the closing bound is evaluated afresh at the next test.
  forgetBound();
  // or fix them, or add other ones: whether the beads are alike is found again before the pairs.
  uniformBeadsStale_ = true;
  return particles_;
}

namespace {
bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
}  // namespace

bool World::beadsUniform(bool includeLost) const {
  const ParticleStore& p = particles_;
  std::size_t first = 0;
  while (first < p.size() && !includeLost && p.lost[first]) ++first;
  if (first == p.size()) return true;
  const double r = p.radius[first], invM = p.invMass[first], invI = p.invInertia[first];
  for (std::size_t i = first + 1; i < p.size(); ++i) {
    if (!includeLost && p.lost[i]) continue;
    // Bit for bit (a zero's sign too): the partner's own would give the same sums.
    if (!sameBits(p.radius[i], r) || !sameBits(p.invMass[i], invM) ||
        !sameBits(p.invInertia[i], invI))
      return false;
  }
  return true;
}

int World::broadphaseTiles() const { return broadphase_->tileCount(); }

const BroadphaseStats& World::broadphaseStats() const { return broadphase_->stats(); }

void World::markDiscBeads() {
  discBead_.assign(particles_.size(), 0);
  for (const int b : discBeads_) discBead_[static_cast<std::size_t>(b)] = 1;
}

std::vector<int> World::contactCounts() const {
  const std::size_t n = particles_.size();
  std::vector<int> count(n, 0);
  for (std::size_t i = 0; i + 1 < neighbors_.rowStart.size() && i < n; ++i)
    for (int k = neighbors_.rowStart[i]; k < neighbors_.rowStart[i + 1]; ++k)
      if (neighbors_.touching[k]) {
        ++count[i];
        ++count[static_cast<std::size_t>(neighbors_.partner[k])];
      }
  for (std::size_t m = 0; m < discBeads_.size(); ++m)
    for (std::size_t f = 0; f < kDiscFeatureCount; ++f)
      if (m * kDiscFeatureCount + f < panTouching_.size())
        count[static_cast<std::size_t>(discBeads_[m])] += panTouching_[m * kDiscFeatureCount + f];
  const std::size_t planes = planes_.size();
  for (std::size_t i = 0; i < n && (i + 1) * planes <= planeTouching_.size(); ++i)
    for (std::size_t w = 0; w < planes; ++w) count[i] += planeTouching_[i * planes + w];
  return count;
}

std::size_t World::discSlotOf(std::size_t i) const {
  const auto it = std::lower_bound(discBeads_.begin(), discBeads_.end(), static_cast<int>(i));
  return it != discBeads_.end() && *it == static_cast<int>(i)
             ? static_cast<std::size_t>(it - discBeads_.begin())
             : discBeads_.size();
}

void World::denseWallState(std::vector<ContactHistory>& history,
                           std::vector<std::uint8_t>& touching) const {
  const std::size_t n = particles_.size(), slots = wallSlots(), planes = planes_.size();
  history.assign(n * slots, ContactHistory{});
  touching.assign(n * slots, 0);
  for (std::size_t m = 0; m < discBeads_.size(); ++m)
    for (std::size_t f = 0; f < kDiscFeatureCount; ++f) {
      const std::size_t from = m * kDiscFeatureCount + f;
      if (from >= panTouching_.size()) continue;
      const std::size_t to = static_cast<std::size_t>(discBeads_[m]) * slots + f;
      history[to] = panHistory_.get(from);
      touching[to] = panTouching_[from];
    }
  for (std::size_t i = 0; i < n && (i + 1) * planes <= planeTouching_.size(); ++i)
    for (std::size_t w = 0; w < planes; ++w) {
      history[i * slots + kDiscFeatureCount + w] = planeHistory_.get(i * planes + w);
      touching[i * slots + kDiscFeatureCount + w] = planeTouching_[i * planes + w];
    }
}

namespace {
constexpr std::uint64_t kStateMagic = 0x32657461745344ULL;  // "DSstate2"

template <class T>
void writeRaw(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <class T>
void readRaw(std::istream& in, T& value) {
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
  if (!in) throw std::runtime_error("state file truncated");
}
template <class T>
void writeVector(std::ostream& out, const std::vector<T>& v) {
  writeRaw(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void readVectorChunked(std::istream& in, std::vector<T>& v, std::uint64_t size) {
  // In chunks, so that the memory taken follows the bytes the stream really holds, never a size
  // field alone (a damaged file claiming 2^40 beads fails at its end, not in the allocator).
  constexpr std::uint64_t kChunk = std::max<std::uint64_t>(1, (std::uint64_t{1} << 20) / sizeof(T));
  v.clear();
  while (v.size() < size) {
    const std::size_t old = v.size();
    v.resize(old + static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, size - old)));
    in.read(reinterpret_cast<char*>(v.data() + old),
            static_cast<std::streamsize>((v.size() - old) * sizeof(T)));
    if (!in) throw std::runtime_error("state file truncated");
  }
  // Grown by resize, the array may hold up to twice the room it needs (the arrays of a state of
  // 100 000 beads read back held 140 bytes a bead of slack): cut back to its size.
  v.shrink_to_fit();
}
/// A vector of any length (below 2^34 bytes).
template <class T>
void readVector(std::istream& in, std::vector<T>& v) {
  std::uint64_t size = 0;
  readRaw(in, size);
  if (size > (1ULL << 34) / sizeof(T)) throw std::runtime_error("state file corrupt (array size)");
  readVectorChunked(in, v, size);
}
/// A vector of exactly `expected` elements.
template <class T>
void readVector(std::istream& in, std::vector<T>& v, std::uint64_t expected, const char* what) {
  std::uint64_t size = 0;
  readRaw(in, size);
  if (size != expected) throw std::runtime_error(std::string("state file corrupt (") + what + ")");
  readVectorChunked(in, v, size);
}
/// One field of the beads' sums (ParticleStore::Load), an array of its own as the state file
/// holds it.
template <class T>
std::vector<T> loadField(const ParticleStore& p, T ParticleStore::Load::*field) {
  std::vector<T> v(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) v[i] = p.load[i].*field;
  return v;
}
template <class T>
void setLoadField(ParticleStore& p, const std::vector<T>& v, T ParticleStore::Load::*field) {
  p.load.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) p.load[i].*field = v[i];
}
}  // namespace

void World::saveState(std::ostream& out) const {
  if (halfStepAhead_)
    throw std::logic_error("state saved between fused steps (World::advanceSteps)");
  const ParticleStore& p = particles_;
  writeRaw(out, kStateMagic);
  writeRaw(out, static_cast<std::uint64_t>(p.size()));
  writeRaw(out, static_cast<std::uint64_t>(wallSlots()));
  writeVector(out, p.position);
  writeVector(out, p.velocity);
  writeVector(out, p.angularVelocity);
  writeVector(out, loadField(p, &ParticleStore::Load::force));
  writeVector(out, loadField(p, &ParticleStore::Load::torque));
  writeVector(out, p.radius);
  writeVector(out, p.mass);
  writeVector(out, p.invMass);
  writeVector(out, p.inertia);
  writeVector(out, p.invInertia);
  writeVector(out, loadField(p, &ParticleStore::Load::rollingBudget));
  writeVector(out, p.lost);
  writeVector(out, p.id);
  writeVector(out, neighbors_.rowStart);
  writeVector(out, neighbors_.partner);
  writeVector(out, neighbors_.history.records());
  writeVector(out, neighbors_.touching);
  writeVector(out, discBeads_);
  writeVector(out, positionAtBuild_);
  {
    std::vector<ContactHistory> wallHistory;
    std::vector<std::uint8_t> wallTouching;
    denseWallState(wallHistory, wallTouching);
    writeVector(out, wallHistory);
    writeVector(out, wallTouching);
  }
  writeRaw(out, maxDisplacement2_);
  writeRaw(out, settings_.gravity);
  writeRaw(out, disc_ ? disc_->spinAngle() : 0.0);
  writeRaw(out, disc_ ? disc_->angularSpeed() : 0.0);
  writeRaw(out, diag_);
  writeRaw(out, static_cast<std::uint8_t>(prepared_ && !neighborsStale_));
  writeRaw(out, kStateMagic);
}

void World::loadState(std::istream& in) {
  // Everything is read and checked before any of it replaces the world's state, so a refused
  // stream leaves the world as it was.
  std::uint64_t magic = 0, n = 0, slots = 0;
  readRaw(in, magic);
  if (magic != kStateMagic) throw std::runtime_error("not a discsim state file");
  readRaw(in, n);
  readRaw(in, slots);
  if (slots != wallSlots())
    throw std::runtime_error("state file was written for a different set of walls");
  // Bead and pair indices are ints.
  if (n >= static_cast<std::uint64_t>(std::numeric_limits<int>::max()) / (slots + 1))
    throw std::runtime_error("state file corrupt (bead count)");
  ParticleStore p;
  readVector(in, p.position, n, "positions");
  readVector(in, p.velocity, n, "velocities");
  readVector(in, p.angularVelocity, n, "angular velocities");
  {
    std::vector<Eigen::Vector3d> force, torque;
    readVector(in, force, n, "forces");
    readVector(in, torque, n, "torques");
    setLoadField(p, force, &ParticleStore::Load::force);
    setLoadField(p, torque, &ParticleStore::Load::torque);
  }
  readVector(in, p.radius, n, "radii");
  readVector(in, p.mass, n, "masses");
  readVector(in, p.invMass, n, "masses");
  readVector(in, p.inertia, n, "inertias");
  readVector(in, p.invInertia, n, "inertias");
  {
    std::vector<double> budget;
    readVector(in, budget, n, "rolling budgets");
    setLoadField(p, budget, &ParticleStore::Load::rollingBudget);
  }
  readVector(in, p.lost, n, "lost beads");
  readVector(in, p.id, n, "bead ids");
  NeighborList list;
  readVector(in, list.rowStart);
  readVector(in, list.partner);
  std::vector<ContactHistory> listHistory;
  readVector(in, listHistory, list.partner.size(), "neighbour list");
  readVector(in, list.touching, list.partner.size(), "neighbour list");
  std::vector<int> discBeads;
  readVector(in, discBeads);
  std::vector<Eigen::Vector3d> positionAtBuild;
  readVector(in, positionAtBuild, n, "positions at the list build");
  std::vector<ContactHistory> wallHistory;
  std::vector<std::uint8_t> wallTouching;
  readVector(in, wallHistory, n * slots, "wall contacts");
  readVector(in, wallTouching, n * slots, "wall contacts");
  double maxDisplacement2 = 0.0, spin = 0.0, omega = 0.0;
  Eigen::Vector3d gravity;
  StepDiagnostics diag;
  std::uint8_t listValid = 0;
  readRaw(in, maxDisplacement2);
  readRaw(in, gravity);
  readRaw(in, spin);
  readRaw(in, omega);
  readRaw(in, diag);
  readRaw(in, listValid);
  readRaw(in, magic);
  if (magic != kStateMagic) throw std::runtime_error("state file corrupt (trailer)");

  // The neighbour list: CSR rows 0 <= rowStart[i] <= rowStart[i+1] <= P, each row's partners
  // increasing and above i (what rebuild writes and its merge relies on).
  const std::size_t pairs = list.partner.size();
  // (Empty only as saved by a world that never stepped, which has no beads.)
  if (list.rowStart.size() != n + 1 && !(n == 0 && list.rowStart.empty() && pairs == 0))
    throw std::runtime_error("state file corrupt (neighbour list)");
  if (!list.rowStart.empty()) {
    if (list.rowStart.front() != 0 || list.rowStart.back() != static_cast<long long>(pairs))
      throw std::runtime_error("state file corrupt (neighbour list)");
    for (std::size_t i = 0; i < n; ++i) {
      const int begin = list.rowStart[i], end = list.rowStart[i + 1];
      if (end < begin || end > static_cast<int>(pairs))
        throw std::runtime_error("state file corrupt (neighbour list)");
      for (int k = begin; k < end; ++k) {
        const int j = list.partner[static_cast<std::size_t>(k)];
        if (j <= static_cast<int>(i) || static_cast<std::uint64_t>(j) >= n ||
            (k > begin && j <= list.partner[static_cast<std::size_t>(k) - 1]))
          throw std::runtime_error("state file corrupt (neighbour list)");
      }
    }
  }
  for (const std::uint8_t t : list.touching)
    if (t > 1) throw std::runtime_error("state file corrupt (neighbour list)");
  {
    std::vector<std::uint8_t> seen(n, 0);  // the ids must be a permutation of 0 .. n-1
    for (const int id : p.id) {
      if (id < 0 || static_cast<std::uint64_t>(id) >= n || seen[static_cast<std::size_t>(id)])
        throw std::runtime_error("state file corrupt (bead ids)");
      seen[static_cast<std::size_t>(id)] = 1;
    }
  }
  for (std::size_t m = 0; m < discBeads.size(); ++m)  // increasing, as a build lists them
    if (discBeads[m] < 0 || static_cast<std::uint64_t>(discBeads[m]) >= n ||
        (m > 0 && discBeads[m] <= discBeads[m - 1]))
      throw std::runtime_error("state file corrupt (pan contacts)");
  for (const std::uint8_t t : wallTouching)
    if (t > 1) throw std::runtime_error("state file corrupt (wall contacts)");
  // The beads: what a step leaves (a bead whose state is not finite, or that left the pan, is
  // retired at the end of its step). Non-finite or absurd values would reach Bullet's
  // broadphase, whose bounds and quantisation assume finite boxes.
  auto finite = [](double x) { return std::isfinite(x); };
  const double maxRadius = disc_ ? disc_->spec().radius : std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < n; ++i) {
    if (p.lost[i] > 1) throw std::runtime_error("state file corrupt (lost beads)");
    if (!(p.radius[i] > 0.0 && p.radius[i] < maxRadius) || !finite(p.mass[i]) ||
        !(p.invMass[i] >= 0.0) || !finite(p.invMass[i]) || !finite(p.inertia[i]) ||
        !(p.invInertia[i] >= 0.0) || !finite(p.invInertia[i]) || !finite(p.load[i].rollingBudget))
      throw std::runtime_error("state file corrupt (bead properties)");
    if (p.lost[i]) continue;
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() ||
        !p.angularVelocity[i].allFinite() || !positionAtBuild[i].allFinite())
      throw std::runtime_error("state file corrupt (bead state not finite)");
    // Fixed beads are not held to the pan, but a bead 1000 km away would give the broadphase
    // bounds too large to quantise (infinite, once padded).
    if (!(p.position[i].cwiseAbs().maxCoeff() <= 1e6))
      throw std::runtime_error("state file corrupt (bead more than 1e6 m away)");
    if (disc_ && p.invMass[i] > 0.0 && !disc_->contains(p.position[i]))
      throw std::runtime_error("state file corrupt (bead outside the pan)");
  }
  // A pan turning faster than 1e4 rad/s (95 000 rpm; case files allow 200 rpm) or turned by
  // more than 1e9 rad is no state a run writes; within these bounds the spin angle stays finite
  // for any run length (an infinite angle would give Bullet a NaN pose for the pan).
  if (!gravity.allFinite() || !(std::abs(spin) <= 1e9) || !(std::abs(omega) <= 1e4) ||
      !finite(maxDisplacement2))
    throw std::runtime_error("state file corrupt (pan or gravity)");

  particles_ = std::move(p);
  uniformBeadsStale_ = true;
  neighbors_.rowStart = std::move(list.rowStart);
  neighbors_.partner = std::move(list.partner);
  neighbors_.history.setRecords(listHistory);
  neighbors_.touching = std::move(list.touching);
  discBeads_ = std::move(discBeads);
  positionAtBuild_ = std::move(positionAtBuild);
  // The wall state, from the checkpoint's N x wallSlots: the pan's for the listed beads.
  panHistory_.assign(discBeads_.size() * kDiscFeatureCount);
  panTouching_.assign(discBeads_.size() * kDiscFeatureCount, 0);
  for (std::size_t m = 0; m < discBeads_.size(); ++m)
    for (std::size_t f = 0; f < kDiscFeatureCount; ++f) {
      const std::size_t from = static_cast<std::size_t>(discBeads_[m]) * slots + f;
      panHistory_.set(m * kDiscFeatureCount + f, wallHistory[from]);
      panTouching_[m * kDiscFeatureCount + f] = wallTouching[from];
    }
  const std::size_t planes = planes_.size();
  planeHistory_.assign(n * planes);
  planeTouching_.assign(n * planes, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t w = 0; w < planes; ++w) {
      planeHistory_.set(i * planes + w, wallHistory[i * slots + kDiscFeatureCount + w]);
      planeTouching_[i * planes + w] = wallTouching[i * slots + kDiscFeatureCount + w];
    }
  preparedBeads_ = particles_.size();
  blocks_.build(particles_.size(), neighbors_, settings_.forceBlockLevels);
  maxDisplacement2_ = maxDisplacement2;
  settings_.gravity = gravity;
  diag_ = diag;
  forgetBound();
  if (disc_) {
    disc_->setSpinAngle(spin);
    disc_->setAngularSpeed(omega);
    broadphase_->setDiscPose(disc_->bodyRotation(), disc_->spec().origin);
  }
  // Forces of the last step are restored with the rest, so nothing is recomputed (that would
  // advance the contact springs a second time); the list is valid for positionAtBuild_.
  markDiscBeads();
  prepared_ = true;
  halfStepAhead_ = false;
  neighborsStale_ = listValid == 0;
  // The pan's list must hold every bead that may reach the pan before the next build
  // (farDisplacement): a state saved under the half-skin criterion holds fewer, and its list is
  // then built again at the next step.
  if (!neighborsStale_ && disc_) {
    const double panReach = farDisplacement() * (1.0 + 1e-9) + 1e-12;
    for (std::size_t i = 0; i < particles_.size() && !neighborsStale_; ++i)
      if (!particles_.lost[i] && !discBead_[i] &&
          !disc_->clearWithin(positionAtBuild_[i], particles_.radius[i], panReach))
        neighborsStale_ = true;
  }
  buildDisplacementCells();
  panFrameAtBuildKnown_ = false;  // the frame is chosen afresh (it does not change the results)
  frameVotes_ = 0;
  // A world that had stepped holds Bullet's boxes where its beads were: every one of them jumps
  // to the loaded state, so the tiles are made again, their beads inserted at once.
  broadphase_->remakeTiles();
}

TimeStepCheck World::timeStepCheck() const {
  double rMin = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.invMass[i] > 0.0 && (rMin == 0.0 || particles_.radius[i] < rMin))
      rMin = particles_.radius[i];
  if (rMin == 0.0) rMin = particles_.radius.empty() ? 3.175e-3 : particles_.radius[0];
  return checkTimeStep(materials_, rMin, settings_.impactSpeed, settings_.timeStep);
}

void World::prepare() {
  if (!prepared_ && diag_.step == 0) {
    const TimeStepCheck check = timeStepCheck();
    if (!check.ok && !settings_.forceTimeStep)
      throw std::invalid_argument("time step too large: " + check.message +
                                  " (reduce dt or force it)");
  }
  const std::size_t n = particles_.size();
  discBeads_.clear();
  panHistory_.assign(0);
  panTouching_.clear();
  planeHistory_.assign(n * planes_.size());
  planeTouching_.assign(n * planes_.size(), 0);
  preparedBeads_ = n;
  neighborsStale_ = true;
  prepared_ = true;
  updateNeighbors();
  (this->*computeForcesFn_)();
  addCrossShares(0, n);
}

void World::addCrossShares(std::size_t begin, std::size_t end) {
  ParticleStore& p = particles_;
  const bool edem = settings_.rollingModel == rolling::Model::Edem;
  // Only the beads with a cross pair (the partners of the pairs across a block's lower cut).
  const auto [first, last] = blocks_.crossBeadsIn(begin, end);
  for (const int* bead = first; bead != last; ++bead) {
    const std::size_t i = static_cast<std::size_t>(*bead);
    for (int c = blocks_.crossStart[i]; c < blocks_.crossStart[i + 1]; ++c) {
      if (!neighbors_.touching[blocks_.crossPair[static_cast<std::size_t>(c)]]) continue;
      const CrossForce& cf = crossForce_[static_cast<std::size_t>(c)];
      ParticleStore::Load& sums = p.load[i];
      sums.force += cf.force;
      sums.torque += cf.torque;
      if (edem) sums.rollingBudget += cf.budget;
    }
  }
}

void World::reorder() {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const std::vector<int> oldOfNew = spatialOrder(p.position, p.lost);
  std::vector<int> newOfOld(n);
  for (std::size_t k = 0; k < n; ++k)
    newOfOld[static_cast<std::size_t>(oldOfNew[k])] = static_cast<int>(k);
  p.permute(oldOfNew);
  neighbors_.permute(newOfOld);
  broadphase_->permute(newOfOld);
  // The pan's listed beads renamed and listed again by increasing index, their slots with them.
  {
    std::vector<std::pair<int, std::size_t>> renamed;  // (new index, old list position)
    renamed.reserve(discBeads_.size());
    for (std::size_t m = 0; m < discBeads_.size(); ++m)
      renamed.emplace_back(newOfOld[static_cast<std::size_t>(discBeads_[m])], m);
    std::sort(renamed.begin(), renamed.end());
    std::vector<std::size_t> from(renamed.size());
    for (std::size_t m = 0; m < renamed.size(); ++m) {
      discBeads_[m] = renamed[m].first;
      from[m] = renamed[m].second;
    }
    carryPanState(from);
  }
  const std::size_t planes = planes_.size();
  if (planes > 0) {
    ContactHistories planeHistory;
    planeHistory.withRollingTorque = planeHistory_.withRollingTorque;
    planeHistory.assign(planeHistory_.size());
    std::vector<std::uint8_t> planeTouching(planeTouching_.size());
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t w = 0; w < planes; ++w) {
        const std::size_t from = static_cast<std::size_t>(oldOfNew[k]) * planes + w;
        planeHistory.set(k * planes + w, planeHistory_.get(from));
        planeTouching[k * planes + w] = planeTouching_[from];
      }
    std::swap(planeHistory_, planeHistory);
    planeTouching_.swap(planeTouching);
  }
  ++diag_.reorders;
}

void World::carryPanState(const std::vector<std::size_t>& from) {
  ContactHistories panHistory;
  panHistory.withRollingTorque = panHistory_.withRollingTorque;
  panHistory.assign(from.size() * kDiscFeatureCount);
  std::vector<std::uint8_t> panTouching(from.size() * kDiscFeatureCount, 0);
  for (std::size_t m = 0; m < from.size(); ++m) {
    if (from[m] == kFreshPanState) continue;
    for (std::size_t f = 0; f < kDiscFeatureCount; ++f) {
      const std::size_t slot = from[m] * kDiscFeatureCount + f;
      panHistory.set(m * kDiscFeatureCount + f, panHistory_.get(slot));
      panTouching[m * kDiscFeatureCount + f] = panTouching_[slot];
    }
  }
  std::swap(panHistory_, panHistory);
  panTouching_.swap(panTouching);
}

Eigen::Matrix3d World::panFrameAxes() const {
  // A frame turning with the pan about its axis, with the lab's axes at spin angle 0.
  const Eigen::Matrix3d tilt =
      disc_->bodyRotation() *
      Eigen::AngleAxisd(-disc_->spinAngle(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return disc_->bodyRotation() * tilt.transpose();
}

bool World::choosePanFrame() {
  if (!disc_) return false;
  const bool automatic = settings_.broadphaseFrame == BroadphaseFrame::Auto;
  if (!automatic) frame_.pan = settings_.broadphaseFrame == BroadphaseFrame::Pan;
  const ParticleStore& p = particles_;
  const Eigen::Matrix3d axes = panFrameAxes();
  if (panFrameAtBuildKnown_ && positionAtBuild_.size() == p.size()) {
    // A bead riding with the pan from x0 would be at o + turn (x0 - o) now.
    const Eigen::Matrix3d turn = axes * panFrameAtBuild_.transpose();
    const Eigen::Vector3d& o = disc_->spec().origin;
    double lab = 0.0, pan = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.lost[i] || !p.position[i].allFinite()) continue;
      const Eigen::Vector3d& x = p.position[i];
      const Eigen::Vector3d& x0 = positionAtBuild_[i];
      lab += (x - x0).norm();
      pan += ((x - o) - turn * (x0 - o)).norm();
    }
    frame_.labMotion = lab;
    frame_.panMotion = pan;
    const double current = frame_.pan ? pan : lab, other = frame_.pan ? lab : pan;
    frameVotes_ = automatic && other < kFrameSwitchRatio * current ? frameVotes_ + 1 : 0;
    if (frameVotes_ >= kFrameSwitchBuilds) {
      frame_.pan = !frame_.pan;
      frameVotes_ = 0;
      ++frame_.switches;
      if (!frame_.pan) broadphase_->setFrame(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
      // Every box jumps with the frame: the tiles are made again, their beads inserted at once,
      // rather than swept across the whole bed edge by edge.
      broadphase_->remakeTiles();
    }
  }
  panFrameAtBuild_ = axes;
  panFrameAtBuildKnown_ = true;
  return frame_.pan;
}

void World::updateNeighbors() {
  const auto t0 = Clock::now();
  std::size_t active = 0;
  for (auto l : particles_.lost) active += l ? 0 : 1;
  // Small beds keep the last build's arrays for this one (WorldSettings::keepBuildArraysBelow).
  const bool keepArrays = active < settings_.keepBuildArraysBelow;
  neighbors_.keepScratch = keepArrays;
  const bool panFrame = choosePanFrame();  // before the re-sort: it reads positionAtBuild_
  // Re-sort the beads in space every reorderInterval builds (at the first build too), so that
  // the force blocks stay compact and partners stay close in memory as the bed mixes.
  if (settings_.reorderInterval > 0 && diag_.listBuilds % settings_.reorderInterval == 0) reorder();
  const ParticleStore& p = particles_;
  const double halfSkin = 0.5 * settings_.skin;
  if (panFrame) broadphase_->setFrame(panFrameAxes(), disc_->spec().origin);
  // Bullet's box overlaps, kept only where the beads are closer than r_i + r_j + skin (the
  // spheres of radius r + skin/2 overlap): about half of them.
  std::vector<int> oldDiscBeads;  // with the pan's contact state, carried to the new list below
  oldDiscBeads.swap(discBeads_);
  broadphase_->update(p.position, p.radius, p.lost, halfSkin, candidatePairs_, discBeads_,
                      PairTest::Spheres);
  neighbors_.rebuild(p.size(), candidatePairs_);
  // The list holds the pairs now: the tiles' copies and Bullet's per-bead scratch are kept
  // between builds only in small beds.
  candidatePairs_.clear();
  if (!keepArrays) broadphase_->releaseOutput();
  // The pan's beads, flagged, then listed by increasing index. Bullet pairs with the pan every
  // bead inside its box, the whole bed; those that cannot reach the pan's surface before the next
  // build (clear of it by more than any bead may move: farDisplacement) are left out.
  markDiscBeads();
  discBeads_.clear();
  const double panReach = farDisplacement() * (1.0 + 1e-9) + 1e-12;  // with a rounding allowance
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!discBead_[i]) continue;
    if (disc_ && disc_->clearWithin(p.position[i], p.radius[i], panReach)) {
      discBead_[i] = 0;  // its pan state is dropped below, as wallForces would reset it
      continue;
    }
    discBeads_.push_back(static_cast<int>(i));
  }
  {
    // The pan's contact state of the beads on both lists (both by increasing index).
    std::vector<std::size_t> from(discBeads_.size(), kFreshPanState);
    std::size_t a = 0;
    for (std::size_t m = 0; m < discBeads_.size(); ++m) {
      while (a < oldDiscBeads.size() && oldDiscBeads[a] < discBeads_[m]) ++a;
      if (a < oldDiscBeads.size() && oldDiscBeads[a] == discBeads_[m]) from[m] = a;
    }
    carryPanState(from);
  }
  positionAtBuild_ = p.position;
  buildDisplacementCells();
  blocks_.build(p.size(), neighbors_, settings_.forceBlockLevels);
  // The list pairs only beads in play (a bead retired since the last build made this one).
  uniformBeads_ = settings_.uniformBeadPairs && beadsUniform(false);
  uniformBeadsStale_ = false;
  maxDisplacement2_ = 0.0;
  boundAtEvaluation_ = 0.0;  // every displacement is zero: so is the bound
  driftSinceBound_ = driftSincePairs_ = 0.0;
  pairSlack_ = {};  // the pair test evaluates at its first test (past half the skin)
  touchedByHand_ = false;
  nearStale_ = true;  // the pair loop builds it afresh from the new list
  neighborsStale_ = false;
  ++diag_.listBuilds;
  const double beads = static_cast<double>(std::max<std::size_t>(active, 1));
  diag_.candidatePairsPerBead = static_cast<double>(neighbors_.pairCount()) / beads;
  diag_.cachePairsPerBead = static_cast<double>(broadphase_->stats().cachePairs) / beads;
  diag_.broadphaseSeconds += secondsSince(t0);
}

double World::farDisplacement() const {
  const double halfSkin = 0.5 * settings_.skin;
  return settings_.verletCriterion != VerletCriterion::HalfSkin
             ? kFarDisplacementInSkins * settings_.skin
             : halfSkin;
}

void World::buildDisplacementCells() {
  if (settings_.verletCriterion == VerletCriterion::HalfSkin) {
    displacementCells_.clear();
    return;
  }
  // Beads of cells that are not neighbours were more than a side apart: while no bead has moved
  // farDisplacement they stay more than 2 r_max apart (displacement_cells.h).
  const ParticleStore& p = particles_;
  double rMax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.lost[i]) rMax = std::max(rMax, p.radius[i]);
  const double cell = 2.0 * rMax + 2.0 * farDisplacement();
  if (settings_.verletCriterion == VerletCriterion::RelativePairs)
    displacementCells_.build(positionAtBuild_, p.lost, p.radius, cell);
  else
    displacementCells_.build(positionAtBuild_, p.lost, cell);
}

bool World::listExpired() {
  const double halfSkin = 0.5 * settings_.skin;
  if (touchedByHand_ && settings_.verletCriterion == VerletCriterion::RelativePairs) {
    // A bead whose radius was changed by hand since the build: the watched pairs and the cells
    // assumed the build's radii.
    touchedByHand_ = false;
    if (!displacementCells_.radiiAre(particles_.radius)) return true;
  }
  // While no bead has moved half the skin, no pair can have closed in by the skin: no test.
  if (!(maxDisplacement2_ > halfSkin * halfSkin)) return false;
  if (settings_.verletCriterion == VerletCriterion::HalfSkin || displacementCells_.empty())
    return true;
  // A rounding allowance on both limits: the list is rebuilt a hair early, never late.
  const double far = farDisplacement() * (1.0 - 1e-9);
  if (!(maxDisplacement2_ < far * far)) {
    ++boundCounts_.farBuilds;
    return true;
  }
  if (settings_.verletCriterion == VerletCriterion::RelativePairs) return pairTestExpired();
  const double skin = settings_.skin * (1.0 - 1e-9);
  // The bound at its last evaluation plus what the drifts since could have added to it: each
  // component of a cell pair's gap grows by at most twice the farthest any bead moved (the two
  // boxes' sides), so the gap's norm by at most 2 sqrt(3) times it. While that stays below the
  // skin the bound does too, and evaluating it would give the same answer: the list is kept.
  if (settings_.skipBoundEvaluations &&
      (boundAtEvaluation_ + 2.0 * std::sqrt(3.0) * driftSinceBound_) * (1.0 + 1e-9) < skin) {
    ++boundCounts_.skips;
    return false;
  }
  const auto t0 = Clock::now();
  const double bound2 =
      displacementCells_.closingBound2(particles_.position, positionAtBuild_, particles_.lost);
  diag_.broadphaseSeconds += secondsSince(t0);
  ++boundCounts_.evaluations;
  boundAtEvaluation_ = std::sqrt(bound2);
  driftSinceBound_ = 0.0;
  return !(bound2 < skin * skin);
}

bool World::pairTestExpired() {
  if (driftSinceBound_ < pairSlack_.boxes) {
    if (driftSincePairs_ < pairSlack_.pairs) {
      ++boundCounts_.skips;
      return false;
    }
    const auto t0 = Clock::now();
    const DisplacementCells::Slack s =
        displacementCells_.measureWatched(particles_.position, particles_.lost);
    diag_.broadphaseSeconds += secondsSince(t0);
    ++boundCounts_.pairMeasures;
    boundCounts_.pairsMeasured += static_cast<long>(displacementCells_.watchedPairs());
    pairSlack_.pairs = s.pairs;
    driftSincePairs_ = 0.0;
    boundCounts_.touchBuilds += s.expired ? 1 : 0;
    return s.expired;
  }
  const auto t0 = Clock::now();
  pairSlack_ = displacementCells_.evaluatePairs(
      particles_.position, positionAtBuild_, particles_.lost, settings_.skin,
      settings_.pairWatchInSkins * settings_.skin, farDisplacement());
  diag_.broadphaseSeconds += secondsSince(t0);
  ++boundCounts_.evaluations;
  boundCounts_.pairsExamined = static_cast<long>(displacementCells_.pairsExamined());
  boundCounts_.pairsMeasured += static_cast<long>(displacementCells_.watchedPairs());
  driftSinceBound_ = driftSincePairs_ = 0.0;
  boundCounts_.touchBuilds += pairSlack_.expired ? 1 : 0;
  return pairSlack_.expired;
}

void World::step() { advanceSteps(1); }

void World::advanceSteps(long count, const std::function<bool()>& afterStep) {
  for (long s = 0; s < count; ++s) {
    stepOnce(s + 1 < count);
    if (afterStep && !afterStep()) return;
  }
}

void World::stepOnce(bool fuseNext) {
  if (!prepared_ || preparedBeads_ != particles_.size() ||
      planeTouching_.size() != particles_.size() * planes_.size()) {
    if (halfStepAhead_)
      throw std::logic_error("beads added or changed between fused steps (World::advanceSteps)");
    prepare();
  }
  const double dt = settings_.timeStep;

  auto t0 = Clock::now();
  if (!halfStepAhead_) integrateFirstHalf();  // else the last step made it (fused)
  halfStepAhead_ = false;
  diag_.integrationSeconds += secondsSince(t0);

  if (disc_) {
    disc_->advance(dt);
    broadphase_->setDiscPose(disc_->bodyRotation(), disc_->spec().origin);
  }
  if (neighborsStale_ || listExpired()) updateNeighbors();

  // The forces, each bead's second half-step as soon as its force is complete (finishBeads),
  // and with fuseNext the next step's first half-step of the bead too; then the step's sums over
  // the beads.
  t0 = Clock::now();
  prepareSecondHalf();
  finishInForces_ = true;
  fuseFirstHalf_ = fuseNext;
  (this->*computeForcesFn_)();
  finishInForces_ = fuseFirstHalf_ = false;
  diag_.forceSeconds += secondsSince(t0);

  t0 = Clock::now();
  sumStepEnergies();
  if (fuseNext) {
    endFirstHalf();
    halfStepAhead_ = true;
  }
  diag_.integrationSeconds += secondsSince(t0);
  ++diag_.step;
  diag_.time += dt;
}

void World::advance(double duration) { advanceSteps(std::lround(duration / settings_.timeStep)); }

namespace {
constexpr std::size_t kRowGrain = 1024;  ///< Verlet-list rows per chunk of the pair loop
/// How far ahead the pair loop prefetches a partner's lines: in pass 1 (which candidates touch,
/// about 5 ns a candidate) by candidates, in pass 2 (the gather, about 10 ns a contact) by
/// touching pairs. Far enough for a miss to main memory to arrive in time. At 100 000 beads on
/// one thread, against 8 and 8: 32 and 8 made a step 3 % faster and 64 and 24 6-9 % while the
/// host's memory was slow; 32 and 16 2-3 % once it was fast, when 64 and 24 gave the same as 32
/// and 16. FD 2 and 5 % (whose state stays in the caches) run as fast with 32 and 16, on one
/// thread or two; 64 and 24 cost them about 1 %
/// (bench/results/performance-prefetch-distance-2026-12-23.md).
constexpr int kPassOneAhead = 32;
constexpr int kPassTwoAhead = 16;
}  // namespace

// The contact loops run over the force blocks (force_blocks.h), block b on thread b mod
// threads. The integration halves run over equal shares of the beads (forEachBeadRange): the
// blocks are cut for equal contact work, and so hold unequal bead counts. Sums over beads
// (energies) are made per chunk of kBeadChunk beads, then over the chunks in order: the same sums,
// bit for bit, whatever the number of threads.
template <class Body>
void World::forEachBlock(Body&& body) {
  const int blocks = blocks_.count();
  const int threads = pool_->size();
  if (threads == 1 || blocks <= 1) {
    for (int b = 0; b < blocks; ++b) body(b, 0);
    return;
  }
  // Threads without a block (more threads than blocks) are left out of the job.
  pool_->run(
      [&](int thread) {
        for (int b = thread; b < blocks; b += threads) body(b, thread);
      },
      std::min(threads, blocks));
}

template <class Body>
void World::forEachBeadRange(Body&& body) {
  const std::size_t n = particles_.size();
  const std::size_t threads = static_cast<std::size_t>(pool_->size());
  const std::size_t chunks = beadChunks();
  // With a block per thread, each thread takes about its block's beads (the block's start
  // rounded to whole chunks), whose state its core wrote in the pair loop: an equal split would
  // hand the beads between the two cuts to the other core, a few hundred lines a step.
  const bool byBlock = static_cast<std::size_t>(blocks_.count()) == threads &&
                       !blocks_.blockStart.empty() &&
                       static_cast<std::size_t>(blocks_.blockStart.back()) == n;
  auto range = [&](std::size_t t) {  // t < threads
    if (byBlock) {
      const std::size_t start = static_cast<std::size_t>(blocks_.blockStart[t]);
      return std::min(n, (start + kBeadChunk / 2) / kBeadChunk * kBeadChunk);
    }
    return std::min(n, (t * chunks / threads) * kBeadChunk);
  };
  if (threads == 1 || chunks <= 1) {
    body(std::size_t{0}, n, 0);
    return;
  }
  // With fewer chunks than threads only the first `participants` threads run, and the last of
  // them takes the beads up to the end (the ranges of the threads left out could hold some).
  const std::size_t participants = std::min(threads, chunks);
  pool_->run(
      [&](int thread) {
        const std::size_t t = static_cast<std::size_t>(thread);
        body(range(t), t + 1 == participants ? n : range(t + 1), thread);
      },
      static_cast<int>(participants));
}

verlet::BeadArrays World::beadArrays() {
  // Eigen::Vector3d is three packed doubles, so each vector's storage is an (N x 3) array.
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  ParticleStore& p = particles_;
  auto flat = [](auto& v) { return reinterpret_cast<double*>(v.data()); };
  return {flat(p.position),        flat(p.velocity),
          flat(p.angularVelocity), reinterpret_cast<const double*>(p.load.data()),
          p.invMass.data(),        p.invInertia.data(),
          flat(positionAtBuild_),  p.mass.data(),
          p.inertia.data()};
}

namespace {
/// max(m, a[0], ..., a[n-1]), NaNs passed over, in eight running maxima the compiler keeps in
/// vector registers (a single running maximum is a chain of dependent scalar compares).
double largest(const double* a, std::size_t n, double m) {
  double lane[8] = {m, m, m, m, m, m, m, m};
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8)
    for (int l = 0; l < 8; ++l) lane[l] = lane[l] < a[k + l] ? a[k + l] : lane[l];
  for (; k < n; ++k) m = m < a[k] ? a[k] : m;
  for (double v : lane) m = m < v ? v : m;
  return m;
}
}  // namespace

void World::firstHalfRange(std::size_t begin, std::size_t end, double& maxD2, double& maxV2) {
  const verlet::BeadArrays arrays = beadArrays();
  const bool edem = settings_.rollingModel == rolling::Model::Edem;
  // In pieces, with the squared displacements and speeds on the stack (no array of N kept).
  constexpr std::size_t kPiece = 512;
  double displacement2[kPiece], speed2[kPiece];
  for (std::size_t from = begin; from < end; from += kPiece) {
    const std::size_t to = std::min(end, from + kPiece);
    verlet::firstHalf(arrays, from, to, settings_.timeStep, edem, displacement2, speed2);
    // (A NaN is passed over, as std::max would: a bead whose state is not finite is retired at
    // the end of its step, and the list built again.)
    maxD2 = largest(displacement2, to - from, maxD2);
    maxV2 = largest(speed2, to - from, maxV2);
  }
}

void World::integrateFirstHalf() {
  const std::size_t threads = static_cast<std::size_t>(pool_->size());
  threadMax_.assign(threads, maxDisplacement2_);
  threadMaxSpeed2_.assign(threads, 0.0);
  forEachBeadRange([&](std::size_t begin, std::size_t end, int thread) {
    const std::size_t t = static_cast<std::size_t>(thread);
    firstHalfRange(begin, end, threadMax_[t], threadMaxSpeed2_[t]);
  });
  endFirstHalf();
}

void World::endFirstHalf() {
  maxDisplacement2_ = *std::max_element(threadMax_.begin(), threadMax_.end());
  double maxV2 = 0.0;
  for (double v2 : threadMaxSpeed2_) maxV2 = std::max(maxV2, v2);
  // No bead moved farther than dt |v|max in this drift; a rounding allowance on top (x + dt v is
  // rounded to the position's last bit, 2.2e-16 relative).
  const double drift = settings_.timeStep * std::sqrt(maxV2) * (1.0 + 1e-12) + 1e-15;
  driftSinceBound_ += drift;
  driftSincePairs_ += drift;
  driftSinceNear_ += drift;
}

void World::prepareSecondHalf() {
  const std::size_t n = particles_.size();
  SecondHalfInputs& in = secondHalf_;
  in.arrays = beadArrays();
  in.hasPan = disc_.has_value();
  if (disc_) {
    const DiscSpec& spec = disc_->spec();
    for (int c = 0; c < 3; ++c) {
      in.pan.origin[c] = spec.origin[c];
      in.pan.e1[c] = disc_->across()[c];
      in.pan.e2[c] = disc_->upSlope()[c];
      in.pan.e3[c] = disc_->axis()[c];
    }
    in.pan.heightLimit = spec.depth + 2.0 * spec.radius;
    const double outer = spec.radius + 2.0 * spec.lipRadius;
    in.pan.outerRadius2 = outer * outer;
  }
  for (int c = 0; c < 3; ++c) in.gravity[c] = settings_.gravity[c];
  threadMax_.assign(static_cast<std::size_t>(pool_->size()), maxDisplacement2_);
  threadMaxSpeed2_.assign(static_cast<std::size_t>(pool_->size()), 0.0);
  beadStatus_.resize(n);
  beadKinetic_.resize(n);
  beadGravityDot_.resize(n);
  beadSpecific_.resize(n);
}

void World::finishBeads(std::size_t begin, std::size_t end, int thread) {
  if (begin >= end) return;
  addCrossShares(begin, end);
  const SecondHalfInputs& in = secondHalf_;
  const verlet::BeadEnergies energies{beadKinetic_.data() + begin, beadGravityDot_.data() + begin,
                                      beadSpecific_.data() + begin};
  verlet::secondHalf(in.arrays, particles_.lost.data(), in.hasPan ? &in.pan : nullptr, begin, end,
                     settings_.timeStep, settings_.rollingModel == rolling::Model::Edem,
                     beadStatus_.data(), in.gravity, energies);
  if (!fuseFirstHalf_) return;
  // The next step's first half-step, but for the beads to be retired (sumStepEnergies): those
  // keep this step's state. (A retired bead is fixed, so the first half would leave it as it
  // is; and the list is rebuilt at the next step whatever their displacement.)
  double& maxD2 = threadMax_[static_cast<std::size_t>(thread)];
  double& maxV2 = threadMaxSpeed2_[static_cast<std::size_t>(thread)];
  std::size_t run = begin;
  for (std::size_t i = begin; i < end; ++i) {
    if (beadStatus_[i] == 0) continue;
    firstHalfRange(run, i, maxD2, maxV2);
    run = i + 1;
  }
  firstHalfRange(run, end, maxD2, maxV2);
}

void World::sumStepEnergies() {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const std::size_t chunks = beadChunks();
  chunkSums_.assign(chunks, ChunkSums{});
  // Per chunk of kBeadChunk beads, in bead order: the same sums whatever the number of threads.
  forEachBeadRange([&](std::size_t begin, std::size_t end, int) {
    for (std::size_t chunkBegin = begin; chunkBegin < end; chunkBegin += kBeadChunk) {
      ChunkSums sums;
      for (std::size_t i = chunkBegin; i < std::min(end, chunkBegin + kBeadChunk); ++i) {
        if (p.lost[i]) continue;
        if (beadStatus_[i] != 0) {
          ++sums.flagged;
          continue;
        }
        sums.kinetic += beadKinetic_[i];
        sums.potential -= beadGravityDot_[i];
        sums.mass += p.mass[i];
        if (beadSpecific_[i] > sums.maxSpecific)
          sums.maxSpecific = beadSpecific_[i], sums.maxBead = static_cast<long>(i);
      }
      chunkSums_[chunkBegin / kBeadChunk] = sums;
    }
  });
  ChunkSums total;
  for (std::size_t c = 0; c < chunks; ++c) {
    const ChunkSums& sums = chunkSums_[c];
    total.kinetic += sums.kinetic;
    total.potential += sums.potential;
    total.mass += sums.mass;
    if (sums.maxSpecific > total.maxSpecific)
      total.maxSpecific = sums.maxSpecific, total.maxBead = sums.maxBead;
    if (sums.flagged == 0) continue;
    const std::size_t end = std::min(n, (c + 1) * kBeadChunk);
    for (std::size_t i = c * kBeadChunk; i < end; ++i) {
      if (beadStatus_[i] == 0) continue;
      // Retire the bead: it stops moving and takes part in nothing from now on.
      if (beadStatus_[i] == 1)
        ++diag_.nonFinite;
      else
        ++diag_.beadsLost;
      p.lost[i] = 1;
      p.fix(i);
      const std::size_t m = discSlotOf(i);
      for (std::size_t f = 0; m < discBeads_.size() && f < kDiscFeatureCount; ++f) {
        panHistory_.reset(m * kDiscFeatureCount + f);
        panTouching_[m * kDiscFeatureCount + f] = 0;
      }
      for (std::size_t w = 0; w < planes_.size(); ++w) {
        planeHistory_.reset(i * planes_.size() + w);
        planeTouching_[i * planes_.size() + w] = 0;
      }
      neighborsStale_ = true;
    }
  }
  diag_.kineticEnergy = total.kinetic;
  diag_.potentialEnergy = total.potential;
  diag_.activeMass = total.mass;
  diag_.maxSpecificKinetic = total.maxSpecific;
  diag_.maxSpecificKineticBead = total.maxBead;
}

void World::ForceTally::merge(const ForceTally& t) {
  contactsPP += t.contactsPP;
  contactsPW += t.contactsPW;
  if (t.maxForcePPPair >= 0 && (t.maxForcePP2 > maxForcePP2 ||
                                (t.maxForcePP2 == maxForcePP2 &&
                                 (maxForcePPPair < 0 || t.maxForcePPPair < maxForcePPPair)))) {
    maxForcePP2 = t.maxForcePP2;
    maxForcePPPair = t.maxForcePPPair;
    maxForcePPPoint = t.maxForcePPPoint;
  }
  maxForcePW = std::max(maxForcePW, t.maxForcePW);
  maxOverlapRatio = std::max(maxOverlapRatio, t.maxOverlapRatio);
  elasticEnergy += t.elasticEnergy;
  scanned += t.scanned;
}

template <rolling::Model kRolling>
void World::wallContact(std::size_t i, const WallContact& c, const PairParams& params,
                        const Eigen::Vector3d& wallVelocity, const Eigen::Vector3d& wallOmega,
                        ContactHistory& history, ForceTally& tally) {
  ParticleStore& p = particles_;
  const double r = p.radius[i];
  const double arm = r - 0.5 * c.overlap;
  const ContactGeometry g{c.normal, c.overlap, c.effectiveRadius, p.mass[i], arm, 0.0};
  const Eigen::Vector3d relativeVelocity =
      p.velocity[i] + p.angularVelocity[i].cross(-arm * c.normal) - wallVelocity;
  const ContactKinematics k{relativeVelocity, p.angularVelocity[i], wallOmega, p.invInertia[i]};
  const ContactOutput out = evaluateContact<kRolling>(params, g, k, settings_.timeStep, history);
  ParticleStore::Load& sums = p.load[i];
  sums.force += out.force;
  sums.torque += out.torqueI;
  sums.rollingBudget += out.edemBudgetI;
  ++tally.contactsPW;
  tally.maxOverlapRatio = std::max(tally.maxOverlapRatio, 0.5 * c.overlap / r);
  tally.maxForcePW = std::max(tally.maxForcePW, out.force.norm());
  if (settings_.trackElasticEnergy) {
    const hertz::NormalResult hn =
        hertz::normal(params.effectiveYoungs, c.effectiveRadius, c.overlap);
    const double st = mindlin::stiffness(params.effectiveShear, c.effectiveRadius, c.overlap);
    tally.elasticEnergy += 0.4 * hn.force * c.overlap + 0.5 * st * history.shear.squaredNorm();
  }
}

// The pan's and the plane walls' contacts of beads [beadBegin, beadEnd), added to their forces:
// a bead's pan features in the order DiscGeometry gives them, then the planes in wall order.
template <rolling::Model kRolling>
void World::wallForces(std::size_t beadBegin, std::size_t beadEnd, PairBatch& b,
                       ForceTally& tally) {
  ParticleStore& p = particles_;
  const double dt = settings_.timeStep;
  const std::size_t planes = planes_.size();
  const Eigen::Vector3d omega = disc_ ? disc_->angularVelocity() : Eigen::Vector3d::Zero();
  std::size_t wallBead[PairBatch::kLanes], wallSlot[PairBatch::kLanes];
  b.count = 0;
  auto flushWalls = [&] {
    if (b.count == 0) return;
    evaluateWallBatch(pw_, dt, kRolling, b);
    for (int l = 0; l < b.count; ++l) {
      const std::size_t i = wallBead[l], slot = wallSlot[l];
      Eigen::Vector3d& shear = panHistory_.shear[slot];
      shear = Eigen::Vector3d(b.sx[l], b.sy[l], b.sz[l]);
      if constexpr (kRolling == rolling::Model::Epsd2)
        panHistory_.rollingTorque[slot] = Eigen::Vector3d(b.qx[l], b.qy[l], b.qz[l]);
      panTouching_[slot] = 1;
      ParticleStore::Load& sums = p.load[i];
      sums.force += Eigen::Vector3d(b.fx[l], b.fy[l], b.fz[l]);
      sums.torque += Eigen::Vector3d(b.tix[l], b.tiy[l], b.tiz[l]);
      if constexpr (kRolling == rolling::Model::Edem) sums.rollingBudget += b.budgetI[l];
      ++tally.contactsPW;
      const double overlap = b.overlap[l];
      tally.maxOverlapRatio = std::max(tally.maxOverlapRatio, 0.5 * overlap / p.radius[i]);
      tally.maxForcePW = std::max(tally.maxForcePW, std::sqrt(b.force2[l]));
      if (settings_.trackElasticEnergy) {
        const double radius = b.effectiveRadius[l];
        const hertz::NormalResult hn = hertz::normal(pw_.effectiveYoungs, radius, overlap);
        const double st = mindlin::stiffness(pw_.effectiveShear, radius, overlap);
        tally.elasticEnergy += 0.4 * hn.force * overlap + 0.5 * st * shear.squaredNorm();
      }
    }
    b.count = 0;
  };
  // The pan's listed beads from beadBegin on (discBeads_ runs by increasing index).
  std::size_t listed = static_cast<std::size_t>(
      std::lower_bound(discBeads_.begin(), discBeads_.end(), static_cast<int>(beadBegin)) -
      discBeads_.begin());
  for (std::size_t i = beadBegin; i < beadEnd; ++i) {
    // The pan, for the beads Bullet pairs with the pan body: its contacts go into a batch for
    // the vectorised law (as wallContact computes them; applied in the same order).
    if (discBead_[i] && !p.lost[i]) {
      while (static_cast<std::size_t>(discBeads_[listed]) < i) ++listed;  // discBeads_ holds i
      const std::size_t base = listed * kDiscFeatureCount;
      std::array<WallContact, kDiscFeatureCount> found;
      const int count = disc_->contacts(p.position[i], p.radius[i], found);
      bool inContact[kDiscFeatureCount] = {false, false, false};
      for (int c = 0; c < count; ++c) {
        const WallContact& wc = found[c];
        const std::size_t slot = base + static_cast<std::size_t>(wc.feature);
        inContact[wc.feature] = true;
        const double arm = p.radius[i] - 0.5 * wc.overlap;
        const Eigen::Vector3d relativeVelocity = p.velocity[i] +
                                                 p.angularVelocity[i].cross(-arm * wc.normal) -
                                                 disc_->wallVelocity(wc.point);
        const int l = b.count++;
        wallBead[l] = i;
        wallSlot[l] = slot;
        b.nx[l] = wc.normal.x();
        b.ny[l] = wc.normal.y();
        b.nz[l] = wc.normal.z();
        b.overlap[l] = wc.overlap;
        b.armI[l] = arm;
        b.effectiveRadius[l] = wc.effectiveRadius;
        b.effectiveMass[l] = p.mass[i];
        b.vrx[l] = relativeVelocity.x();
        b.vry[l] = relativeVelocity.y();
        b.vrz[l] = relativeVelocity.z();
        b.wix[l] = p.angularVelocity[i].x();
        b.wiy[l] = p.angularVelocity[i].y();
        b.wiz[l] = p.angularVelocity[i].z();
        b.wjx[l] = omega.x();
        b.wjy[l] = omega.y();
        b.wjz[l] = omega.z();
        b.invInertiaSum[l] = p.invInertia[i];
        const Eigen::Vector3d& shear = panHistory_.shear[slot];
        b.sx[l] = shear.x();
        b.sy[l] = shear.y();
        b.sz[l] = shear.z();
        if constexpr (kRolling == rolling::Model::Epsd2) {
          const Eigen::Vector3d& q = panHistory_.rollingTorque[slot];
          b.qx[l] = q.x();
          b.qy[l] = q.y();
          b.qz[l] = q.z();
        }
        if (b.count == PairBatch::kLanes) flushWalls();
      }
      for (int f = 0; f < kDiscFeatureCount; ++f) {
        const std::size_t slot = base + static_cast<std::size_t>(f);
        if (!inContact[f] && panTouching_[slot]) {
          panHistory_.reset(slot);
          panTouching_[slot] = 0;
        }
      }
    }

    // Plane walls, in wall order (after the bead's pan contacts).
    if (!planes_.empty() && !p.lost[i] && p.invMass[i] != 0.0) {
      flushWalls();
      for (std::size_t w = 0; w < planes_.size(); ++w) {
        const PlaneWall& plane = planes_[w];
        const PairParams& params = plane.particleMaterial ? pp_ : pw_;
        const std::size_t slot = i * planes + w;
        const double dist = (p.position[i] - plane.point).dot(plane.normal);
        const double overlap = p.radius[i] - dist;
        if (overlap <= 0.0) {
          if (planeTouching_[slot]) {
            planeHistory_.reset(slot);
            planeTouching_[slot] = 0;
          }
          continue;
        }
        const WallContact c{static_cast<int>(w), plane.normal, overlap, p.radius[i],
                            p.position[i] - (p.radius[i] - 0.5 * overlap) * plane.normal};
        ContactHistory history = planeHistory_.get(slot);
        wallContact<kRolling>(i, c, params, plane.velocity, Eigen::Vector3d::Zero(), history,
                              tally);
        planeHistory_.set(slot, history);
        planeTouching_[slot] = 1;
      }
    }
  }
  flushWalls();
}

template <rolling::Model kRolling>
void World::computeForces() {
  ParticleStore& p = particles_;
  const double dt = settings_.timeStep;
  const Eigen::Vector3d g = settings_.gravity;
  crossForce_.resize(blocks_.crossCount());
  tallies_.assign(static_cast<std::size_t>(pool_->size()), ForceTally{});
  while (scratch_.size() < tallies_.size()) scratch_.push_back(std::make_unique<ThreadScratch>());

  // Each bead's force and torque are summed in one fixed order, whatever the number of threads
  // (force_blocks.h): gravity, the pan's features, the plane walls, its in-block pairs in list
  // order, its cross pairs by increasing i.

  // 1. Block by block: each bead's walls (wallForces), then the particle-particle contacts over
  // the Verlet list, each pair once. Touching pairs are gathered into batches and evaluated by the
  // vectorised law (pair_batch.h); the results are then applied in pair order.
  // With finishInForces_, each bead's second half-step too, once its force is complete. Blocks
  // are run one after the other on one thread (forEachBlock), side by side on more.
  const bool finish = finishInForces_;
  const bool inOrder = pool_->size() == 1 || blocks_.count() <= 1;
  for (auto& s : scratch_) s->deferred.clear();
  if (uniformBeadsStale_) {  // the beads were open to change since the last build: all of them
    uniformBeads_ = settings_.uniformBeadPairs && beadsUniform(true);
    uniformBeadsStale_ = false;
  }
  const bool uniform = uniformBeads_;
  // The near list (WorldSettings::nearSkinInSkins): built at this step's first pass when it is
  // new or when two beads may have closed in by its skin since its build (a rounding allowance:
  // built a hair early, never late).
  const double nearSkin = settings_.nearSkinInSkins * settings_.skin;
  const bool nearBuild =
      nearSkin > 0.0 && (nearStale_ || !(2.0 * driftSinceNear_ < nearSkin * (1.0 - 1e-6)));
  if (nearBuild) {
    // Grown to the list's length and a sixteenth, not doubled (the list changes length a little
    // at each build; its contents are written afresh).
    const std::size_t pairs = neighbors_.partner.size();
    if (nearOffset_.capacity() < pairs) {
      std::vector<std::uint16_t>().swap(nearOffset_);
      nearOffset_.reserve(pairs + pairs / 16);
    }
    nearOffset_.resize(pairs);
    nearRowEnd_.resize(p.size());
    nearStale_ = false;
    driftSinceNear_ = 0.0;
    ++boundCounts_.nearBuilds;
  }
  forEachBlock([&](int block, int thread) {
    ForceTally tally;
    PairBatch& b = scratch_[static_cast<std::size_t>(thread)]->batch;
    std::vector<int>& deferred = scratch_[static_cast<std::size_t>(thread)]->deferred;
    int pairOf[PairBatch::kLanes];
    std::size_t beadI[PairBatch::kLanes], beadJ[PairBatch::kLanes];
    b.count = 0;
    const std::size_t blockEnd = static_cast<std::size_t>(blocks_.blockStart[block + 1]);
    auto flush = [&] {
      evaluatePairBatch(pp_, dt, kRolling, b);
      for (int l = 0; l < b.count; ++l) {
        const int k = pairOf[l];
        const std::size_t i = beadI[l], j = beadJ[l];
        Eigen::Vector3d& shear = neighbors_.history.shear[static_cast<std::size_t>(k)];
        shear = Eigen::Vector3d(b.sx[l], b.sy[l], b.sz[l]);
        if constexpr (kRolling == rolling::Model::Epsd2)
          neighbors_.history.rollingTorque[static_cast<std::size_t>(k)] =
              Eigen::Vector3d(b.qx[l], b.qy[l], b.qz[l]);
        neighbors_.touching[static_cast<std::size_t>(k)] = 1;
        const Eigen::Vector3d force(b.fx[l], b.fy[l], b.fz[l]);
        const Eigen::Vector3d torqueI(b.tix[l], b.tiy[l], b.tiz[l]);
        const Eigen::Vector3d torqueJ(b.tjx[l], b.tjy[l], b.tjz[l]);
        ParticleStore::Load& sumsI = p.load[i];
        sumsI.force += force;
        sumsI.torque += torqueI;
        if constexpr (kRolling == rolling::Model::Edem) sumsI.rollingBudget += b.budgetI[l];
        if (j < blockEnd) {
          ParticleStore::Load& sumsJ = p.load[j];
          sumsJ.force -= force;
          sumsJ.torque += torqueJ;
          if constexpr (kRolling == rolling::Model::Edem) sumsJ.rollingBudget += b.budgetJ[l];
        } else {  // a cross pair (j is in a block above): its share goes to j's slot
          const int slot = blocks_.slotOf(k, static_cast<int>(j));
          CrossForce& cf = crossForce_[static_cast<std::size_t>(slot)];
          cf.force = -force;
          cf.torque = torqueJ;
          cf.budget = b.budgetJ[l];
        }
      }
      // The diagnostics, in a loop of their own over locals (kept in registers, and no longer
      // waiting on the stores above): the largest force, ties to the lowest pair, and the largest
      // overlap against the smaller bead's diameter.
      tally.contactsPP += b.count;
      double maxForce2 = tally.maxForcePP2, maxRatio = tally.maxOverlapRatio;
      int maxLane = -1;
      long maxPair = tally.maxForcePPPair;
      for (int l = 0; l < b.count; ++l) {
        const double fmag2 = b.force2[l];
        if (fmag2 > maxForce2 || (fmag2 == maxForce2 && pairOf[l] < maxPair)) {
          maxForce2 = fmag2;
          maxPair = pairOf[l];
          maxLane = l;
        }
        maxRatio = std::max(maxRatio, b.overlap[l] / (2.0 * std::min(b.radiusI[l], b.radiusJ[l])));
      }
      tally.maxOverlapRatio = maxRatio;
      if (maxLane >= 0) {
        const int l = maxLane;
        tally.maxForcePP2 = maxForce2;
        tally.maxForcePPPair = maxPair;
        tally.maxForcePPPoint =
            p.position[beadI[l]] - b.armI[l] * Eigen::Vector3d(b.nx[l], b.ny[l], b.nz[l]);
      }
      if (settings_.trackElasticEnergy) {
        for (int l = 0; l < b.count; ++l) {
          const double radius = b.effectiveRadius[l], overlap = b.overlap[l];
          const hertz::NormalResult hn = hertz::normal(pp_.effectiveYoungs, radius, overlap);
          const double st = mindlin::stiffness(pp_.effectiveShear, radius, overlap);
          const double s2 = b.sx[l] * b.sx[l] + b.sy[l] * b.sy[l] + b.sz[l] * b.sz[l];
          tally.elasticEnergy += 0.4 * hn.force * overlap + 0.5 * st * s2;
        }
      }
      b.count = 0;
    };
    std::vector<int>& touchPair = scratch_[static_cast<std::size_t>(thread)]->touchPair;
    std::vector<int>& touchRow = scratch_[static_cast<std::size_t>(thread)]->touchRow;
    const std::size_t first = static_cast<std::size_t>(blocks_.blockStart[block]);
    const std::size_t last = blockEnd;
    for (std::size_t i = first; i < last; ++i) {
      ParticleStore::Load& sums = p.load[i];
      sums.force = p.mass[i] * g;
      sums.torque.setZero();
      sums.rollingBudget = 0.0;
    }
    // The block's wall contacts first, then its pairs.
    wallForces<kRolling>(first, last, b, tally);
    {
      // The chunk's two passes over its rows' candidates, with the partner's radius, 1/m and 1/I
      // its own (kUniform false) or the row's bead's (all beads alike: World::uniformBeads_).
      auto passes = [&](std::size_t rowBegin, std::size_t rowEnd, auto uniformTag) {
        constexpr bool kUniform = decltype(uniformTag)::value;
        // Pass 1: which candidates touch. No branch on the answer (it is close to a coin toss,
        // so a branch would mispredict half the time): every candidate is written to the list
        // and the list only advances past the touching ones. The partner kPassOneAhead pairs
        // ahead is prefetched, since partners are scattered through the bead arrays.
        const int pairBegin = neighbors_.rowStart[rowBegin];
        const int pairEnd = neighbors_.rowStart[rowEnd];
        touchPair.resize(static_cast<std::size_t>(pairEnd - pairBegin) + 1);
        touchRow.resize(touchPair.size());
        // Raw pointers, so that the loop keeps them in registers (the stores to the touch lists
        // could otherwise alias the list's own ints).
        const double* __restrict x = reinterpret_cast<const double*>(p.position.data());
        const double* __restrict radius = p.radius.data();
        const int* __restrict partner = neighbors_.partner.data();
        std::uint8_t* touchingFlag = neighbors_.touching.data();  // flush writes it too
        int* __restrict outPair = touchPair.data();
        int* __restrict outRow = touchRow.data();
        std::size_t touching = 0;
        // One candidate k of row i (bead i at xi, yi, zi, radius ri): to the touch list, and
        // whether it is apart and its partner's squared distance and radii sum.
        auto candidate = [&](std::size_t i, int k, double xi, double yi, double zi, double ri,
                             double& d2, double& sumRadii) {
          const std::size_t j = static_cast<std::size_t>(partner[k]);
          sumRadii = ri + (kUniform ? ri : radius[j]);
          const double ddx = xi - x[3 * j], ddy = yi - x[3 * j + 1], ddz = zi - x[3 * j + 2];
          // The same sum as Eigen's squaredNorm: (x^2 + y^2) + z^2. (A NaN distance passes as
          // touching here; pass 2 drops it. Written as !(d2 < cut2) this loop ran 35 % slower.)
          d2 = ddx * ddx + ddy * ddy + ddz * ddz;
          const bool apart = d2 >= sumRadii * sumRadii;
          outPair[touching] = k;
          outRow[touching] = static_cast<int>(i);
          touching += apart ? 0 : 1;
          // Branch only on a contact that ended (rare), not on `apart` (a coin toss): the
          // flag is read whatever the answer, and the two are combined without a branch.
          if ((static_cast<unsigned>(apart) & touchingFlag[k]) != 0) {  // a contact ended
            neighbors_.history.reset(static_cast<std::size_t>(k));
            touchingFlag[k] = 0;
          }
        };
        // The near list is kept for chunks whose pair offsets fit its 16 bits.
        const bool chunkNear = nearSkin > 0.0 && pairEnd - pairBegin <= 65535;
        if (chunkNear && !nearBuild) {
          // Only the near candidates: the others were farther than r_i + r_j + the near skin
          // apart at the near list's build, and no two beads have closed in by it since.
          const std::uint16_t* __restrict nearOff = nearOffset_.data();
          const std::uint32_t* __restrict nearEnd = nearRowEnd_.data();
          const std::size_t base = static_cast<std::size_t>(pairBegin);
          const std::size_t chunkEnd = nearEnd[rowEnd - 1];
          std::size_t c = base;
          for (std::size_t i = rowBegin; i < rowEnd; ++i) {
            const std::size_t rowStop = nearEnd[i];
            const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
            const double ri = radius[i];
            for (; c < rowStop; ++c) {
              if (c + kPassOneAhead < chunkEnd) {
                const std::size_t ahead =
                    static_cast<std::size_t>(partner[base + nearOff[c + kPassOneAhead]]);
                __builtin_prefetch(x + 3 * ahead);
                if constexpr (!kUniform) __builtin_prefetch(radius + ahead);
              }
              double d2, sumRadii;
              candidate(i, static_cast<int>(base + nearOff[c]), xi, yi, zi, ri, d2, sumRadii);
            }
          }
          tally.scanned += static_cast<long>(chunkEnd - base);
        } else {
          // Every candidate; at the near list's build, the near ones listed too.
          std::uint16_t* __restrict nearOff = chunkNear ? nearOffset_.data() : nullptr;
          std::uint32_t* __restrict nearEnd = chunkNear ? nearRowEnd_.data() : nullptr;
          std::size_t nearCount = static_cast<std::size_t>(pairBegin);
          for (std::size_t i = rowBegin; i < rowEnd; ++i) {
            const int rowStop = neighbors_.rowStart[i + 1];
            const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
            const double ri = radius[i];
            for (int k = neighbors_.rowStart[i]; k < rowStop; ++k) {
              if (k + kPassOneAhead < pairEnd) {
                const std::size_t ahead = static_cast<std::size_t>(partner[k + kPassOneAhead]);
                __builtin_prefetch(x + 3 * ahead);
                if constexpr (!kUniform) __builtin_prefetch(radius + ahead);
              }
              double d2, sumRadii;
              candidate(i, k, xi, yi, zi, ri, d2, sumRadii);
              if (nearOff) {  // near unless surely apart by the near skin (a NaN is near)
                const double cut = sumRadii + nearSkin;
                nearOff[nearCount] = static_cast<std::uint16_t>(k - pairBegin);
                nearCount += d2 >= cut * cut ? 0 : 1;
              }
            }
            if (nearEnd) nearEnd[i] = static_cast<std::uint32_t>(nearCount);
          }
          tally.scanned += pairEnd - pairBegin;
        }
        // Pass 2: the touching pairs (two fixed beads never interact) into batches. The partner's
        // state and the pair's spring kPassTwoAhead pairs ahead are prefetched: in a large bed
        // they are not in cache (at 100 000 beads these loads were a third of the gather's time).
        // Raw pointers again (the batch's stores would otherwise make the loop reload each
        // vector's data pointer): x, v, w are (N x 3) arrays, the spring (P x 3). The spring,
        // force and torque are written by flush, so their pointers are not __restrict.
        const double* __restrict invMass = p.invMass.data();
        const double* __restrict invInertia = p.invInertia.data();
        const double* __restrict v = reinterpret_cast<const double*>(p.velocity.data());
        const double* __restrict w = reinterpret_cast<const double*>(p.angularVelocity.data());
        const double* spring = reinterpret_cast<const double*>(neighbors_.history.shear.data());
        const ParticleStore::Load* sumsAhead = p.load.data();
        for (std::size_t c = 0; c < touching; ++c) {
          if (c + kPassTwoAhead < touching) {
            const std::size_t pairAhead = static_cast<std::size_t>(outPair[c + kPassTwoAhead]);
            const std::size_t ahead = static_cast<std::size_t>(partner[pairAhead]);
            if constexpr (!kUniform) {
              __builtin_prefetch(invMass + ahead);
              __builtin_prefetch(invInertia + ahead);
            }
            __builtin_prefetch(v + 3 * ahead);
            __builtin_prefetch(w + 3 * ahead);
            __builtin_prefetch(spring + 3 * pairAhead);
            // and the partner's sums the pair's share goes to (read, then written back)
            __builtin_prefetch(sumsAhead + ahead, 1);
          }
          const int k = outPair[c];
          const std::size_t i = static_cast<std::size_t>(outRow[c]);
          const std::size_t j = static_cast<std::size_t>(partner[k]);
          const std::size_t jc = kUniform ? i : j;  // whose radius, 1/m and 1/I are j's
          const double invMassSum = invMass[i] + invMass[jc];
          if (invMassSum == 0.0) {
            if (touchingFlag[k]) {
              neighbors_.history.reset(static_cast<std::size_t>(k));
              touchingFlag[k] = 0;
            }
            continue;
          }
          const double ddx = x[3 * i] - x[3 * j], ddy = x[3 * i + 1] - x[3 * j + 1],
                       ddz = x[3 * i + 2] - x[3 * j + 2];
          // A bead whose position is not finite (a blow-up, retired at the end of the step)
          // touches nothing, so that it does not poison its partners' forces. (The same sum as
          // Eigen's squaredNorm.)
          if (!std::isfinite(ddx * ddx + ddy * ddy + ddz * ddz)) continue;
          const int l = b.count++;
          pairOf[l] = k;
          beadI[l] = i;
          beadJ[l] = j;
          b.dx[l] = ddx;
          b.dy[l] = ddy;
          b.dz[l] = ddz;
          b.radiusI[l] = radius[i];
          b.radiusJ[l] = radius[jc];
          b.invMassSum[l] = invMassSum;
          b.invInertiaSum[l] = invInertia[i] + invInertia[jc];
          // A vector's x, y, z (3 doubles at s) into lane l of three batch arrays.
          auto toLane = [l](double* bx, double* by, double* bz, const double* s) {
            bx[l] = s[0];
            by[l] = s[1];
            bz[l] = s[2];
          };
          const std::size_t kk = static_cast<std::size_t>(k);
          toLane(b.vix, b.viy, b.viz, v + 3 * i);
          toLane(b.vjx, b.vjy, b.vjz, v + 3 * j);
          toLane(b.wix, b.wiy, b.wiz, w + 3 * i);
          toLane(b.wjx, b.wjy, b.wjz, w + 3 * j);
          toLane(b.sx, b.sy, b.sz, spring + 3 * kk);
          if constexpr (kRolling == rolling::Model::Epsd2) {
            const Eigen::Vector3d& q = neighbors_.history.rollingTorque[kk];
            b.qx[l] = q.x();
            b.qy[l] = q.y();
            b.qz[l] = q.z();
          }
          if (b.count == PairBatch::kLanes) flush();
        }
      };
      for (std::size_t rowBegin = first; rowBegin < last; rowBegin += kRowGrain) {
        const std::size_t rowEnd = std::min(last, rowBegin + kRowGrain);
        if (uniform)
          passes(rowBegin, rowEnd, std::true_type{});
        else
          passes(rowBegin, rowEnd, std::false_type{});
        // The two passes' pointers end with them: finishBeads below moves the beads.
        // The chunk's beads have all their forces now (their rows and every row above them in the
        // block are evaluated), but for the cross shares from blocks below: while their data is in
        // cache, the second half-step (finishBeads).
        if (finish) {
          if (b.count > 0) flush();
          if (inOrder) {
            finishBeads(rowBegin, rowEnd, thread);
          } else {
            // With blocks side by side, a bead with cross pairs waits for the blocks below (the
            // pass after this loop); the others are moved now, by runs.
            std::size_t run = rowBegin;
            const auto [crossFirst, crossLast] = blocks_.crossBeadsIn(rowBegin, rowEnd);
            for (const int* bead = crossFirst; bead != crossLast; ++bead) {
              const std::size_t i = static_cast<std::size_t>(*bead);
              finishBeads(run, i, thread);
              deferred.push_back(static_cast<int>(i));
              run = i + 1;
            }
            finishBeads(run, rowEnd, thread);
          }
        }
      }
    }
    if (b.count > 0) flush();
    tallies_[static_cast<std::size_t>(thread)].merge(tally);
  });

  // 2. The beads with cross pairs, when the blocks ran side by side: their cross pairs' shares
  // (addCrossShares) and their second half-step, now that every block is done. (Blocks run in
  // order add them in the loop above; without finishInForces_ prepare adds them.)
  if (finish && !inOrder) {
    // The blocks' deferred beads, shared out evenly between the threads (a bead's finish is its
    // own arithmetic, the same on any thread): they are all the upper blocks', and on their
    // threads alone they left the lowest block's thread idle for their whole pass. Their state was
    // read by the thread of the block below (their cross pairs) and their slots written by it, so
    // whichever thread finishes one, most of its lines come from the other core (several hundred
    // ns each when the host puts the vCPUs far apart). They are prefetched a few beads ahead (the
    // state with intent to write), and runs of consecutive beads are finished together (the same
    // arithmetic, bead by bead, as one at a time).
    deferredAll_.clear();
    for (const auto& s : scratch_)
      deferredAll_.insert(deferredAll_.end(), s->deferred.begin(), s->deferred.end());
    const std::size_t count = deferredAll_.size();
    const std::size_t team = static_cast<std::size_t>(pool_->size());
    pool_->run(
        [&](int thread) {
          const std::size_t t = static_cast<std::size_t>(thread);
          const std::size_t begin = count * t / team, end = count * (t + 1) / team;
          const int* deferred = deferredAll_.data();
          ParticleStore& p = particles_;
          auto prefetchBead = [&](std::size_t d) {
            const std::size_t j = static_cast<std::size_t>(deferred[d]);
            __builtin_prefetch(p.position[j].data(), 1);
            __builtin_prefetch(p.velocity[j].data(), 1);
            __builtin_prefetch(p.angularVelocity[j].data(), 1);
            __builtin_prefetch(&p.load[j], 1);
            const std::size_t first = static_cast<std::size_t>(blocks_.crossStart[j]);
            const std::size_t last = static_cast<std::size_t>(blocks_.crossStart[j + 1]) - 1;
            __builtin_prefetch(&crossForce_[first]);
            __builtin_prefetch(&crossForce_[last]);
          };
          constexpr std::size_t kAhead = 8;
          for (std::size_t d = begin; d < std::min(begin + kAhead, end); ++d) prefetchBead(d);
          for (std::size_t d = begin; d < end;) {
            std::size_t e = d + 1;
            while (e < end && deferred[e] == deferred[e - 1] + 1) ++e;
            for (std::size_t a = d + kAhead; a < std::min(e + kAhead, end); ++a) prefetchBead(a);
            finishBeads(static_cast<std::size_t>(deferred[d]),
                        static_cast<std::size_t>(deferred[e - 1]) + 1, thread);
            d = e;
          }
        },
        pool_->size());
  }

  // The threads' diagnostics, combined in thread order (maxima and counts do not depend on it;
  // the elastic energy, a test diagnostic, may differ in its last bits between thread counts).
  ForceTally total;
  for (const ForceTally& t : tallies_) total.merge(t);
  boundCounts_.nearScanned += total.scanned;
  diag_.contactsPP = total.contactsPP;
  diag_.contactsPW = total.contactsPW;
  diag_.maxForcePP = std::sqrt(total.maxForcePP2);
  diag_.maxForcePPPoint = total.maxForcePPPoint;
  diag_.maxForcePW = total.maxForcePW;
  diag_.maxOverlapRatio = total.maxOverlapRatio;
  diag_.elasticEnergy = total.elasticEnergy;
  diag_.maxOverlapRatioEver = std::max(diag_.maxOverlapRatioEver, diag_.maxOverlapRatio);
}

}  // namespace discsim
