//! Free runs and two-point contacts on drawn pushes that once failed: a
//! free run that starts with a part at its contact's drift depth, and a
//! two-point contact with no third part that could touch.

use super::*;
use crate::geometry::finger::point_segment_distance;

fn run(v: &str) -> (Scenario, Trajectory) {
    let sc = Scenario::from_json_str(v).unwrap();
    let tr = simulate(&sc).unwrap();
    (sc, tr)
}

/// The deepest any point of the outline lies inside the finger (m; < 0
/// inside), per sample: a disk's by the segment distance; an ellipse's in
/// its normalised frame (a unit disk there), times its smaller semi-axis, a
/// lower bound of the depth in metres.
fn deepest(sc: &Scenario, tr: &Trajectory) -> f64 {
    let ObjectShape::Polygon(p) = &sc.object.shape else { panic!("a polygon") };
    let mut worst = f64::INFINITY;
    for k in 0..tr.len() {
        let pf = Vec2::new(tr.finger_x[k], tr.finger_y[k]);
        let pos = Vec2::new(tr.x[k], tr.y[k]);
        let c: Vec<Vec2> = p.vertices.iter().map(|v| pos + rotate(tr.theta[k], *v) - pf).collect();
        let n = c.len();
        let g = match sc.finger {
            Finger::Disk { radius } => (0..n)
                .map(|i| point_segment_distance(Vec2::zeros(), c[i], c[(i + 1) % n]) - radius)
                .fold(f64::INFINITY, f64::min),
            Finger::Ellipse { a, b, angle } => {
                let unit = |q: Vec2| {
                    let l = rotate(-angle, q);
                    Vec2::new(l.x / a, l.y / b)
                };
                (0..n)
                    .map(|i| (point_segment_distance(Vec2::zeros(), unit(c[i]), unit(c[(i + 1) % n])) - 1.0) * a.min(b))
                    .fold(f64::INFINITY, f64::min)
            }
            Finger::Line { .. } => unreachable!(),
        };
        worst = worst.min(g);
    }
    worst
}

/// An ellipse finger in a non-convex polygon's reflex corner, finger
/// friction 0.5: the second edge's touch, the first lifting off, the
/// contact breaking, all at one instant. The free run starts with the first
/// edge 2e-11 m deep (the second's touch root, re-derived) and separating
/// at 0.06 m/s: it used to "touch" it 7e-13 s later (a zero impulse on a
/// separating contact, then a two-point impact with no consistent Coulomb
/// impulse).
const REFLEX_BREAK: &str = r#"{"finger": {"type": "ellipse", "a": 0.015, "b": 0.014792963462254905, "angle": 0.3956702549285991}, "object": {"type": "polygon", "vertices": [[0.017634917585116476, 0.006414476456279803], [-0.011277676426795667, 0.016602137485540305], [-0.011360594212123867, 0.0018212473211365076], [-0.018750674836606696, -0.004932746195230356], [-0.017764938134068615, -0.00850651181296136], [-0.010125601461234535, -0.008937991662764634], [0.001284967918808776, -0.019988341514462136], [0.013843491247303405, -0.011480127910026866], [0.021820848147646198, -0.0009537304648248411]], "mass": 0.13205636578803315}, "support_friction": 0.3, "contact_friction": 0.5, "gravity": 9.81, "contact": {"vertex": 6, "u": 0.9940044841643259, "theta": -0.24286385666668098}, "finger_velocity": [-0.0353360625623512, 0.14767982234795776], "finger_motion": [{"duration": 0.3990020630624505, "acceleration": [2.1953374346817416, 1.4608292438675852]}, {"duration": 0.1531613124514825, "acceleration": [0.1905717056834633, 0.09714318121487696]}, {"duration": 0.40836518617264855, "acceleration": [0.013242538272787511, -0.009999658648643774]}], "duration": 1.1270270349057063, "sample_rate": 100}"#;

#[test]
fn a_free_run_from_a_two_point_break_does_not_touch_a_separating_part_at_once() {
    let (sc, tr) = run(REFLEX_BREAK);
    assert_eq!(tr.status, 0, "{}", tr.message);
    let kinds: Vec<_> = tr.events.iter().map(|e| (e.kind, e.t)).collect();
    let brk = kinds.iter().find(|e| e.0 == EventKind::ContactBreak).expect("a break").1;
    assert!(
        !kinds.iter().any(|e| e.0 == EventKind::Contact && e.1 - brk < 1e-6),
        "a touch right after the break: {kinds:?}"
    );
    let d = deepest(&sc, &tr);
    assert!(d >= -1e-9, "the outline {d:e} m inside the finger");
}

/// A disk on a corner of a 4-gon with one reflex corner: the second contact
/// leaves no part that could touch as a third (the third clearance is
/// infinite; its event function must still be finite).
const NO_THIRD_PART: &str = r#"{"finger": {"type": "disk", "radius": 0.01254998768684543}, "object": {"type": "polygon", "vertices": [[-0.008001243044154893, 0.0035653091631981894], [-0.003685078407411135, -0.0060973533385583365], [-0.005756848171069615, -0.0058062581234844795], [-0.0005192280391958631, -0.009256025143022286]], "mass": 0.46316056690585933}, "support_friction": 0.1, "contact_friction": 0.5, "gravity": 9.81, "contact": {"vertex": 2, "u": 1.9169796349740498, "theta": 1.9673168200735365}, "finger_velocity": [-0.004372644278133372, 0.000809498608964555], "finger_motion": [{"duration": 0.38109045111624235, "acceleration": [-0.016041517852428803, 0.005588699867874524]}, {"duration": 0.4613143321228761, "acceleration": [-0.1094655471884059, 1.373656953456655]}, {"duration": 0.09365274629318576, "acceleration": [0.12262598447285754, 0.022155788179459714]}], "duration": 0.9687063871658296, "sample_rate": 100}"#;

#[test]
fn a_two_point_contact_without_a_possible_third_part_runs_on() {
    let (sc, tr) = run(NO_THIRD_PART);
    assert_eq!(tr.status, 0, "{}", tr.message);
    assert!(tr.events.iter().any(|e| e.kind == EventKind::SecondContact));
    let d = deepest(&sc, &tr);
    assert!(d >= -1e-9, "the outline {d:e} m inside the finger");
}
