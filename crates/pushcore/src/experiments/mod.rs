//! Experiments that rerun the seed paper's studies: random shapes and
//! pushes, generated deterministically from a seed, solved in parallel.

pub mod friction;
pub mod rng;
pub mod table3;

use crate::Vec2;

/// Convex hull of `points`, counter-clockwise (Andrew's monotone chain): a
/// point is dropped when it turns the chain by `cross <= tol` (0: collinear
/// points go; a small positive `tol` drops nearly collinear ones too). The
/// random polygons of the tables' protocols are such hulls.
pub fn convex_hull(points: &[Vec2], tol: f64) -> Vec<Vec2> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp(&(b - o));
    let chain = |it: &mut dyn Iterator<Item = &Vec2>| {
        let mut c: Vec<Vec2> = Vec::new();
        for &q in it {
            while c.len() >= 2 && cross(c[c.len() - 2], c[c.len() - 1], q) <= tol {
                c.pop();
            }
            c.push(q);
        }
        c.pop();
        c
    };
    let mut lower = chain(&mut pts.iter());
    lower.extend(chain(&mut pts.iter().rev()));
    lower
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_with_an_inner_point() {
        let p = |x: f64, y: f64| Vec2::new(x, y);
        let h = convex_hull(&[p(0.0, 0.0), p(1.0, 0.0), p(0.5, 0.5), p(1.0, 1.0), p(0.0, 1.0)], 0.0);
        assert_eq!(h, vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]);
        // A point on an edge goes too.
        let h = convex_hull(&[p(0.0, 0.0), p(0.5, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)], 0.0);
        assert_eq!(h.len(), 4);
    }
}
