#pragma once
// The most probable trajectory z_0..z_{T-1} (each z_t in R^P) under
// per-frame Gaussian targets on the position z_t and the velocity
// dz_t = z_t - z_{t-1} (a backward difference), as in Brand's Voice Puppetry.
//
// With o_t = [z_t; dz_t] (2P) and per-frame terms in information form
// (a symmetric positive semi-definite precision W_t [2P, 2P] and a vector
// h_t = W_t m_t [2P] for a target mean m_t), the solver minimises
//
//     J(z) = sum_t  o_t' W_t o_t - 2 h_t' o_t
//
// which, for a block-diagonal W_t = diag(S_t^-1, Sd_t^-1), is
// sum_t (z_t - mu_t)' S_t^-1 (z_t - mu_t) + (dz_t - dmu_t)' Sd_t^-1 (dz_t - dmu_t)
// up to a constant. Frame 0 has no velocity: only the top-left P x P block of
// W_0 and the first P entries of h_0 are used. The normal equations are
// block-tridiagonal and are solved exactly by a block Cholesky factorisation
// in O(T P^3) time and O(T P^2) memory.
#include <Eigen/Core>
#include <vector>

namespace mp::eval {

struct TrajectoryTerms {
    std::vector<Eigen::MatrixXd> precision;  // W_t, [2P, 2P] each
    std::vector<Eigen::VectorXd> linear;     // h_t, [2P] each
};

// The minimiser [T, P]. Throws std::invalid_argument for inconsistent sizes
// and std::runtime_error if the system is not positive definite (e.g. a
// frame whose position precision is zero and no velocity ties it down).
Eigen::MatrixXd solveTrajectory(const TrajectoryTerms& terms);

// J(z) for z [T, P], for checking solutions.
double trajectoryObjective(const TrajectoryTerms& terms, const Eigen::MatrixXd& z);

}  // namespace mp::eval
