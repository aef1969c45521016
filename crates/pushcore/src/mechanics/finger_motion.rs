//! The finger's prescribed motion: piecewise-constant accelerations from a
//! given initial velocity, starting at the world origin; after the last piece
//! the finger keeps its velocity.

use crate::scenario::MotionPiece;
use crate::Vec2;

/// One piece on which the finger's acceleration is constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    pub t0: f64,
    pub t1: f64,
    pub p0: Vec2,
    pub v0: Vec2,
    pub a: Vec2,
}

impl Piece {
    /// Position, velocity and acceleration at `t` (extrapolated outside the piece).
    #[inline]
    pub fn at(&self, t: f64) -> (Vec2, Vec2, Vec2) {
        let tau = t - self.t0;
        (self.p0 + self.v0 * tau + self.a * (0.5 * tau * tau), self.v0 + self.a * tau, self.a)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct FingerMotion {
    pub pieces: Vec<Piece>,
}

impl FingerMotion {
    /// Pieces covering `[0, duration]` exactly (one empty piece when `duration` is 0).
    pub fn new(v0: Vec2, motion: &[MotionPiece], duration: f64) -> Self {
        let mut pieces = Vec::with_capacity(motion.len() + 1);
        let (mut t, mut p, mut v) = (0.0, Vec2::zeros(), v0);
        for m in motion {
            if t >= duration {
                break;
            }
            let t1 = (t + m.duration).min(duration);
            let piece = Piece { t0: t, t1, p0: p, v0: v, a: m.acceleration };
            let (p1, v1, _) = piece.at(t1);
            pieces.push(piece);
            (t, p, v) = (t1, p1, v1);
        }
        // At least one piece, so `piece_at` has one to give even for a
        // zero duration (the parser refuses that; Rust callers may not).
        if t < duration || pieces.is_empty() {
            pieces.push(Piece { t0: t, t1: duration.max(t), p0: p, v0: v, a: Vec2::zeros() });
        }
        FingerMotion { pieces }
    }

    /// The piece in force at `t` (the later one at a boundary).
    pub fn piece_at(&self, t: f64) -> &Piece {
        let i = self.pieces.partition_point(|p| p.t1 <= t).min(self.pieces.len() - 1);
        &self.pieces[i]
    }

    /// The motion from `t` on, as a scenario gives it: the position and
    /// velocity at `t`, and the pieces left (their durations from `t`).
    pub fn after(&self, t: f64) -> (Vec2, Vec2, Vec<MotionPiece>) {
        let (p, v, _) = self.at(t);
        let rest = self
            .pieces
            .iter()
            .filter(|q| q.t1 > t)
            .map(|q| MotionPiece { duration: q.t1 - q.t0.max(t), acceleration: q.a })
            .collect();
        (p, v, rest)
    }

    pub fn at(&self, t: f64) -> (Vec2, Vec2, Vec2) {
        self.piece_at(t).at(t)
    }
}
