// SPDX-License-Identifier: MIT
// The DEM world: beads, the pan and optional plane walls, advanced by velocity Verlet.
//
// Step stages (each timed in StepDiagnostics):
//   integrateFirstHalf   v += dt/2 F/m, w += dt/2 T/I (+ edem rolling budget), x += dt v (in
//                        advanceSteps made by the last step's force loop, bead by bead)
//   advance pan          spin angle += Omega dt; Bullet's kinematic pan body gets the new pose
//   updateNeighbors      only when two beads that could meet may have closed in by the skin
//                        since the last build (WorldSettings::verletCriterion): Bullet's
//                        broadphase + exact distance filter
//   computeForces        gravity, pp contacts over the Verlet list, pan and plane contacts;
//                        and, chunk by chunk as each bead's force is complete, the second half:
//                        the cross-block pairs' shares (addCrossShares), then v += dt/2 F/m,
//                        w += dt/2 T/I, each bead's energy terms, NaN and lost-bead checks
//                        (finishBeads; timed with the forces)
//   sumStepEnergies      the energy sums over the beads; retires the flagged beads
#pragma once

#include <Eigen/Core>
#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "contact_model/contact_law.h"
#include "contact_model/materials.h"
#include "contact_model/pair_batch.h"
#include "physics/broadphase_bullet.h"
#include "physics/disc_geometry.h"
#include "physics/displacement_cells.h"
#include "physics/force_blocks.h"
#include "physics/neighbor_list.h"
#include "physics/particle_store.h"
#include "physics/step_diagnostics.h"
#include "physics/time_step.h"
#include "physics/verlet_kernels.h"

namespace discsim {

class ThreadPool;

enum class BroadphaseFrame { Auto, Lab, Pan };

/// When the Verlet list is built again (displacement_cells.h). HalfSkin: once any bead has moved
/// half the skin since the last build. RelativeDisplacement: once two beads that could meet may
/// have closed in on each other by the skin (bounded over cells of the bed), or any bead has
/// moved kFarDisplacementInSkins skins; the pan's list then holds the beads within that distance
/// of it. RelativePairs: the relative criterion, then, where its bound reaches
/// WorldSettings::pairWatchInSkins skins, the pairs the list left out measured one by one: the
/// list is built again at the first step at which one of them touches (or a bead has moved
/// kFarDisplacementInSkins skins). All three keep every contact; the relative criterion keeps a
/// list about twice as long in a flowing bed, whose neighbours move together, and the pair test
/// longer again.
enum class VerletCriterion { HalfSkin, RelativeDisplacement, RelativePairs };
inline constexpr double kFarDisplacementInSkins = 1.5;
/// BroadphaseFrame::Auto changes frame when the beads have moved, in the other frame, less than
/// this share of their motion in the frame in use, over each of kFrameSwitchBuilds intervals
/// between list builds in a row.
inline constexpr double kFrameSwitchRatio = 0.8;
inline constexpr int kFrameSwitchBuilds = 3;

/// The frame Bullet finds pairs in, and the motions BroadphaseFrame::Auto picks it on (measured
/// whatever the setting).
struct BroadphaseFrameChoice {
  bool pan = false;      ///< Bullet finds pairs in the pan's turning frame (else the lab's)
  long switches = 0;     ///< frame changes so far
  double labMotion = 0;  ///< the beads' summed displacement between the last two builds, in
                         ///< the lab frame (unit: m)
  double panMotion = 0;  ///< and in the pan's frame (unit: m)
};

struct WorldSettings {
  double timeStep = 4.0e-5;                  ///< dt (unit: s)
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< (unit: m/s^2)
  double skin = 3.0e-3;                      ///< Verlet skin (unit: m)
  VerletCriterion verletCriterion = VerletCriterion::RelativePairs;
  /// The pair test (RelativePairs) watches, bead by bead, the cell pairs whose bound reaches this
  /// many skins, in (0, 1]: lower watches more pairs, higher evaluates the cells more often. The
  /// list is built again at the same steps whatever it is (the results do not depend on it).
  double pairWatchInSkins = 0.75;
  /// The near list: the pair loop's first pass (which candidates touch) reads, between its own
  /// builds, only the candidates of the Verlet list that were closer than r_i + r_j + this many
  /// skins when it last read them all, in [0, 1); 0 reads them all at every step. It reads them
  /// all again once twice the drift since (World::driftSinceNear_: the sum over the steps of the
  /// farthest any bead moved in each) reaches that gap, so the candidates it passes over cannot
  /// touch: the same contacts in the same order, the same results, for fewer loads of partners
  /// (most candidates of the list are apart by more than a small share of the skin).
  double nearSkinInSkins = 0.25;
  rolling::Model rollingModel = rolling::Model::Edem;
  double broadphaseScale = 100.0;  ///< Bullet units per metre
  BroadphaseKind broadphase = BroadphaseKind::SweepAndPrune;
  /// The frame Bullet finds pairs in. The pairs, and so the results, are the same in any frame;
  /// the cost is not. In the pan's turning frame the beads riding with the pan barely move
  /// between builds, so the sweep and prune swaps few edges and few beads cross the tiles; a
  /// bed that cascades keeps its place in the lab while the pan turns under it. Auto starts in
  /// the lab frame and, at each build, sums the beads' displacements since the last one in both
  /// frames; it changes frame when the other's sum has been below kFrameSwitchRatio of the
  /// current one's for kFrameSwitchBuilds builds in a row (the tiles are then made again).
  BroadphaseFrame broadphaseFrame = BroadphaseFrame::Auto;
  /// Sweep-and-prune tiles, updated in parallel (broadphase_bullet.h); 0 = the larger of the
  /// thread count and one per BulletBroadphase::kBeadsPerTile proxies. The pairs, and so the
  /// results, do not depend on it.
  int broadphaseTiles = 0;
  /// Beads per sweep-and-prune proxy, at most (BulletBroadphase::setGroupSize): a proxy per run
  /// of up to this many consecutive beads, which the reordering keeps compact. The pairs, and so
  /// the results, do not depend on it. 32 measured best with 16 and 64 at 100 000 beads
  /// (bench_scaling --group); 1 is a proxy per bead.
  int broadphaseGroup = 32;
  int threads = 1;  ///< worker threads for forces and integration (results do not depend on it)
  /// 2^forceBlockLevels spatial blocks fix each bead's force summation order (force_blocks.h);
  /// the results depend on it (in the last bits), not on `threads`. Teams larger than the block
  /// count leave threads idle in the pair loop.
  int forceBlockLevels = 1;
  /// Re-sort the bead arrays in space (force_blocks.h: spatialOrder) every this many neighbour
  /// list builds; 0 = never. Bead indices then change: ParticleStore::id follows each bead.
  int reorderInterval = 0;
  /// Below this many beads in play, each list build keeps the arrays of the last one (the live
  /// pairs carried to the new list, Bullet's read-out) and reuses them, instead of freeing them
  /// and mapping fresh ones (large arrays are mapped on their own: disc_setup.cpp). The list
  /// itself is always rebuilt in its own storage (NeighborList::rebuild). Measured at FD 5 %
  /// (4 306 beads, bench_disc --keep-arrays-below) when the whole previous list was kept: a build
  /// 6.3-7.8 -> 3.6-4.3 ms, the step 13-20 % faster. At 100 000 beads (bench_scaling, side by
  /// side): a build 108-113 -> 92 ms, the step 2-3 % faster on one thread and 3-5 % on two, for
  /// about 175 bytes a bead (one thread: resident 561 -> 736, peak of the steps 890 -> 971, heap
  /// 712 -> 982; two threads: 569 -> 765, 919 -> 999, 716 -> 1 004). The default keeps them at
  /// any bed size; 0 = always free (the least memory). The results do not depend on it.
  std::size_t keepBuildArraysBelow = 1000000000;
  /// The relative criterion evaluates its closing bound only when the bound's last value plus
  /// what the beads' drifts since could have added reaches the skin (World::listExpired): the
  /// same lists at the same steps, for fewer passes over the beads. false evaluates it at every
  /// test (for comparison). The results do not depend on it.
  bool skipBoundEvaluations = true;
  /// When every bead in play has the same radius, 1/m and 1/I (a bed of one kind of bead, as in
  /// every disc case), the pair loop takes the partner's from the row's own bead and loads only
  /// its position and motion: the same numbers, so the same results, for fewer loads
  /// (World::uniformBeads). false always loads the partner's own (for comparison).
  bool uniformBeadPairs = true;
  double impactSpeed = 2.0;         ///< for the contact-time check (unit: m/s)
  bool forceTimeStep = false;       ///< run even if dt fails the check
  bool trackElasticEnergy = false;  ///< sum contact elastic energy each step
};

/// An infinite plane wall (test boxes, calibration plates).
struct PlaneWall {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();     ///< a point on the plane (unit: m)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, towards the beads
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< translation (unit: m/s)
  bool particleMaterial = false;  ///< made of the bead material with the pp parameters
};

class World {
 public:
  World(const MaterialSet& materials, const WorldSettings& settings);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// The beads, to change by hand (between steps). Positions moved here are seen by the next
  /// step's list test.
  ParticleStore& particles();
  const ParticleStore& particles() const { return particles_; }
  const MaterialSet& materials() const { return materials_; }
  const WorldSettings& settings() const { return settings_; }

  void setDisc(const DiscSpec& spec);
  DiscGeometry* disc() { return disc_ ? &*disc_ : nullptr; }
  const DiscGeometry* disc() const { return disc_ ? &*disc_ : nullptr; }
  int addPlane(const PlaneWall& plane);
  PlaneWall& plane(int index) { return planes_[index]; }
  void setGravity(const Eigen::Vector3d& g) { settings_.gravity = g; }

  /// dt against its limits for the smallest bead (call after adding beads).
  TimeStepCheck timeStepCheck() const;

  /// One time step. The first call checks dt (throws std::invalid_argument when too large and
  /// not forced) and builds the neighbour list.
  void step();
  /// `count` time steps, bit for bit as `count` calls of step() make them, in fewer passes over
  /// the bead arrays: between two of the steps nothing outside looks at the beads, so each
  /// step's force loop also makes the next step's first half-step (x += dt v, ...) for each bead
  /// it has finished. `afterStep`, if given, is called after each step; it may read the
  /// diagnostics() (those of the step just made) but, before the last step, the beads are half
  /// a step ahead: positions of the next step, velocities of the half step between
  /// (halfStepAhead()). When it returns false the steps stop there, still half a step ahead;
  /// the next step() or advanceSteps() goes on from there exactly. Beads must not be changed,
  /// nor the state saved, while half a step ahead (std::logic_error).
  void advanceSteps(long count, const std::function<bool()>& afterStep = {});
  /// Steps until the simulated time has advanced by `duration` (unit: s), fused (advanceSteps).
  void advance(double duration);
  /// The beads hold the next step's first half-step (advanceSteps stopped between two steps).
  bool halfStepAhead() const { return halfStepAhead_; }

  double time() const { return diag_.time; }
  /// Sweep-and-prune tiles in use (WorldSettings::broadphaseTiles; 0 before the first build).
  int broadphaseTiles() const;
  /// Bullet's counts so far: pair-cache refreshes, proxies put into and taken out of the tiles.
  const BroadphaseStats& broadphaseStats() const;
  /// Whether the pair loop takes the partner's radius, 1/m and 1/I from the row's own bead (every
  /// bead alike: WorldSettings::uniformBeadPairs), as found at the last list build or since.
  bool uniformBeads() const { return uniformBeads_; }
  /// The frame Bullet finds pairs in now (WorldSettings::broadphaseFrame), and Auto's measures.
  const BroadphaseFrameChoice& broadphaseFrame() const { return frame_; }
  const StepDiagnostics& diagnostics() const { return diag_; }
  /// List tests of the relative criterion that evaluated the closing bound, and those that knew
  /// without (WorldSettings::skipBoundEvaluations). Counted since the world was made; not saved.
  struct BoundTests {
    long evaluations = 0;
    long skips = 0;
    long pairMeasures = 0;   ///< the pair test's measures of its watched pairs alone
    long pairsExamined = 0;  ///< bead pairs its evaluations looked at, to watch or not
    long pairsMeasured = 0;  ///< watched pairs measured, summed over evaluations and measures
    long farBuilds = 0;      ///< lists given up because a bead reached the far limit
    long touchBuilds = 0;    ///< and because a pair the pair test watched touched
    long nearBuilds = 0;     ///< steps whose first pass read every candidate (the near list's)
    long nearScanned = 0;    ///< candidates the first pass read, summed over the steps
  };
  const BoundTests& boundTests() const { return boundCounts_; }
  const NeighborList& neighbors() const { return neighbors_; }
  /// Forces the neighbour list to be rebuilt now (e.g. after moving beads by hand).
  void invalidateNeighbors();

  /// Contacts of each bead (particle-particle + wall) at the last step.       (N)
  std::vector<int> contactCounts() const;

  /// Writes the whole mutable state (beads, forces, contact histories, neighbour list, pan spin,
  /// gravity, diagnostics) as raw doubles. A world built with the same model (materials,
  /// settings, pan, planes) that loads it continues bit for bit as the original would have.
  void saveState(std::ostream& out) const;
  /// Reads what saveState wrote; throws std::runtime_error on a truncated or foreign stream.
  void loadState(std::istream& in);

 private:
  template <rolling::Model kRolling>
  void computeForces();
  /// A cross pair's share for its partner j (see force_blocks.h): written by the thread of i's
  /// block, added to j after all blocks are done (addCrossShares).
  struct CrossForce {
    Eigen::Vector3d force;   ///< on j (unit: N)
    Eigen::Vector3d torque;  ///< on j (unit: N m)
    double budget;           ///< edem rolling torque magnitude for j (unit: N m)
  };
  /// A thread's share of the step's contact diagnostics (a cache line of its own: the threads
  /// update theirs once per chunk of work).
  struct alignas(64) ForceTally {
    int contactsPP = 0, contactsPW = 0;
    double maxForcePP2 = 0.0;  ///< squared (unit: N^2)
    long maxForcePPPair = -1;  ///< ties go to the lowest pair index, whichever thread saw it
    Eigen::Vector3d maxForcePPPoint = Eigen::Vector3d::Zero();
    double maxForcePW = 0.0, maxOverlapRatio = 0.0, elasticEnergy = 0.0;
    long scanned = 0;  ///< candidates the pair loop's first pass read
    /// Adds t's counts and keeps the larger maxima (ties to the lower pair index).
    void merge(const ForceTally& t);
  };
  template <rolling::Model kRolling>
  void wallForces(std::size_t beadBegin, std::size_t beadEnd, PairBatch& b, ForceTally& tally);
  template <rolling::Model kRolling>
  void wallContact(std::size_t i, const WallContact& c, const PairParams& params,
                   const Eigen::Vector3d& wallVelocity, const Eigen::Vector3d& wallOmega,
                   ContactHistory& history, ForceTally& tally);
  /// body(block, thread) for every force block, block b on thread b mod threads.
  template <class Body>
  void forEachBlock(Body&& body);
  /// body(begin, end, thread) once per thread, for a range of about N / threads beads whose
  /// ends are multiples of kBeadChunk (the last ends at N): the per-bead loops, split by bead
  /// count (the force blocks are cut by pair work) into whole chunks, so that sums made per
  /// chunk do not depend on the number of threads.
  template <class Body>
  void forEachBeadRange(Body&& body);
  static constexpr std::size_t kBeadChunk = 64;
  std::size_t beadChunks() const { return (particles_.size() + kBeadChunk - 1) / kBeadChunk; }
  void prepare();
  /// Adds to beads begin .. end - 1 their cross pairs' shares of this step's forces, by
  /// increasing slot: the last terms of their sums. Called from finishBeads (and once
  /// by prepare), so that computeForces alone leaves them out.
  void addCrossShares(std::size_t begin, std::size_t end);
  void updateNeighbors();
  /// Re-sorts beads, pair and wall histories and Bullet's proxies into spatialOrder.
  void reorder();
  /// discBead_ from discBeads_ (after a rebuild or a load).
  void markDiscBeads();
  verlet::BeadArrays beadArrays();
  /// One step; with fuseNext, the next step's first half-step fused into this one's force loop.
  void stepOnce(bool fuseNext);
  void integrateFirstHalf();
  /// The first half-step of beads [begin, end); returns the larger of maxD2 and their squared
  /// displacements since the last build (unit: m^2).
  /// The first half-step of beads [begin, end), raising maxD2 to their largest |x - x_build|^2
  /// (unit: m^2) and maxV2 to their largest drift speed squared (unit: m^2/s^2).
  void firstHalfRange(std::size_t begin, std::size_t end, double& maxD2, double& maxV2);
  /// After every bead's first half-step: the threads' maxima into maxDisplacement2_ and
  /// driftSinceBound_.
  void endFirstHalf();
  /// The second half-step, split for computeForces: prepareSecondHalf makes this step's inputs
  /// (secondHalf_) and sizes the per-bead outputs; finishBeads(begin, end) adds beads' cross
  /// shares and moves them (verlet::secondHalf), each bead's energy terms into beadKinetic_ ..;
  /// sumStepEnergies then sums those over the bead chunks in order and retires flagged beads.
  void prepareSecondHalf();
  /// (finishBeads, with fuseFirstHalf_: then the next step's first half-step of the beads too,
  /// their largest displacement into threadMax_[thread].)
  void finishBeads(std::size_t begin, std::size_t end, int thread);
  void sumStepEnergies();
  std::size_t wallSlots() const { return kDiscFeatureCount + planes_.size(); }
  /// The wall contact state as the checkpoint holds it: N x wallSlots (a bead's pan features,
  /// then the planes), zero for beads off discBeads_.
  void denseWallState(std::vector<ContactHistory>& history,
                      std::vector<std::uint8_t>& touching) const;
  /// Makes the pan's state for a new list of from.size() beads: bead m's slots are those of
  /// the old list's from[m]-th bead, or fresh for kFreshPanState.
  void carryPanState(const std::vector<std::size_t>& from);
  static constexpr std::size_t kFreshPanState = ~std::size_t{0};
  /// discBeads_'s index of bead i, or discBeads_.size() if it is not listed.
  std::size_t discSlotOf(std::size_t i) const;

  MaterialSet materials_;
  WorldSettings settings_;
  PairParams pp_, pw_;
  ParticleStore particles_;
  std::optional<DiscGeometry> disc_;
  std::vector<PlaneWall> planes_;
  std::unique_ptr<BulletBroadphase> broadphase_;
  std::unique_ptr<ThreadPool> pool_;
  NeighborList neighbors_;
  /// The runs of pairs Bullet's tiles found at this build (read in place: valid only inside
  /// updateNeighbors, until the broadphase's next update or permute).
  std::vector<PairSpan> candidatePairs_;
  std::vector<int> discBeads_;  ///< beads that may reach the pan before the next build, increasing
  std::vector<Eigen::Vector3d> positionAtBuild_;
  // The pan's contact state only for the beads of discBeads_ (a quarter of the bed at FD 5 %):
  // slot m * kDiscFeatureCount + feature for bead discBeads_[m]. A bead leaves the list only
  // when it cannot touch the pan, so no history is lost while a contact lasts.
  ContactHistories panHistory_;              ///< (discBeads_ x kDiscFeatureCount)
  std::vector<std::uint8_t> panTouching_;    ///< (discBeads_ x kDiscFeatureCount)
  ContactHistories planeHistory_;            ///< (N x planes) slot i * planes + wall
  std::vector<std::uint8_t> planeTouching_;  ///< (N x planes)
  std::size_t preparedBeads_ = 0;            ///< bead count at the last prepare or load
  ForceBlocks blocks_;                       ///< force-order blocks of the current list
  std::vector<CrossForce> crossForce_;       ///< (cross pairs) this step's shares for j
  std::vector<ForceTally> tallies_;          ///< (threads)
  /// A thread's scratch for the contact loops, on cache lines of its own.
  struct alignas(64) ThreadScratch {
    PairBatch batch;
    std::vector<int> touchPair, touchRow;  ///< candidate/touching pairs of a chunk, their rows
    std::vector<int> deferred;  ///< beads whose second half-step waits for the other blocks
  };
  std::vector<std::unique_ptr<ThreadScratch>> scratch_;  ///< (threads)
  std::vector<int> deferredAll_;  ///< the threads' deferred beads, in thread order (a step's)
  std::vector<std::uint8_t> beadStatus_;  ///< (N) 1 = non-finite, 2 = left the pan, this step
  /// The second half-step's inputs for this step (prepareSecondHalf).
  struct SecondHalfInputs {
    verlet::BeadArrays arrays{};
    verlet::PanBounds pan{};
    bool hasPan = false;
    double gravity[3] = {0.0, 0.0, 0.0};  ///< (unit: m/s^2)
  };
  SecondHalfInputs secondHalf_;
  /// Each bead's energy terms after this step (verlet::BeadEnergies), summed by sumStepEnergies.
  std::vector<double> beadKinetic_;     ///< (N) (unit: J)
  std::vector<double> beadGravityDot_;  ///< (N) m g.x (unit: J)
  std::vector<double> beadSpecific_;    ///< (N) kinetic / m (unit: J/kg)
  /// computeForces also makes the second half-step (set by stepOnce, not by prepare).
  bool finishInForces_ = false;
  bool fuseFirstHalf_ = false;  ///< ... and the next step's first half (stepOnce's fuseNext)
  bool halfStepAhead_ = false;  ///< the beads hold the next step's first half (advanceSteps)
  /// A bead chunk's sums over its beads this step (added over the chunks in order).
  struct ChunkSums {
    double kinetic = 0.0, potential = 0.0;  ///< (unit: J)
    double mass = 0.0;                      ///< active beads (unit: kg)
    double maxSpecific = 0.0;               ///< largest KE / m (unit: J/kg)
    long maxBead = -1;                      ///< its bead
    int flagged = 0;                        ///< beads with a status (to retire)
  };
  std::vector<ChunkSums> chunkSums_;     ///< (bead chunks)
  std::vector<double> threadMax_;        ///< (threads) partial maxima of |x - x_build|^2
  std::vector<double> threadMaxSpeed2_;  ///< (threads) and of the drift speed squared
  std::vector<std::uint8_t> discBead_;   ///< (N) 1 = Bullet pairs the bead with the pan
  double maxDisplacement2_ = 0.0;
  /// The relative criterion's closing bound (DisplacementCells::closingBound2) when last
  /// evaluated (unit: m); infinite when unknown, so that the next test evaluates it.
  double boundAtEvaluation_ = std::numeric_limits<double>::infinity();
  /// The sum over the drifts since of the farthest any bead moved in each (unit: m).
  double driftSinceBound_ = 0.0;
  /// The pair test's slacks at its last evaluation and measure (VerletCriterion::RelativePairs):
  /// the list stands while driftSinceBound_ stays below the first and driftSincePairs_ below the
  /// second (unit: m). Zero when unknown, so that the next test evaluates.
  DisplacementCells::Slack pairSlack_;
  double driftSincePairs_ = 0.0;
  /// The beads may have been changed by hand since the last test (World::particles()).
  bool touchedByHand_ = false;
  BoundTests boundCounts_;
  void forgetBound() {
    boundAtEvaluation_ = std::numeric_limits<double>::infinity();
    pairSlack_ = {};
    touchedByHand_ = true;
    nearStale_ = true;
  }
  /// The near list (WorldSettings::nearSkinInSkins), built by the pair loop's first pass: each
  /// chunk's near candidates (closer than r_i + r_j + the near skin at its build), as offsets
  /// from the chunk's first pair, compacted from that pair's slot on (a chunk's near candidates
  /// are no more than its pairs); nearRowEnd_[i] ends row i's. A chunk of more than 65 535 pairs
  /// reads them all at every step.
  std::vector<std::uint16_t> nearOffset_;  ///< (pairs of the list)
  std::vector<std::uint32_t> nearRowEnd_;  ///< (N)
  /// The sum over the drifts since the near list's build of the farthest any bead moved in each
  /// (unit: m).
  double driftSinceNear_ = 0.0;
  bool nearStale_ = true;  ///< the near list must be built at the next step's forces
  /// The pair test (VerletCriterion::RelativePairs) past the far limit's check.
  bool pairTestExpired();
  /// The list is built again before this step's forces (WorldSettings::verletCriterion).
  bool listExpired();
  /// Bins the beads for the relative criterion at positionAtBuild_ (clears them otherwise).
  void buildDisplacementCells();
  /// The largest displacement a bead may reach before a rebuild (unit: m).
  double farDisplacement() const;
  DisplacementCells displacementCells_;  ///< the relative criterion's cells, at the last build
  /// Picks the frame for this build (WorldSettings::broadphaseFrame), before the beads are
  /// re-sorted: it compares their positions with positionAtBuild_.
  bool choosePanFrame();
  /// The pan's turning frame now: its axes (columns, in the lab frame), the lab's at spin 0.
  Eigen::Matrix3d panFrameAxes() const;
  BroadphaseFrameChoice frame_;
  Eigen::Matrix3d panFrameAtBuild_ = Eigen::Matrix3d::Identity();  ///< at the last build
  bool panFrameAtBuildKnown_ = false;  ///< false until a build, and after a load
  int frameVotes_ = 0;                 ///< builds in a row the other frame was the better
  bool prepared_ = false;
  bool neighborsStale_ = true;
  /// Every bead the list can pair has the same radius, 1/m and 1/I (WorldSettings::
  /// uniformBeadPairs): found at each list build over the beads in play (the list pairs no
  /// other), and over every bead after the beads were open to change (particles()).
  bool uniformBeads_ = false;
  bool uniformBeadsStale_ = true;
  /// Whether the beads whose lost flag is 0 (or every bead: includeLost) share one radius, 1/m
  /// and 1/I.
  bool beadsUniform(bool includeLost) const;
  void (World::*computeForcesFn_)() = nullptr;
  StepDiagnostics diag_;
};

}  // namespace discsim
