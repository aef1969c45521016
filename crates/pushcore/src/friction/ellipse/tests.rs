use super::super::brute::{self, Rng};
use super::*;
