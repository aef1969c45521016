//! Experiments that rerun the seed paper's studies: random shapes and
//! pushes, generated deterministically from a seed, solved in parallel.

pub mod rng;
pub mod table3;
