//! Criterion benchmarks of one push: a disk finger (r = 1 cm) pushes a 7-gon
//! (about 6.5 x 5.6 cm) from rest for 0.8 s with support friction 0.3
//! (`benchmarks/push7.json`, shared with `benchmarks/bench_simulate.py`).
//!
//! * `default`: the default integrator (`scenario::default_method()`: DOPRI5,
//!   rtol 1e-9, atol 1e-12 at the time of writing; printed when the bench runs);
//! * `dopri5_1e-10`: DOPRI5 with rtol 1e-10, atol 1e-13, for comparison;
//! * `rk4_dt0.01`: the paper's fixed-step RK4 with dt = 0.01 s;
//! * `general/{default,rk4_dt0.01}`: those two through the general system (7)-(10)
//!   (`"dynamics": "general"`) instead of the disk-polygon closed forms (24);
//! * `rolling/default`, `sliding/default`: the push with finger friction,
//!   `contact_friction` 0.5 (rolls throughout, fast path (42)) and 0.005
//!   (slides 99% of the time, two mode changes, general path);
//! * `batch200/{serial,parallel}`: `batch::simulate_serial` and
//!   `batch::simulate_many` (rayon, all cores) on 200 variations of the push
//!   (s and the finger acceleration varied a little), default accuracy: the
//!   parallel speed-up without any Python in the way.
//!
//! Each measurement is a whole `simulate` call (set-up, the initial-motion
//! solve from rest, the integration, 81 samples); the scenario is parsed once,
//! outside the timing. Run with `cargo bench -p pushcore --bench simulate`;
//! the whole bench takes about a minute.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pushcore::batch::{simulate_many, simulate_serial};
use pushcore::scenario::Scenario;
use pushcore::simulate::simulate;

const PUSH7: &str = include_str!("../../../benchmarks/push7.json");

/// The benchmark scenario with extra top-level keys (`"integrator"`,
/// `"dynamics"`) spliced in.
fn scenario(extra: &str) -> Scenario {
    let mut v: serde_json::Value = serde_json::from_str(PUSH7).expect("benchmarks/push7.json is valid JSON");
    let extra: serde_json::Value = serde_json::from_str(extra).expect("valid JSON");
    for (k, x) in extra.as_object().expect("an object") {
        v[k] = x.clone();
    }
    Scenario::from_json_str(&v.to_string()).expect("a valid scenario")
}

fn bench_push(c: &mut Criterion) {
    let cases = [
        ("default", r#"{}"#),
        ("dopri5_1e-10", r#"{"integrator": {"method": "dopri5", "rtol": 1e-10, "atol": 1e-13}}"#),
        ("rk4_dt0.01", r#"{"integrator": {"method": "rk4", "dt": 0.01}}"#),
        ("general/default", r#"{"dynamics": "general"}"#),
        ("general/rk4_dt0.01", r#"{"dynamics": "general", "integrator": {"method": "rk4", "dt": 0.01}}"#),
        ("rolling/default", r#"{"contact_friction": 0.5}"#),
        ("sliding/default", r#"{"contact_friction": 0.005}"#),
    ];
    eprintln!("default integrator: {:?}", pushcore::scenario::default_method());
    let mut g = c.benchmark_group("push7_0.8s");
    g.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(1));
    for (name, extra) in cases {
        let sc = scenario(extra);
        // Sanity check, once, outside the timing: the push runs to its end.
        let tr = simulate(&sc).expect("simulate");
        assert_eq!(tr.status, 0, "{name}: {}", tr.message);
        eprintln!(
            "push7_0.8s/{name}: n_rhs = {}, n_steps = {}, n_rejected = {}, u(0.8) = {:.12}, s(0.8) = {:.12e}",
            tr.stats.n_rhs,
            tr.stats.n_steps,
            tr.stats.n_rejected,
            tr.u.last().unwrap(),
            tr.s.last().unwrap()
        );
        g.bench_function(name, |b| b.iter(|| simulate(black_box(&sc)).unwrap()));
    }
    g.finish();
}

/// 200 variations of the push: `s` in [2, 4] mm and the finger acceleration
/// in [0.22, 0.28] m/s^2, on a fixed low-discrepancy grid (no rand crate).
fn batch_scenarios(n: usize) -> Vec<Scenario> {
    (0..n)
        .map(|i| {
            let f1 = ((i as f64 + 0.5) * 0.618_033_988_749_895).fract();
            let f2 = ((i as f64 + 0.5) * 0.754_877_666_246_693).fract();
            let extra = format!(
                r#"{{"contact": {{"edge": 5, "s": {}, "u": 1.5707963267948966}},
                    "finger_motion": [{{"duration": 0.8, "acceleration": [0.0, {}]}}]}}"#,
                0.002 + 0.002 * f1,
                0.22 + 0.06 * f2
            );
            scenario(&extra)
        })
        .collect()
}

fn bench_batch(c: &mut Criterion) {
    const N: usize = 200;
    let scs = batch_scenarios(N);
    let ok = simulate_serial(&scs).iter().filter(|r| matches!(r, Ok(t) if t.status == 0)).count();
    eprintln!("batch{N}: {ok} of {N} pushes reach their duration; rayon threads: {}", rayon::current_num_threads());
    let mut g = c.benchmark_group(format!("batch{N}"));
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(4));
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("serial", |b| b.iter(|| simulate_serial(black_box(&scs))));
    g.bench_function("parallel", |b| b.iter(|| simulate_many(black_box(&scs))));
    g.finish();
}

criterion_group!(benches, bench_push, bench_batch);
criterion_main!(benches);
