//! Criterion bench `plant_step`: nanoseconds per RK4 step of the full plant
//! (paper-uav, all aerodynamics on) from a trimmed 40 m/s state with a small
//! manoeuvring input. Goal (issue 2): ≤ 300 ns per step.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use quatvo_dynamics::{AircraftModel, AircraftParams, Controls, Plant, trim};
use std::hint::black_box;

fn plant_step(c: &mut Criterion) {
    let model = AircraftModel::new(AircraftParams::builtin("paper-uav").unwrap());
    let t = trim(&model, 40.0, 0.0).unwrap();
    let x0 = t.state(DVec3::new(0.0, 0.0, -100.0), 0.0);
    let cmd = Controls {
        thrust_n: t.controls.thrust_n,
        surfaces_rad: t.controls.surfaces_rad + DVec3::new(0.01, -0.005, 0.003),
    };
    let mut plant = Plant::new(model, x0);
    let mut group = c.benchmark_group("plant_step");
    group.bench_function("rk4_step_1ms", |b| {
        b.iter(|| {
            // Restart from trim now and then so the state stays in the envelope.
            if plant.state.p_n.x > 2000.0 {
                plant.state = x0;
            }
            black_box(plant.step(black_box(cmd), 1e-3).unwrap())
        })
    });
    group.finish();
}

criterion_group!(benches, plant_step);
criterion_main!(benches);
