//! Criterion bench `avoidance`: one full avoidance-velocity computation of
//! quatvo (cone, s-frame, four planes: classification, blocked arcs and the
//! Fig. 5 choice in each, then plane selection) for an encounter like the
//! paper's, beside dodgy_3d's ORCA avoiding velocity for the same encounter
//! with 1 and with 10 neighbours (f32, its own glam, converted at the edge).
//! Goal (issue 3): quatvo ≤ 1 µs per call. Beside them (issue 9), `avoid`
//! against 1, 10 and 50 intruders and ORCA with as many neighbours.
//! Issue 22: `avoid` against 1 intruder whose protected volume is a
//! cylinder (the exact VO, `VolumeVo`): the NMAC cylinder, and DO-365 well
//! clear with its τ_mod for the same encounter 40 s out. Goal: within 12×
//! ORCA at 1 intruder. D58: the NMAC case again with a floor in the
//! decision, 60 m below the UAV within 25 s.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use quatvo_geometry::{
    AvoidConfig, Floor, Intruder, Ownship, PAPER_PLANES_RAD, ProtectedCylinder, SFrame, VoCone,
    VolumeVo, avoid, select_avoidance,
};
use std::borrow::Cow;
use std::hint::black_box;

struct Encounter {
    p_uav: DVec3,
    v_uav: DVec3,
    p_obs: DVec3,
    v_obs: DVec3,
    r_ps: f64,
}

/// The UAV flies towards [2000, 1000, 1000] at 40 m/s; the obstacle crosses
/// at 40 m/s westward (Table 1's v_OBS) and would pass 20 m from the UAV in
/// 10 s.
fn encounter() -> Encounter {
    let p_uav = DVec3::new(600.0, 300.0, 200.0);
    let v_uav = DVec3::new(2.0, 1.0, 1.0).normalize() * 40.0;
    let v_obs = DVec3::new(0.0, -40.0, 0.0);
    let p_obs = p_uav + (v_uav - v_obs) * 10.0 + DVec3::new(0.0, 0.0, 20.0);
    Encounter {
        p_uav,
        v_uav,
        p_obs,
        v_obs,
        r_ps: 100.0,
    }
}

fn quatvo_call(e: &Encounter) -> DVec3 {
    let cone = VoCone::new(e.p_uav, e.p_obs, e.v_obs, e.r_ps).unwrap();
    let frame = SFrame::from_velocity(e.v_uav).unwrap();
    select_avoidance(
        &cone,
        &frame,
        e.v_uav,
        &PAPER_PLANES_RAD,
        core::f64::consts::FRAC_PI_2,
    )
    .unwrap()
    .solution
    .velocity_n
}

fn f32v(v: DVec3) -> dodgy_3d::Vec3 {
    dodgy_3d::Vec3::new(v.x as f32, v.y as f32, v.z as f32)
}

fn dodgy_agents(e: &Encounter, n: usize) -> (dodgy_3d::Agent, Vec<dodgy_3d::Agent>) {
    let me = dodgy_3d::Agent {
        position: f32v(e.p_uav),
        velocity: f32v(e.v_uav),
        radius: (e.r_ps * 0.5) as f32,
        avoidance_responsibility: 1.0,
    };
    let mut others = vec![dodgy_3d::Agent {
        position: f32v(e.p_obs),
        velocity: f32v(e.v_obs),
        radius: (e.r_ps * 0.5) as f32,
        avoidance_responsibility: 0.0,
    }];
    for i in 1..n {
        let a = i as f64 * 0.7;
        let p = e.p_uav
            + DVec3::new(a.cos(), a.sin(), 0.3 * (i as f64 - 5.0) / 5.0)
                * (300.0 + 40.0 * i as f64);
        others.push(dodgy_3d::Agent {
            position: f32v(p),
            velocity: f32v(DVec3::new(-a.sin(), a.cos(), 0.0) * 20.0),
            radius: (e.r_ps * 0.5) as f32,
            avoidance_responsibility: 0.0,
        });
    }
    (me, others)
}

/// The same scene as [`dodgy_agents`], as `avoid`'s intruders.
fn intruders(e: &Encounter, n: usize) -> Vec<Intruder> {
    let (_, others) = dodgy_agents(e, n);
    others
        .iter()
        .map(|a| Intruder {
            p_n: DVec3::new(
                a.position.x.into(),
                a.position.y.into(),
                a.position.z.into(),
            ),
            v_n: DVec3::new(
                a.velocity.x.into(),
                a.velocity.y.into(),
                a.velocity.z.into(),
            ),
            protected_radius_m: e.r_ps,
            volume: None,
        })
        .collect()
}

/// The NMAC cylinder (500 ft and 100 ft of separation: its radius and half-height).
const NMAC: ProtectedCylinder = ProtectedCylinder {
    radius_m: 152.4,
    half_height_m: 30.48,
    tau_mod_s: 0.0,
};

/// DO-365 Phase I well clear (4,000 ft, 450 ft, τ_mod 35 s).
const WELL_CLEAR: ProtectedCylinder = ProtectedCylinder {
    radius_m: 1219.2,
    half_height_m: 137.16,
    tau_mod_s: 35.0,
};

/// [`encounter`] with its intruder `t_s` before the CPA, keeping `volume`
/// as well as the sphere; the UAV's velocity is in the volume's VO.
fn with_volume(e: &Encounter, volume: ProtectedCylinder, t_s: f64) -> (Ownship, Vec<Intruder>) {
    let p_obs = e.p_uav + (e.v_uav - e.v_obs) * t_s + DVec3::new(0.0, 0.0, 20.0);
    let vo = VolumeVo::new(e.p_uav, p_obs, e.v_obs, volume).unwrap();
    assert!(vo.first_violation_s(e.v_uav).is_some());
    let intruder = Intruder {
        volume: Some(volume),
        ..Intruder::sphere(p_obs, e.v_obs, e.r_ps)
    };
    (Ownship::new(e.p_uav, e.v_uav).unwrap(), vec![intruder])
}

fn avoidance(c: &mut Criterion) {
    let e = encounter();
    assert!(
        VoCone::new(e.p_uav, e.p_obs, e.v_obs, e.r_ps)
            .unwrap()
            .contains(e.v_uav)
    );
    {
        let cone = VoCone::new(e.p_uav, e.p_obs, e.v_obs, e.r_ps).unwrap();
        let frame = SFrame::from_velocity(e.v_uav).unwrap();
        let sel = select_avoidance(
            &cone,
            &frame,
            e.v_uav,
            &PAPER_PLANES_RAD,
            core::f64::consts::FRAC_PI_2,
        )
        .unwrap();
        eprintln!(
            "encounter: {:?} plane, delta = {:.1} deg, alpha = {:.2} deg, {:?}, {} configured planes feasible",
            sel.source,
            sel.solution.delta_rad.to_degrees(),
            sel.solution.alpha_rad.to_degrees(),
            sel.solution.case,
            sel.feasible_configured
        );
    }
    let mut group = c.benchmark_group("avoidance");
    group.bench_function("quatvo_1_obstacle_4_planes", |b| {
        b.iter(|| quatvo_call(black_box(&e)))
    });
    let own = Ownship::new(e.p_uav, e.v_uav).unwrap();
    for n in [1usize, 10, 50] {
        let list = intruders(&e, n);
        group.bench_function(format!("quatvo_avoid_{n}_intruders"), |b| {
            b.iter(|| avoid(black_box(&own), black_box(&list), &AvoidConfig::default()).unwrap())
        });
    }
    for (name, volume, t_s) in [
        ("nmac_cylinder", NMAC, 10.0),
        ("well_clear_cylinder", WELL_CLEAR, 40.0),
    ] {
        let (own, list) = with_volume(&e, volume, t_s);
        group.bench_function(format!("quatvo_avoid_1_intruder_{name}"), |b| {
            b.iter(|| avoid(black_box(&own), black_box(&list), &AvoidConfig::default()).unwrap())
        });
    }
    // The NMAC case with a floor 60 m below the UAV and the default
    // horizon of 25 s (D58): one more VO, a half-space of descents.
    let (own, list) = with_volume(&e, NMAC, 10.0);
    let floored = AvoidConfig {
        floor: Some(Floor {
            z_n_m: e.p_uav.z + 60.0,
            horizon_s: 25.0,
        }),
        ..AvoidConfig::default()
    };
    group.bench_function("quatvo_avoid_1_intruder_nmac_cylinder_floor", |b| {
        b.iter(|| avoid(black_box(&own), black_box(&list), &floored).unwrap())
    });
    let opts = dodgy_3d::AvoidanceOptions { time_horizon: 10.0 };
    for n in [1usize, 10, 50] {
        let (me, others) = dodgy_agents(&e, n);
        let neighbours: Vec<Cow<'_, dodgy_3d::Agent>> = others.iter().map(Cow::Borrowed).collect();
        let pref = f32v(e.v_uav);
        group.bench_function(format!("dodgy_3d_orca_{n}_neighbours"), |b| {
            b.iter(|| {
                black_box(&me).compute_avoiding_velocity(
                    black_box(&neighbours),
                    pref,
                    40.0,
                    0.5,
                    &opts,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, avoidance);
criterion_main!(benches);
