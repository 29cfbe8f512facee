// A sparse LDLᵀ of a symmetric saddle-point (KKT) matrix with FIXED pivots, for Ipopt's
// augmented system [W + Σ + δw, Jᵀ; J, −D].
//
// - Each dual row is paired with one primal neighbour: the largest |entry| of the first matrix,
//   taken greedily, duals with the fewest primal neighbours first. Each pair is one 2 × 2 pivot,
//   and every other row is a 1 × 1 pivot.
// - CAMD orders the compressed graph of these nodes (unpaired duals last).
// - The factorization is supernodal and left-looking (block_ldl_factor.cpp): fundamental
//   supernodes of the nodes' elimination tree, relaxed as CHOLMOD relaxes them (a few explicit
//   zeros for wider dense panels, at most 64 columns), updated by dense register-tiled products.
// - A pivot eigenvalue below `pivtol` in magnitude becomes ±delta: + for a primal single,
//   − for a dual single, and one of each for a pair. Such pivots are counted; Ipopt's iterative
//   refinement on the true matrix corrects for them.
//
// The pairing keeps the factorization stable without run-time pivoting. On the five-link's KKT
// systems, the inertia agrees with MUMPS's on every matrix, and one refinement step brings the
// residual to 1e-7 or below (docs/notes/2026-12-trajopt.md, "a KKT solver of its own").
//
// Everything lives in flat arrays, so the solver can keep it in the workspaces the MA27 calling
// convention hands over (ma27_abi.cpp):
// - the analysis is an int array that describes itself;
// - the factor is a double array of factor_size(analysis) entries.
#pragma once

#include <cstddef>
#include <vector>

namespace romopt::plugins::ipopt::kkt {

/// How each dual row chooses its primal partner (among the unpaired ones) from the values `a`.
/// - kLargest: the largest |a_dp|. Right when the primal diagonal is of the order of J's entries
///   (cold starts); the default, and what every factorization tries first.
/// - kScaled: the largest |a_dp|² / (m_d m_p), with m_i the largest |entry| of row i, its diagonal
///   included: the pairing of the symmetrically equilibrated matrix, which does not depend on the
///   rows' scales. At a warm start the primal diagonal W + Σ spans many orders (zero Hessian rows,
///   Σ from near 0 to 1e9), and the largest entry of a dual row may lie on a primal whose diagonal
///   dwarfs it: the pair [h a; a 0] with h ≫ a then leaves the dual a pivot of −a²/h, tiny, and
///   the factor grows. Scaled, such a primal is a poor partner.
enum class Pairing { kLargest = 0, kScaled = 1 };

/// The analysis of an n × n pattern: triplets (irn, icn), 1-based, from either triangle, with
/// duplicates allowed (their values are summed). `a` holds a matrix's values, which choose
/// the pairing (`a` null: the first neighbour); `is_dual[i]` marks the constraint rows. The array
/// begins with a header (block_ldl_layout.h), which records the pairing rule. Throws
/// std::runtime_error on an index out of range or an AMD failure.
std::vector<int> analyze(int n, int nz, const int* irn, const int* icn, const double* a,
                         const std::vector<char>& is_dual, Pairing pairing = Pairing::kLargest);
/// The same into `sym`, reusing its storage.
void analyze(int n, int nz, const int* irn, const int* icn, const double* a, const std::vector<char>& is_dual,
             std::vector<int>& sym, Pairing pairing = Pairing::kLargest);
/// The pairing rule an analysis was made with.
Pairing pairing_of(const int* sym);

/// Whether `sym` is an analysis of this pattern: the same n, nz and a checksum of the indices.
bool matches(const int* sym, int n, int nz, const int* irn, const int* icn);
/// The length of the analysis array, read from its header.
std::size_t analysis_size(const int* sym);
/// How many doubles factor() writes.
std::size_t factor_size(const int* sym);
/// How many doubles solve() needs as workspace.
std::size_t solve_workspace(const int* sym);

struct FactorInfo {
  int negative = 0;     ///< negative eigenvalues of the factored (regularized) matrix
  int regularized = 0;  ///< pivot eigenvalues replaced by ±delta
};

/// Factors the values a (in the analysis' triplet order) into f (factor_size doubles; the factor
/// keeps a copy of the values, for refinement).
FactorInfo factor(const int* sym, const double* a, double* f, double pivtol, double delta);

/// b ← K⁻¹ b with the factor f, then `refinement_steps` steps of iterative refinement on the
/// matrix itself (the factor keeps it): x += K̃⁻¹(b − K x). work: solve_workspace doubles.
void solve(const int* sym, const double* f, double* b, double* work, int refinement_steps = 0);

/// max|b − K x| / (max|b| + max|x|) with the matrix the factor keeps (work: n doubles).
double residual_ratio(const int* sym, const double* f, const double* b, const double* x, double* work);

/// Estimates of factor_size and analysis_size from the order and the number of entries alone, for
/// sizing workspaces before the first matrix is known: L and L·D at ten times the matrix's
/// entries (the five-link's KKT systems need 8.3), and six rows per position in the supernodes'
/// row lists (4.4). Not bounds: a caller must check the real sizes after the analysis.
std::size_t estimate_factor_size(int n, int nz);
std::size_t estimate_analysis_size(int n, int nz);

}  // namespace romopt::plugins::ipopt::kkt
