// A smooth-motion prior on three consecutive poses of a trajectory sampled faster than it
// changes (mocap at 120 Hz): the finite-difference accelerations
//
//   v⁻ = (p_k − p_{k−1}) / Δt₁,           v⁺ = (p_{k+1} − p_k) / Δt₂          (W)
//   ω⁻ = Log(R_{k−1}ᵀ R_k) / Δt₁,          ω⁺ = Log(R_kᵀ R_{k+1}) / Δt₂        (B)
//   a  = 2 (v⁺ − v⁻) / (Δt₁ + Δt₂),        α = 2 (ω⁺ − ω⁻) / (Δt₁ + Δt₂)
//   r  = [a / σ_a; α / σ_α]                                  (6 residuals)
//
// are zero-mean with the body's RMS linear and angular accelerations σ_a, σ_α (a white-noise
// acceleration model, as a constant-velocity motion prior in continuous-time estimation,
// Barfoot et al. 2014). Its purpose is the velocity: two mocap samples 8 ms apart give a
// velocity dominated by their noise (0.3 mm / 8 ms ≈ 0.04 m/s, the size of a wiggle's own
// speed), and a residual that interpolates the trajectory in time (target_point_factor.h)
// needs that velocity to resolve td. Tied by this prior, the states average the noise of
// their neighbours, while a σ_a several times the true acceleration keeps the smoothing from
// biasing the path.
#ifndef FREEDOG_ESTIMATION_SMOOTH_MOTION_FACTOR_H_
#define FREEDOG_ESTIMATION_SMOOTH_MOTION_FACTOR_H_

#include <ceres/cost_function.h>

namespace freedog {

// Over [pose_{k−1} (7), pose_k (7), pose_{k+1} (7)] (state_blocks.h layout), 6 residuals.
// dt1 = t_k − t_{k−1}, dt2 = t_{k+1} − t_k [s]; sigmas in m/s² and rad/s². Throws
// std::invalid_argument for non-positive arguments.
ceres::CostFunction* MakeSmoothMotionFactor(double dt1, double dt2, double sigma_acceleration,
                                            double sigma_angular_acceleration);

}  // namespace freedog

#endif  // FREEDOG_ESTIMATION_SMOOTH_MOTION_FACTOR_H_
