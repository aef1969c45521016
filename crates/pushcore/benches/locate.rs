//! Criterion benchmarks of one `locate` call (the initial-pose observer):
//!
//! * `hex6_mu0.3`: a disk finger pushes a 6-gon with support friction 0.3
//!   (`benchmarks/locate_hex6.json`, 18 guesses);
//! * `ellipse`: an ellipse finger pushes an ellipse on a frictionless plane,
//!   Table 3's setting (`benchmarks/locate_ellipse.json`, 10 guesses);
//!
//! each by shooting on all cores (`parallel`), shooting on one (`serial`),
//! and from a precompiled table (`table`, built once outside the timing at
//! the default resolution, 200 points per edge or 720 on the ellipse), plus
//! the table build itself. The problems are shared with
//! `benchmarks/bench_locate.py`. Run with
//! `cargo bench -p pushcore --bench locate` (about a minute).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use pushcore::locate::table::{locate_with_table, Table};
use pushcore::locate::{locate, Problem};

const HEX6: &str = include_str!("../../../benchmarks/locate_hex6.json");
const ELLIPSE: &str = include_str!("../../../benchmarks/locate_ellipse.json");

fn problem(text: &str, parallel: bool) -> Problem {
    let mut p = Problem::from_json_str(text).expect("a valid locate problem");
    p.options.parallel = parallel;
    p
}

fn bench_locate(c: &mut Criterion) {
    for (name, text) in [("hex6_mu0.3", HEX6), ("ellipse", ELLIPSE)] {
        let par = problem(text, true);
        let ser = problem(text, false);
        let table = Table::build(&par, None).expect("table");
        // Sanity checks, once, outside the timing.
        let a = locate(&par).expect("locate");
        let b = locate(&ser).expect("locate");
        let t = locate_with_table(&par, &table).expect("locate with table");
        assert!(a.success && !a.ambiguous, "{name}: {}", a.message);
        assert_eq!(a, b, "{name}: parallel and serial differ");
        assert!(t.success && (t.candidates[0].s - a.candidates[0].s).abs() < 1e-8, "{name}: table disagrees");
        eprintln!(
            "{name}: shooting {} simulations ({} coarse, {} RHS), table {} simulations ({} RHS), table build {} points",
            a.stats.simulations,
            a.stats.coarse_simulations,
            a.stats.rhs_evaluations,
            t.stats.simulations,
            t.stats.rhs_evaluations,
            table.len()
        );
        let mut g = c.benchmark_group(format!("locate_{name}"));
        g.sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(4));
        g.bench_function("parallel", |bch| bch.iter(|| locate(black_box(&par))));
        g.bench_function("serial", |bch| bch.iter(|| locate(black_box(&ser))));
        g.bench_function("table", |bch| bch.iter(|| locate_with_table(black_box(&par), black_box(&table))));
        g.sample_size(10).measurement_time(Duration::from_secs(8));
        g.bench_function("table_build", |bch| bch.iter(|| Table::build(black_box(&par), None)));
        g.finish();
    }
}

criterion_group!(benches, bench_locate);
criterion_main!(benches);
