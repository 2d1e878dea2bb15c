// How steady a discharge is: the paper's finding that the clusters' discharge curves "appear smoother"
// than the polyhedra's (Hoehner et al. 2012, 5.2), as a number.
//
// Rationale
// ---------
// The mass leaving the hopper is binned into intervals of length tau over a window (the run's rate
// window), D_k kilograms in bin k. Its relative Allan deviation
//     sigma(tau) = sqrt( sum_k (D_{k+1} - D_k)^2 / (2 (K - 1)) ) / mean(D)
// compares each bin only with its neighbour, so a slow change of the rate (the bed emptying) barely
// counts while stalls and bursts at the scale tau count fully: a steady line gives 0, bins alternating
// between (1 + a) and (1 - a) times the mean give sqrt(2) a. A least-squares line's residual would also
// count the curvature of a slowly slowing discharge as roughness; the neighbour difference does not.
// Even a steady flow of whole bodies has counting noise: arrivals at random (Poisson) times give
// sigma = 1 / sqrt(N), N the mean number of bodies per bin, reported beside it as `counting_level`, so
// shapes with different bodies per kilogram can be read fairly (below it: more regular than random
// arrivals, as a dense orifice flow is; above it: bursts, the clumps and arches of angular bodies).
// The window stops where the hopper first holds less than `floor_fraction` of the initial fill: the
// last bodies trickling out of a nearly empty hopper are not a steady flow.
// Read from mass.csv, whose record (1 ms by default) resolves tau; the frames (0.05 s) cannot.
#pragma once

#include <cstddef>

#include "polydem_post/mass_csv.hpp"
#include "polydem_post/time_window.hpp"

namespace polydem {

struct SteadinessOptions {
  double tau = 0.1;             // s, bin length
  double floor_fraction = 0.2;  // of the initial mass: the window ends where the hopper holds less
  std::size_t min_bins = 5;     // fewer bins in the window: no figure
};

struct Steadiness {
  TimeWindow window;              // the bins' span (the rate window, shortened by the floor)
  double tau = 0.0;               // s, bin length
  std::size_t bins = 0;           // K
  double mean_bin_mass = 0.0;     // kg per bin, mean(D)
  double mean_bin_bodies = 0.0;   // bodies per bin, N
  double allan_relative = 0.0;    // sigma(tau), dimensionless
  double counting_level() const;  // 1 / sqrt(N): sigma(tau) of Poisson arrivals of whole bodies
};

// The steadiness of `csv` over `window` (bin edges at window.start + k tau), with `initial_mass` (kg)
// for the floor. Each bin edge must be a mass.csv time within tau / 100 (a coarser record would give
// bins of unequal length); the window may run past the record's end if the floor comes first. Throws
// RequestError, naming the file, for options out of range, a window outside the record before the
// floor, an edge without a row, fewer than min_bins bins before the floor, or no mass discharged in
// the bins (no mean to divide by).
Steadiness discharge_steadiness(const MassCsv& csv, const TimeWindow& window, double initial_mass,
                                const SteadinessOptions& options);

}  // namespace polydem
