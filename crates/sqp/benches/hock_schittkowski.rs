//! Iterations and time per Hock-Schittkowski problem, exact Hessian vs dense BFGS.
//! The problem set is shared with tests/hock_schittkowski.rs. Run with
//! `cargo bench -p ascent-sqp`; the iteration counts are printed first.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use ascent_sqp::{HessianMode, Sqp, SqpOptions, SqpResult};
use common::hs_problems::{hock_schittkowski_problems, HsProblem};
use common::DenseAdNlp;
use criterion::{criterion_group, criterion_main, Criterion};

fn solve(p: &HsProblem, mode: HessianMode) -> SqpResult {
    let mut nlp = DenseAdNlp::new(p.n, p.c_lower.len(), p.functions);
    let structure = nlp.structure(
        p.x_lower.clone(),
        p.x_upper.clone(),
        p.c_lower.clone(),
        p.c_upper.clone(),
    );
    let options = SqpOptions {
        hessian_mode: mode,
        verbosity: 0,
        ..SqpOptions::default()
    };
    Sqp::new(structure, options)
        .expect("valid problem")
        .solve(&mut nlp, &p.x0)
        .expect("valid start")
}

fn hock_schittkowski(c: &mut Criterion) {
    let problems = hock_schittkowski_problems();
    eprintln!(
        "problem  exact: status iterations QP-iterations | bfgs: status iterations QP-iterations"
    );
    for p in &problems {
        let e = solve(p, HessianMode::Exact);
        let b = solve(p, HessianMode::Bfgs);
        let qp = |r: &SqpResult| r.history.iter().map(|h| h.qp_iterations).sum::<u32>();
        eprintln!(
            "{:5}  {:?} {} {} | {:?} {} {}",
            p.name,
            e.status,
            e.iterations,
            qp(&e),
            b.status,
            b.iterations,
            qp(&b)
        );
    }
    for (label, mode) in [("exact", HessianMode::Exact), ("bfgs", HessianMode::Bfgs)] {
        let mut group = c.benchmark_group(format!("hs_{label}"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_millis(600));
        for p in &problems {
            group.bench_function(p.name, |b| b.iter(|| black_box(solve(p, mode))));
        }
        group.finish();
    }
}

criterion_group!(benches, hock_schittkowski);
criterion_main!(benches);
