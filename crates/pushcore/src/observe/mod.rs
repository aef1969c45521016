//! The observers of Section 4: the Gauthier-Hammouri-Othman observer for the
//! disk-polygon system (known and unknown contact edge), and its problem
//! parser ([`problem`]), which holds every default.

pub mod batch;
pub mod gho;
pub mod hybrid;
pub mod jet;
pub mod measurement;
pub mod mhe;
pub mod model;
pub mod problem;
pub mod stream;
pub mod tables;

pub use batch::{observe, Fate, Hypothesis, ObserveOutput, ObserveSpec};
pub use gho::{Estimate, Gho, GhoConfig, GhoStats};
pub use measurement::OutputMap;
pub use model::{DiskPolygon, ObjectState, ObserverModel};
pub use problem::ObserveProblem;
pub use stream::{FollowStream, StreamEstimate};

#[cfg(test)]
mod tests;
