//! A tall box pushed by a flat pusher rocks between the corners of the
//! edge it lands on, ever less, until it settles flush
//! (`FLUSH_SETTLE_SPEED`).

use super::*;
use serde_json::json;

/// A box `l` wide (the edge that lands) and `d` tall, on corner 0, its
/// edge 0 turned `theta` off a line finger that pushes it along +y.
fn tall_box(l: f64, d: f64, theta: f64) -> Scenario {
    let v = json!({
        "finger": {"type": "line", "normal": [0.0, 1.0]},
        "object": {"type": "polygon", "mass": 0.1, "vertices": [[0.0, 0.0], [l, 0.0], [l, d], [0.0, d]]},
        "support_friction": 0.3,
        "contact": {"vertex": 0, "u": 0.0, "theta": theta},
        "finger_motion": [{"duration": 0.3, "acceleration": [0.0, 0.5]}],
        "duration": 0.3,
        "sample_rate": 200
    });
    Scenario::from_json_str(&v.to_string()).unwrap()
}

#[test]
fn a_tall_box_rocks_on_its_landing_edge_until_it_settles_flush() {
    let (l, d) = (0.02, 0.05);
    let sc = tall_box(l, d, 0.05);
    let tr = simulate(&sc).unwrap();
    assert_eq!(tr.status, 0, "{}", tr.message);
    let n = Vec2::new(0.0, 1.0);
    // The box's own radius of gyration, and its corners from the centroid.
    let rho2 = (l * l + d * d) / 12.0;
    let corner = |k: usize, th: f64| rotate(th, Vec2::new(if k == 1 { l } else { 0.0 }, 0.0) - Vec2::new(l, d) * 0.5);
    let flush: Vec<&Event> = tr.events.iter().filter(|e| e.kind == EventKind::Flush).collect();
    assert!(flush.len() >= 10, "{:?}", tr.events);
    let (last, rocks) = flush.split_last().unwrap();
    let mut lifts = Vec::new();
    for (i, e) in flush.iter().enumerate() {
        // The corner the box pivoted on (a), the one that lands (b).
        let a = e.from.vertex as usize;
        let b = 1 - a;
        let th = e.state[2];
        let (ra, rb) = (corner(a, th), corner(b, th));
        // A plastic impact at b alone (frictionless: a normal impulse) with
        // a on the line before it: (rho^2 + r_b x n)-weighted angular
        // momentum about b, omega' / omega = (rho^2 + (r_a x n)(r_b x n))
        // / (rho^2 + (r_b x n)^2), and corner a then leaves the line at
        // omega' ((r_a - r_b) x n) relative to the finger.
        let ratio = (rho2 + cross(ra, n) * cross(rb, n)) / (rho2 + cross(rb, n).powi(2));
        let omega_before = e.before.unwrap()[2];
        let lift = ratio * omega_before * cross(ra - rb, n);
        if i + 1 < flush.len() {
            // Rocks over onto b: a lifts.
            assert_eq!(e.to.feature, Feature::Vertex(b), "{i}: {:?}", e.to);
            assert!(i == 0 || e.from.vertex != flush[i - 1].from.vertex, "it rocks back and forth");
            let w = e.state[5];
            assert!(
                (w - ratio * omega_before).abs() <= 1e-9 * omega_before.abs(),
                "{i}: {w} vs {}",
                ratio * omega_before
            );
            let (_, vf, _) = Setup::new(&sc).unwrap().motion.at(e.t);
            let va = n.dot(&(Vec2::new(e.state[3], e.state[4]) + perp(ra) * w - vf));
            assert!((va - lift).abs() <= 1e-9 * lift.abs() && lift > FLUSH_SETTLE_SPEED, "{i}: {va} vs {lift}");
            lifts.push(lift);
        } else {
            // Rocking this slow lands flush.
            assert_eq!(e.to.feature, Feature::Flush(0));
            assert!(lift > 0.0 && lift <= FLUSH_SETTLE_SPEED, "{lift}");
        }
    }
    // Each rock is slower than the one before, by a factor that settles.
    assert!(lifts.windows(2).all(|w| w[1] < 0.6 * w[0]), "{lifts:?}");
    assert!(rocks.len() == lifts.len());
    // Flush from the settling impact to the end.
    let k = tr.t.iter().position(|&t| t > last.t).unwrap();
    assert!(tr.feature[k..].iter().all(|&f| f == Feature::Flush(0)));
}

#[test]
fn a_box_wider_than_it_is_tall_over_root_two_lands_flush_at_once() {
    // rho^2 < (l/2)^2 when d < sqrt(2) l: the impact at the landing corner
    // would turn the pivot corner into the line, so both take impulse.
    for (l, d) in [(0.02, 0.028), (0.04, 0.03)] {
        let tr = simulate(&tall_box(l, d, 0.05)).unwrap();
        let kinds: Vec<_> = tr.events.iter().map(|e| e.kind).filter(|k| *k != EventKind::ModeChange).collect();
        assert_eq!(kinds, [EventKind::Flush, EventKind::End], "{l} x {d}");
        assert_eq!(tr.events[0].to.feature, Feature::Flush(0));
    }
}
