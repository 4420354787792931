// SPDX-License-Identifier: MIT
#include "physics/particle_store.h"

#include <initializer_list>
#include <numbers>

namespace discsim {

void ParticleStore::reserve(std::size_t n) {
  for (auto* v : {&position, &velocity, &angularVelocity}) v->reserve(n);
  for (auto* v : {&radius, &mass, &invMass, &inertia, &invInertia}) v->reserve(n);
  load.reserve(n);
  lost.reserve(n);
  id.reserve(n);
}

std::size_t ParticleStore::add(const Eigen::Vector3d& x, double r, double density,
                               const Eigen::Vector3d& v) {
  const double m = density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
  const double inertiaValue = 0.4 * m * r * r;
  position.push_back(x);
  velocity.push_back(v);
  angularVelocity.push_back(Eigen::Vector3d::Zero());
  radius.push_back(r);
  mass.push_back(m);
  invMass.push_back(1.0 / m);
  inertia.push_back(inertiaValue);
  invInertia.push_back(1.0 / inertiaValue);
  load.push_back(Load{});
  lost.push_back(0);
  id.push_back(static_cast<int>(position.size()) - 1);
  return position.size() - 1;
}

void ParticleStore::fix(std::size_t i) {
  invMass[i] = 0.0;
  invInertia[i] = 0.0;
  velocity[i].setZero();
  angularVelocity[i].setZero();
}

void ParticleStore::lockRotation(std::size_t i) {
  invInertia[i] = 0.0;
  angularVelocity[i].setZero();
}

namespace {
template <class T>
void permuteArray(std::vector<T>& v, const std::vector<int>& oldOfNew, std::vector<T>& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) scratch[k] = v[static_cast<std::size_t>(oldOfNew[k])];
  v.swap(scratch);
}
}  // namespace

void ParticleStore::permute(const std::vector<int>& oldOfNew) {
  std::vector<Eigen::Vector3d> vectors;
  permuteArray(position, oldOfNew, vectors);
  permuteArray(velocity, oldOfNew, vectors);
  permuteArray(angularVelocity, oldOfNew, vectors);
  std::vector<double> scalars;
  permuteArray(radius, oldOfNew, scalars);
  permuteArray(mass, oldOfNew, scalars);
  permuteArray(invMass, oldOfNew, scalars);
  permuteArray(inertia, oldOfNew, scalars);
  permuteArray(invInertia, oldOfNew, scalars);
  std::vector<Load> loads;
  permuteArray(load, oldOfNew, loads);
  std::vector<std::uint8_t> bytes;
  permuteArray(lost, oldOfNew, bytes);
  std::vector<int> ints;
  permuteArray(id, oldOfNew, ints);
}

std::vector<int> ParticleStore::indexOfId() const {
  std::vector<int> index(id.size(), -1);
  for (std::size_t i = 0; i < id.size(); ++i)
    index[static_cast<std::size_t>(id[i])] = static_cast<int>(i);
  return index;
}

std::uint64_t stateHash(const ParticleStore& p) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const std::vector<Eigen::Vector3d>& v) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(v.data());
    for (std::size_t k = 0; k < v.size() * sizeof(v[0]); ++k) h = (h ^ bytes[k]) * 1099511628211ULL;
  };
  mix(p.position);
  mix(p.velocity);
  mix(p.angularVelocity);
  return h;
}

}  // namespace discsim
