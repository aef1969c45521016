//! A disk finger pushes a 7-gon from rest: parse a JSON scenario, simulate,
//! print a few samples and the events.
//!
//! Run with `cargo run -p pushcore --example push`.

use pushcore::scenario::Scenario;
use pushcore::simulate::simulate;

/// A disk finger (r = 1 cm) pushes a 7-gon (about 6.5 x 5.6 cm, 100 g) on a
/// table with support friction 0.3; the finger contact has a little
/// friction (0.005), so the contact slides, rolls for a moment (about 15 ms)
/// and slides again.
const SCENARIO: &str = r#"{
    "finger": {"type": "disk", "radius": 0.01},
    "object": {
        "type": "polygon",
        "vertices": [[0.0294, 0.00596], [0.0155, 0.03026], [-0.01153, 0.02552], [-0.03489, 0.00886],
                     [-0.0239, -0.01813], [-0.00063, -0.02599], [0.02529, -0.0212]],
        "mass": 0.1
    },
    "support_friction": 0.3,
    "contact_friction": 0.005,
    "contact": {"edge": 5, "s": 0.003, "u": 1.5707963267948966},
    "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.25]}],
    "sample_rate": 100
}"#;

fn main() -> Result<(), pushcore::Error> {
    let sc = Scenario::from_json_str(SCENARIO)?;
    let tr = simulate(&sc)?;
    println!("{} (status {}), {} samples", tr.message, tr.status, tr.len());
    println!(
        "{:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}  mode",
        "t [s]", "u [rad]", "s [m]", "x [m]", "y [m]", "theta", "N [N]"
    );
    for i in (0..tr.len()).step_by(10) {
        println!(
            "{:6.2} {:9.5} {:9.5} {:9.5} {:9.5} {:9.5} {:8.4}  {}",
            tr.t[i],
            tr.u[i],
            tr.s[i],
            tr.x[i],
            tr.y[i],
            tr.theta[i],
            tr.normal_force[i],
            tr.mode[i].as_str()
        );
    }
    println!("events:");
    for e in &tr.events {
        let mode = e.mode.map(|m| format!(" -> {}", m.as_str())).unwrap_or_default();
        println!("  t = {:.6} s  {}{}  (u = {:.5}, s = {:.5})", e.t, e.kind.as_str(), mode, e.u, e.s);
    }
    for w in &tr.warnings {
        println!("warning: {w}");
    }
    println!(
        "{} steps ({} rejected), {} right-hand-side evaluations, pose drift {:.1e} m",
        tr.stats.n_steps, tr.stats.n_rejected, tr.stats.n_rhs, tr.stats.max_drift
    );
    Ok(())
}
