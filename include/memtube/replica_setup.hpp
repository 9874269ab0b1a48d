#pragma once
// What one replica starts from, on the host: its mesh, its physical parameters and where its
// protein fields sit. Pure C++; make_replica_batch uploads a list of these.
#include <array>
#include <vector>

#include "memtube/mesh.hpp"

namespace memtube {

struct MembraneParameters {
  Real kappa = 20.0;         // bending rigidity, kT
  Real sigma_bare = 0.0;     // bare tension, kT / a0^2
  Real c0 = 0.8;             // protein spontaneous curvature, 1/a0
  Real epsilon2 = 6.3;       // field width squared, a0^2
  Real field_cutoff = 0.0;   // field range cut-off, a0; 0 = exact sum over all fields
  Real link_length = 1.3;    // initial lattice link length l (recorded for outputs)
  Real frame_tension = 0.0;  // tau of the box moves, kT / a0^2 (SamplerSettings::box_moves)
};

struct ReplicaSetup {
  Mesh mesh;
  MembraneParameters parameters;
  std::vector<int> protein_vertices;  // host vertex of each field, at most one field per vertex
  // Identity of the replica in its run (keys its random numbers): a replica gives the same
  // trajectory alone or inside any batch. -1: its index in the batch.
  long long replica_id = -1;
  // Coupling of each field (its amplitude is strength * C0); empty: all 1. A staged-insertion
  // window carries its test field as a field of strength lambda in [0, 1].
  std::vector<Real> protein_strengths;
  // Index of the staged-insertion test field among the fields (-1: none). It moves like the
  // others and also by teleports (SamplerSettings::test_field_teleports).
  int test_field = -1;
  // The box of the replica's starting lattice, where it differs from mesh.box (a resumed run at
  // constant frame tension); 0: mesh.box. Box moves size the decomposition from it.
  std::array<Real, 2> reference_box{0, 0};
};

}  // namespace memtube
