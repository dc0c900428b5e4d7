//! The plants (exact kinematic RK4 and Rapier physics), the step loop and metrics.
