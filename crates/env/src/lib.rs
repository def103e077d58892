//! The VLN-CE environment: reset, step, observations, the Policy trait and rollouts.
