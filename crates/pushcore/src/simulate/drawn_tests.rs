//! Free runs and two-point contacts on drawn pushes that once failed: a
//! free run that starts with a part at its contact's drift depth, and a
//! two-point contact with no third part that could touch; an object and a
//! finger with friction stopping together (on one contact and on two); a
//! disk with friction bouncing in a reflex corner until it wedges; a
//! Painleve corner that lets go; a grazing lift-off.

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

/// A disk finger (friction 1.0) in a reflex corner of a 4-gon (between
/// edges 2 and 3) bounces between the two edges: each touch is a plastic
/// impact that sticks the edge it lands on while the other lets go, ever
/// smaller. Its landing below the settle speed was normal at both edges
/// and left a slip of 1e-7 m/s, which no pair of modes carried on: one edge
/// let go, the other slid to rest, rolled, and the bouncing started again
/// until the push stopped ("hands over back and forth"). The bouncing's
/// limit sticks both: the object then moves with the finger (wedged).
const NOTCH_BOUNCE: &str = r#"{"finger": {"type": "disk", "radius": 0.02567933610696222}, "object": {"type": "polygon", "vertices": [[0.010986903783035955, 0.010229906810684058], [-0.020353224359902777, 0.0002939887883169096], [0.006010502664050027, -0.013849372884483277], [0.0060562043196253496, -0.004929311053466001]], "mass": 0.2793884112414323}, "support_friction": 0.3, "contact_friction": 1.0, "gravity": 9.81, "contact": {"edge": 3, "s": 0.006074741966580021, "u": 0.5008178176962117}, "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 0.1, "acceleration": [0.09822997812955016, 0.030064459792763325]}, {"duration": 0.02956458100780336, "acceleration": [-0.5091402674766797, -0.15582846898572858]}, {"duration": 0.4, "acceleration": [0.29027230521179126, 0.08884131112686615]}, {"duration": 0.22177360544106628, "acceleration": [0.2655473133110656, -0.3070981761116011]}, {"duration": 0.08053425006854092, "acceleration": [0.13611784411385672, -0.357054487305767]}], "duration": 1.028653365811962, "sample_rate": 100}"#;

/// The finger's velocity at `t` (independent of the simulator's pieces).
fn finger_velocity(sc: &Scenario, t: f64) -> Vec2 {
    let mut v = sc.finger_velocity;
    let mut t0 = 0.0;
    for p in &sc.finger_motion {
        v += p.acceleration * (t - t0).clamp(0.0, p.duration);
        t0 += p.duration;
    }
    v
}

/// Every impact dissipates the kinetic energy in the finger's frame (the
/// finger is driven), and its summed impulse pushes and lies in the cone
/// (a landing below the settle speed, 1e-7 m/s, may move it by up to the
/// mass times that, at both contacts).
fn check_impacts(sc: &Scenario, tr: &Trajectory) {
    let (m, rho2) = (sc.object.mass.mass, sc.object.mass.rho * sc.object.mass.rho);
    for e in tr.events.iter().filter(|e| e.before.is_some()) {
        let (b, a, vf) = (e.before.unwrap(), &e.state[3..], finger_velocity(sc, e.t));
        let ke = |v: &[f64]| (v[0] - vf.x).powi(2) + (v[1] - vf.y).powi(2) + rho2 * v[2] * v[2];
        assert!(ke(a) <= ke(&b) * (1.0 + 1e-12), "{}: {b:?} -> {a:?}", e.t);
        let p = e.impulse.unwrap();
        let land = m * FLUSH_SETTLE_SPEED * (1.0 + sc.contact_friction);
        assert!(p.normal >= -1e-12, "{}: {p:?}", e.t);
        assert!(p.tangential.abs() <= sc.contact_friction * p.normal + 1e-12 + land, "{}: {p:?}", e.t);
    }
}

#[test]
fn a_disk_bouncing_in_a_reflex_corner_with_finger_friction_lands_wedged() {
    let (sc, tr) = run(NOTCH_BOUNCE);
    assert_eq!(tr.status, 0, "{}", tr.message);
    use EventKind::*;
    // The bouncing: second contacts with a lift-off of the other edge at
    // the same instant, then one without (the landing on both).
    let k = tr
        .events
        .iter()
        .position(|e| e.kind == SecondContact && tr.events.iter().all(|o| o.kind != LiftOff || o.t != e.t));
    let land = &tr.events[k.expect("a landing on both edges")];
    let bounces = tr.events[..k.unwrap()].iter().filter(|e| e.kind == SecondContact).count();
    assert!(bounces >= 20, "{bounces} bounces");
    // Both stick: the object takes the finger's velocity, without turning.
    let vf = finger_velocity(&sc, land.t);
    let (dv, w) = (Vec2::new(land.state[3], land.state[4]) - vf, land.state[5]);
    assert!(dv.norm() <= 1e-15 && w == 0.0, "at {}: {dv:?} {w}", land.t);
    // The wedge holds (both rolling, the forces in both cones) until it
    // ends in a mode change, then both slide and edge 2 lets go.
    let next = &tr.events[k.unwrap() + 1];
    assert_eq!((next.kind, next.mode), (ModeChange, Some(Mode::Sliding)));
    let mu = sc.contact_friction;
    let mut wedged = 0;
    for i in 0..tr.len() {
        if tr.t[i] > land.t && tr.t[i] < next.t {
            assert_eq!((tr.mode[i], tr.second_mode[i]), (Mode::Rolling, Mode::Rolling), "sample {i}");
            let v = finger_velocity(&sc, tr.t[i]);
            assert!((tr.vx[i] - v.x).abs() < 1e-12 && (tr.vy[i] - v.y).abs() < 1e-12 && tr.omega[i].abs() < 1e-9);
            assert!(tr.normal_force[i] > 0.0 && tr.second_normal_force[i] > 0.0);
            assert!(tr.tangential_force[i].abs() <= mu * tr.normal_force[i] + 1e-12);
            wedged += 1;
        }
    }
    assert!(wedged > 10, "{wedged} wedged samples");
    check_impacts(&sc, &tr);
    let d = deepest(&sc, &tr);
    assert!(d >= -1e-9, "the outline {d:e} m inside the finger");
}

/// An ellipse finger (friction 0.1) in a 9-gon's reflex corner (between
/// edges 6 and 7): the object bounces between the edges, lands on both
/// sliding, and is pushed on by the finger until the finger, braking,
/// stops; the object stops with it (the two-point contact's one degree of
/// freedom, and both slips, reach zero at the finger's stop) and the
/// finger then pulls away. Both slips zero at speeds of 1e-9 m/s, where
/// support friction's direction is undefined, left no consistent modes:
/// the push stopped ("the contact mode chatters").
const NOTCH_STOP: &str = r#"{"finger": {"type": "ellipse", "a": 0.015, "b": 0.005132723839004544, "angle": 1.3705807639892083}, "object": {"type": "polygon", "vertices": [[0.023072226842234422, 0.005292947671385374], [0.015244821176686246, 0.016846063937027315], [0.01584919747610046, 0.043427466131313076], [0.00017034943200318974, 0.024870085566580213], [-0.016764369642520652, 0.023367376957247065], [-0.03795539866522078, -0.028473666515851495], [0.00501136202574128, -0.03449596773056055], [0.006405679232556049, -0.018801379206951473], [0.024894330678000495, -0.006137997605643196]], "mass": 0.6949507068412322}, "support_friction": 0.1, "contact_friction": 0.1, "gravity": 9.81, "contact": {"edge": 6, "s": -0.01857345863233839, "u": 1.5796279694355952}, "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 0.1, "acceleration": [0.0873053777526611, -0.10288421241603063]}, {"duration": 0.053596450730479805, "acceleration": [-0.6943198582041227, 0.8182147951815474]}, {"duration": 0.4, "acceleration": [0.09480365971028776, -0.11172049322188553]}], "duration": 0.8000239856533591, "sample_rate": 100}"#;

#[test]
fn an_object_on_two_contacts_and_a_finger_stopping_together_go_on_from_rest() {
    let (sc, tr) = run(NOTCH_STOP);
    assert_eq!(tr.status, 0, "{}", tr.message);
    // The finger's three pieces accelerate along one line: it stops where
    // its velocity along that line reverses (the brake's, then the last
    // piece's).
    let a = sc.finger_motion[0].acceleration.normalize();
    let (mut t0, mut v, mut stops) = (0.0, sc.finger_velocity.dot(&a), vec![]);
    for p in &sc.finger_motion {
        let ap = p.acceleration.dot(&a);
        assert!(cross(a, p.acceleration).abs() < 1e-12 * p.acceleration.norm());
        if v * (v + ap * p.duration) < 0.0 {
            stops.push(t0 - v / ap);
        }
        (t0, v) = (t0 + p.duration, v + ap * p.duration);
    }
    let brk = tr.events.iter().find(|e| e.kind == EventKind::ContactBreak && e.t > 0.0).expect("a break");
    assert!(brk.second.is_some(), "both contacts let go");
    assert_eq!(stops.len(), 2);
    assert!((brk.t - stops[1]).abs() < 1e-8, "the break at {} s, the finger's stop at {} s", brk.t, stops[1]);
    assert_eq!(brk.state[3..], [0.0; 3], "the object at rest at the break");
    // At rest, the finger then accelerates away from both contacts (its
    // acceleration along each finger normal into the object is negative).
    let setup = Setup::new(&sc).unwrap();
    let mut y = [0.0; NSTATE];
    (y[U], y[S]) = (sc.finger.param_from_u(brk.u), brk.s);
    (y[X], y[Y], y[THETA]) = (brk.state[0], brk.state[1], brk.state[2]);
    let (f, sec) = (brk.from.feature, brk.second.unwrap().feature);
    let (_, _, af) = setup.motion.at(brk.t + 1e-9);
    for c in [setup.primary_geo(f, &y), setup.second_geo(f, sec, &y)] {
        assert!(c.fl.outward_normal().dot(&af) < 0.0, "{:?} pulls", c.fl.outward_normal());
    }
    // The object stays where it stopped.
    for i in (0..tr.len()).filter(|&i| tr.t[i] > brk.t) {
        assert_eq!([tr.vx[i], tr.vy[i], tr.omega[i]], [0.0; 3]);
        assert_eq!([tr.x[i], tr.y[i], tr.theta[i]], brk.state[..3]);
    }
    check_impacts(&sc, &tr);
    let d = deepest(&sc, &tr);
    assert!(d >= -1e-9, "the outline {d:e} m inside the finger");
}

/// Finger friction 1.0 on a corner (a line finger; a disk): rolling leaves
/// its cone and the sliding it would take has a negative normal-force
/// coefficient (-0.254, -0.054: Painleve). Without a contact force the
/// object moves away from the finger, so letting go is the consistent
/// motion: the contact breaks there (it stopped with "the contact mode
/// chatters"), with no run of mode changes reported at that instant.
const PAINLEVE_LINE: &str = r#"{"finger": {"type": "line", "normal": [0.8741931504347584, -0.9459727978376173]}, "object": {"type": "polygon", "vertices": [[0.04867443279480264, 0.009833673500079819], [0.026599472950967734, 0.021637472724003865], [-0.002626748624293215, 0.038208553943580595], [0.03425757972392376, -0.022829045370426602]], "mass": 0.9634183735786384}, "support_friction": 0.6, "contact_friction": 1.0, "gravity": 9.81, "contact": {"vertex": 2, "u": 0.006420977854245349, "theta": 0.273895915609343}, "finger_velocity": [0.08358760349863995, 0.09950659371154834], "finger_motion": [{"duration": 0.13350320879872235, "acceleration": [0.33135740968202304, 0.11187186352738923]}, {"duration": 0.13017976685319824, "acceleration": [-0.0058389655570691736, -0.01698019992805903]}], "duration": 0.320372783045881, "sample_rate": 100}"#;
const PAINLEVE_DISK: &str = r#"{"finger": {"type": "disk", "radius": 0.013206730676549136}, "object": {"type": "polygon", "vertices": [[-0.0016988132887331526, -0.015237741601372234], [0.013804862511524244, -0.02469550506315158], [0.0372641759727431, -0.015655201481713742]], "mass": 0.07429611452407862}, "support_friction": 0.6, "contact_friction": 1.0, "gravity": 9.81, "contact": {"vertex": 2, "u": -0.8026216160076491, "theta": 1.8167926225813495}, "finger_velocity": [0.016138453971485025, -0.007970499781914187], "finger_motion": [{"duration": 0.1, "acceleration": [-0.24739231433152567, -0.026273355638188788]}, {"duration": 0.0782681830030387, "acceleration": [0.8958130782610859, 0.09513640572905589]}, {"duration": 0.4, "acceleration": [-0.5705866130017775, -0.060596971439039304]}, {"duration": 0.12748123241307785, "acceleration": [4.796495369564368, 1.096905297686468]}, {"duration": 0.0916576390983791, "acceleration": [0.009687011386593258, 0.0043764566886215234]}], "duration": 0.8575200339060585, "sample_rate": 100}"#;

#[test]
fn a_painleve_corner_whose_object_would_move_away_lets_go() {
    for (json, t_break) in [(PAINLEVE_LINE, 0.006939), (PAINLEVE_DISK, 0.311779)] {
        let (sc, tr) = run(json);
        assert_eq!(tr.status, 0, "{}", tr.message);
        let k = tr.events.iter().position(|e| (e.t - t_break).abs() < 1e-6).expect("an event at the stop");
        assert_eq!(tr.events[k].kind, EventKind::ContactBreak);
        assert!(k == 0 || tr.events[k - 1].t < t_break - 1e-6, "{:?}", tr.events[k - 1].kind);
        assert!(deepest(&sc, &tr) >= -1e-9);
        // After the break the gap opens.
        let i = tr.t.iter().position(|&t| t > t_break).unwrap();
        assert_eq!(tr.feature[i], Feature::None);
        if let Finger::Line { normal } = sc.finger {
            let ObjectShape::Polygon(p) = &sc.object.shape else { panic!("a polygon") };
            let gap = |k: usize| {
                let d = Vec2::new(tr.x[k] - tr.finger_x[k], tr.y[k] - tr.finger_y[k]);
                p.vertices
                    .iter()
                    .map(|v| normal.dot(&(d + rotate(tr.theta[k], *v))) / normal.norm())
                    .fold(f64::INFINITY, f64::min)
            };
            assert!(gap(i) > 0.0 && gap(i + 1) > gap(i), "{} {}", gap(i), gap(i + 1));
        }
    }
}

/// An ellipse finger, finger friction 0.1, in a reflex corner (edges 4 and
/// 3) as the finger turns: with both sliding, edge 3's force passes zero
/// (-7e-8 N/kg) and it lifts off with its gap opening at some 1e-8 m/s^2.
/// Its clearance's roundoff made it touch again at the next step, let go,
/// touch, until "the contact hands over back and forth"; now it counts as
/// touching from 1e-12 of the finger's size (LIFT_SLACK) and the contact on
/// edge 4 breaks 2.7 us later, the finger pulling away.
const GRAZING_LIFT: &str = r#"{"finger": {"type": "ellipse", "a": 0.015, "b": 0.009296978445652667, "angle": -0.779391156330973}, "object": {"type": "polygon", "vertices": [[0.02004825829478319, 0.004264579164237598], [0.0037073686520262194, 0.010858978665866287], [-0.002162441330419236, 0.008089694277087098], [-0.006765146966534655, 0.006852562961559263], [-0.00640446297907305, 0.0029598907169068062], [-0.010516594453691502, -0.001728510273792193], [-0.017037536976779948, -0.010324974829569901], [0.0007641449108369943, -0.020542374380404776], [0.0149038262267305, -0.00861987401284149], [0.011363597318300498, -0.011490529469235443]], "mass": 0.713701410205468}, "support_friction": 0.3, "contact_friction": 0.1, "contact": {"edge": 4, "s": 0.004343719805021067, "u": -1.2745373459087252}, "finger_velocity": [0.0, 0.0], "finger_motion": [{"duration": 0.1, "acceleration": [0.18102577245576346, -0.3284231561938742]}, {"duration": 0.06084030819346953, "acceleration": [-1.0520716528496834, 1.9087044241473046]}, {"duration": 0.4, "acceleration": [0.4709238921927865, -0.8543662535059914]}, {"duration": 0.35508167775239846, "acceleration": [-0.053308352617332334, -0.041636875505084325]}], "duration": 1.208249680106906, "sample_rate": 100}"#;

#[test]
fn a_grazing_lift_off_does_not_touch_again_on_roundoff() {
    let (sc, tr) = run(GRAZING_LIFT);
    assert_eq!(tr.status, 0, "{}", tr.message);
    assert!(deepest(&sc, &tr) >= -1e-9);
    let k = tr.events.iter().position(|e| e.kind == EventKind::LiftOff && (e.t - 0.117203932).abs() < 1e-8).unwrap();
    let next = &tr.events[k + 1];
    assert_eq!(next.kind, EventKind::ContactBreak);
    assert!(next.t - tr.events[k].t > 1e-6, "{}", next.t - tr.events[k].t);
}
