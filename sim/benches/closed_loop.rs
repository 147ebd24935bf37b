//! Criterion benchmarks of the in-process closed loop: one tick (reference + plant sensor +
//! controller step + plant RK4 step) and a whole Exp. 1 (45 s, metrics recorded), the unit
//! of work of the PSO tuner. Run: `cargo bench -p sim --bench closed_loop`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use sim::closed_loop::{ClosedLoop, Samples};
use std::hint::black_box;

fn exp(name: &str) -> scenario::Scenario {
    sim::scenarios::built_in(name).unwrap().unwrap()
}

fn one_tick(c: &mut Criterion) {
    for name in ["exp1", "exp4"] {
        let s = exp(name);
        // a loop 15 s into the flight, so every axis is engaged
        let mut lp = ClosedLoop::new(&s, s.gains);
        let mut samples = Samples::default();
        for _ in 0..15_000 {
            lp.sense_and_control(&mut samples);
            lp.actuate(&samples);
        }
        c.bench_function(&format!("tick/{name}"), |b| {
            b.iter_batched_ref(
                || (lp.plant.clone(), lp.controller.clone()),
                |(plant, controller)| {
                    let mut samples = Samples::default();
                    lp.reference.fill(plant.tick(), &mut samples.reference);
                    plant.sense(&mut samples.sensor);
                    plant.truth(&mut samples.truth);
                    controller.step(&samples.sensor, &samples.reference, &mut samples.command);
                    plant.step(Some((&samples.command, 0)));
                    black_box(&samples);
                },
                BatchSize::SmallInput,
            )
        });
    }
}

fn whole_experiment(c: &mut Criterion) {
    let mut group = c.benchmark_group("experiment");
    group.sample_size(20);
    for name in ["exp1", "exp3"] {
        let s = exp(name);
        group.bench_function(name, |b| b.iter(|| black_box(sim::evaluate(&s))));
    }
    group.finish();
}

criterion_group!(benches, one_tick, whole_experiment);
criterion_main!(benches);
