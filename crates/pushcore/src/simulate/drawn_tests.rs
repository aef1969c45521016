//! Free runs and two-point contacts on drawn pushes that once failed: a
//! free run that starts with a part at its contact's drift depth, and a
//! two-point contact with no third part that could touch; an object and a
//! finger with friction stopping together.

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
            Finger::Line { normal } => c.iter().map(|q| normal.dot(q) / normal.norm()).fold(f64::INFINITY, f64::min),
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

/// Pushes from rest that brake the finger to its turn (then push again),
/// finger friction 0.1 to 1, support friction 0.3 to 0.6: the object, held
/// by the finger, stops with it, and the finger then pulls away. The mode
/// flipped to and fro at their common stop (speeds ~1e-9: the friction's
/// direction is undefined at rest) until the push stopped as "the contact
/// mode chatters". A disk and a line finger on polygons, an ellipse finger
/// on an ellipse.
const BRAKE_DISK: &str = r#"{"finger": {"type": "disk", "radius": 0.013620289218205246}, "object": {"type": "polygon", "vertices": [[0.05457463534125438, 5.711009157480341e-05], [0.05193868507211935, 0.010201198548345376], [0.04429015503494048, 0.02803136844466175], [-0.04854823064678504, -0.020512263218297366], [-0.007220131787868183, -0.05292052740268334], [0.018660648196213214, -0.04851150464643723], [0.0394274279241486, -0.03252222526912297], [0.04964457728500569, -0.020272190733612996]], "mass": 0.5817656440567907}, "support_friction": 0.6, "contact_friction": 0.1, "gravity": 9.81, "contact": {"edge": 1, "s": 0.023129958888021992, "u": -0.11482463784671415}, "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 0.1, "acceleration": [-0.08350156097495896, -0.11618102537029318]}, {"duration": 0.023708203149326514, "acceleration": [0.7899037472213968, 1.0990432540960515]}, {"duration": 0.4, "acceleration": [-0.055368460447994816, -0.07703765573857552]}, {"duration": 0.21117600826859506, "acceleration": [-0.06371161783744758, -0.22348095846635135]}, {"duration": 0.3313870990651493, "acceleration": [-0.6563813087288853, -2.1287841712218434]}, {"duration": 0.18660300189713847, "acceleration": [0.06033533674430345, -0.04274303275290495]}], "duration": 1.2705676316897871, "sample_rate": 100}"#;
const BRAKE_LINE: &str = r#"{"finger": {"type": "line", "normal": [-0.8727104345000796, -0.27470023940431987]}, "object": {"type": "polygon", "vertices": [[-0.049412654111884904, -0.0066885829951013045], [0.015143175084018488, -0.049668099323765896], [0.0347591648508436, -0.03688373350268414]], "mass": 0.9985089248672054}, "support_friction": 0.6, "contact_friction": 1.0, "gravity": 9.81, "contact": {"vertex": 0, "u": 0.004591770850117388, "theta": -1.8848473545424058}, "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 0.1, "acceleration": [-0.3089515557197824, -0.05284265436555282]}, {"duration": 0.07847849314417926, "acceleration": [1.2010711314248261, 0.20542957460907085]}, {"duration": 0.4, "acceleration": [-0.7247184613414647, -0.12395486106480914]}, {"duration": 0.1280153913743572, "acceleration": [-0.01958561651436551, -0.08736797302766766]}], "duration": 0.8222755368351512, "sample_rate": 100}"#;
const BRAKE_ELLIPSES: &str = r#"{"finger": {"type": "ellipse", "a": 0.015, "b": 0.011001479939571889, "angle": -2.1574065501015482}, "object": {"type": "ellipse", "a": 0.029006070142216782, "b": 0.012428654218607157, "mass": 0.2}, "support_friction": 0.6, "contact_friction": 0.5, "gravity": 9.81, "contact": {"edge": 0, "s": -1.3754430849177421, "u": 1.3009873388161495}, "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 0.1, "acceleration": [-0.10345949415171084, 0.05949960808804856]}, {"duration": 0.055625724707651925, "acceleration": [0.5269868806737179, -0.3030704250462539]}, {"duration": 0.4, "acceleration": [-0.28235609738558703, 0.16238313625502576]}, {"duration": 0.29417797887769126, "acceleration": [0.4956072419364739, 0.10380303195524414]}], "duration": 0.9807761177585665, "sample_rate": 100}"#;

#[test]
fn an_object_and_a_finger_with_friction_stopping_together_go_on_from_rest() {
    for v in [BRAKE_DISK, BRAKE_LINE, BRAKE_ELLIPSES] {
        let (sc, tr) = run(v);
        assert_eq!(tr.status, 0, "{}", tr.message);
        // The finger's turn: the first time its velocity reverses.
        let brk = tr.events.iter().find(|e| e.kind == EventKind::ContactBreak).expect("a break");
        let motion = crate::mechanics::FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
        let (_, vf, _) = motion.at(brk.t);
        assert!(vf.norm() < 1e-8, "the break at {} with the finger at {:e} m/s", brk.t, vf.norm());
        assert_eq!(brk.state[3..], [0.0; 3], "the object at rest at the break");
        assert!(
            !tr.events.iter().any(|e| e.kind == EventKind::ModeChange && (brk.t - e.t).abs() < 1e-6),
            "mode changes at the stop"
        );
        if matches!(sc.object.shape, ObjectShape::Polygon(_)) {
            let d = deepest(&sc, &tr);
            assert!(d >= -1e-9, "the outline {d:e} m inside the finger");
        }
    }
}

/// A free non-convex pentagon spinning on a frictionless table, caught by a
/// flat pusher: it rocks between corners 3 and 0, the ends of a hull edge
/// across its notch (corner 4 is reflex), each plastic impact smaller,
/// until both touch at once. That landing is their two-point contact (it
/// was a run of ever closer single-corner impacts that stopped the push).
const HULL_EDGE_CATCH: &str = r#"{"finger": {"type": "line", "normal": [0.5996576178903861, 0.7321986434176178]}, "object": {"type": "polygon", "vertices": [[-0.004228980720768018, 0.009165926727526594], [-0.015899723824246575, 0.0071599715622013], [-0.011842031375859562, -0.0005632139420089147], [-0.00974962019511611, -0.00954106721851693], [-0.009531436464186863, -0.00817900593008265]], "mass": 0.3216724276239908}, "support_friction": 0.0, "contact_friction": 0.1, "gravity": 9.81, "contact": {"vertex": 3, "u": -0.007088540066968321, "theta": -1.7797866738365489}, "finger_velocity": [-0.0009285749365980903, -0.0005053088988325292], "finger_motion": [{"duration": 0.1, "acceleration": [-0.8288627976213595, -0.6993888518425619]}, {"duration": 0.06265512117137262, "acceleration": [5.517299268850168, 4.65546000132542]}, {"duration": 0.4, "acceleration": [-1.5727059158810062, -1.3270386702727757]}, {"duration": 0.10683705983007415, "acceleration": [0.08800734665272335, 0.1994458343174239]}], "duration": 0.7977713996088005, "sample_rate": 100}"#;

#[test]
fn a_flat_pusher_catching_two_corners_of_no_edge_lands_on_both() {
    let (sc, tr) = run(HULL_EDGE_CATCH);
    assert_eq!(tr.status, 0, "{}", tr.message);
    let landing =
        tr.events.iter().find(|e| e.kind == EventKind::Contact && e.second.is_some()).expect("a catch on two corners");
    let Some(before) = landing.before else { panic!("an impact") };
    let after = &landing.state[3..];
    // Plastic: the kinetic energy in the finger's frame (the finger is
    // driven) drops, and the object turns no more (both corners on the line).
    let motion = crate::mechanics::FingerMotion::new(sc.finger_velocity, &sc.finger_motion, sc.duration);
    let (_, vf, _) = motion.at(landing.t);
    let rho2 = sc.object.mass.rho * sc.object.mass.rho;
    let ke = |v: &[f64]| (v[0] - vf.x).powi(2) + (v[1] - vf.y).powi(2) + rho2 * v[2] * v[2];
    assert!(ke(after) < ke(&before), "{before:?} -> {after:?}");
    assert!(after[2].abs() < 1e-12, "omega {} after the landing", after[2]);
    let d = deepest(&sc, &tr);
    assert!(d >= -1e-9, "the outline {d:e} m inside the finger");
}

/// A push whose contact breaks at once (the finger pulls from t = 0): the
/// sample at t = 0 is in contact at the break's instant, with no force
/// (a unilateral contact never pulls; it recorded -0.05 N there).
#[test]
fn a_contact_that_breaks_at_once_records_no_pulling_force() {
    let v = serde_json::json!({
        "finger": {"type": "disk", "radius": 0.01},
        "object": {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.05, 0.03], [0.01, 0.05]], "mass": 0.1},
        "support_friction": 0.3,
        "contact_friction": 0.3,
        "contact": {"edge": 0, "s": 0.004, "u": std::f64::consts::FRAC_PI_2},
        "finger_motion": [{"duration": 0.2, "acceleration": [0.0, -0.5]}],
        "duration": 0.2,
        "sample_rate": 100
    });
    let (_, tr) = run(&v.to_string());
    assert_eq!(tr.status, 0, "{}", tr.message);
    assert_eq!(tr.events[0].kind, EventKind::ContactBreak);
    assert_eq!(tr.events[0].t, 0.0);
    assert_eq!((tr.normal_force[0], tr.tangential_force[0]), (0.0, 0.0));
    assert!(tr.normal_force.iter().all(|&f| f >= 0.0));
}
