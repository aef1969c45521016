//! Batches of pushes in parallel with rayon. Each push is independent and
//! deterministic, so the batch gives exactly the serial loop's results, in
//! order.

use crate::scenario::Scenario;
use crate::simulate::{simulate, Trajectory};
use crate::Result;
use rayon::prelude::*;

/// Simulates every scenario on the global rayon pool (all cores).
pub fn simulate_many(scenarios: &[Scenario]) -> Vec<Result<Trajectory>> {
    scenarios.par_iter().map(simulate).collect()
}

/// The serial loop, for comparison and for callers already in parallel code.
pub fn simulate_serial(scenarios: &[Scenario]) -> Vec<Result<Trajectory>> {
    scenarios.iter().map(simulate).collect()
}
