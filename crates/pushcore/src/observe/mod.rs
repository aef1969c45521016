//! The observers of Section 4: the Gauthier-Hammouri-Othman observer for the
//! disk-polygon system (known and unknown contact edge).

// Three lints in the observer's input handling, which is being rewritten
// (the `observe` spec parser and the `Gho::new` argument list): allowed for
// these two modules until that rewrite lands, so that `cargo clippy -D
// warnings` holds meanwhile. Remove them with it.
#[allow(clippy::needless_borrows_for_generic_args, clippy::type_complexity)]
pub mod batch;
#[allow(clippy::too_many_arguments)]
pub mod gho;
pub mod jet;
pub mod model;
pub mod tables;

pub use batch::{observe, Fate, Hypothesis, ObserveOutput, ObserveSpec};
pub use gho::{Estimate, Gho, GhoConfig, GhoStats};
pub use model::{DiskPolygon, ObserverModel};

#[cfg(test)]
mod tests;
