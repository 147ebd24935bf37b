//! The closed loop of the paper through the same libraries `quadloop sim` uses.

use scenario::{GainsMode, Scenario};
use sim::closed_loop::{ClosedLoop, Samples, Tick, TickObserver};
use sim::evaluate;
use sim::scenarios::{built_in, BUILT_IN};

fn scenario(name: &str) -> Scenario {
    built_in(name).unwrap().unwrap()
}

const HOVER: &str = r#"
    name = "hover"
    duration = 10.0
    gains = "fixed"
    [start]
    x = 0.0
    y = 0.0
    z = 1.0
    [reference]
    xy = { kind = "hold", x = 0.0, y = 0.0 }
    z = { kind = "constant", value = 1.0 }
"#;

/// Hovering 10 s costs ISCI = (m g)² · 10 s (eq. 43), and the vehicle stays put.
#[test]
fn hover_for_ten_seconds_costs_m_g_squared_times_ten() {
    let s = Scenario::parse(HOVER, "hover.toml").unwrap();
    let report = evaluate(&s);
    let expected = (0.98 * bus::GRAVITY).powi(2) * 10.0;
    let isci = report.metrics.isci.u;
    assert!(
        (isci - expected).abs() < 1e-9 * expected,
        "ISCI {isci}, (m g)² · 10 = {expected}"
    );
    assert!(
        report.metrics.max_error.z < 1e-9,
        "drifted {}",
        report.metrics.max_error.z
    );
    assert_eq!(report.ticks, 10_000);
}

/// Every built-in scenario flies to its end in every gain mode, frozen too (which the
/// README's table leaves out), without tipping over and with finite figures. The tracking
/// itself is pinned to the README's table by `experiments_table.rs`; the loose bounds here
/// (2.5 m, 0.3 m RMS) only catch a frozen run gone astray (Exp. 3's step overshoots
/// strongly without reference derivatives: docs/paper-notes.md).
#[test]
fn every_built_in_scenario_runs_stable_in_every_gain_mode() {
    for (name, _) in BUILT_IN {
        for mode in [GainsMode::Fixed, GainsMode::Frozen, GainsMode::Adaptive] {
            let mut s = scenario(name);
            s.gains = mode;
            let r = evaluate(&s);
            let what = format!("{name} with {} gains", mode.name());
            assert_eq!(
                r.outcome,
                logger::report::Outcome::Completed,
                "{what}: {}",
                r.outcome_reason
            );
            assert_eq!(r.ticks, s.ticks(), "{what}");
            assert!(
                r.metrics.max_tilt < 1.0,
                "{what}: max tilt {}",
                r.metrics.max_tilt
            );
            let m = &r.metrics.max_error;
            assert!(
                m.x < 2.5 && m.y < 2.5 && m.z < 2.5,
                "{what}: max errors {m:?}"
            );
            let rms = &r.metrics.rms_error;
            assert!(
                rms.x < 0.3 && rms.y < 0.3 && rms.z < 0.3,
                "{what}: RMS errors {rms:?}"
            );
            for v in [
                m.x,
                m.y,
                m.z,
                m.phi,
                m.theta,
                m.psi,
                r.metrics.isci.u,
                r.metrics.f_o,
            ] {
                assert!(v.is_finite(), "{what}: {:?}", r.metrics);
            }
        }
    }
}

/// Two runs of one scenario give the same figures to the bit.
#[test]
fn same_scenario_twice_gives_bit_identical_figures() {
    for name in ["exp1", "exp4"] {
        let s = scenario(name);
        let a = serde_json::to_value(evaluate(&s).metrics).unwrap();
        let b = serde_json::to_value(evaluate(&s).metrics).unwrap();
        let (fa, fb) = (flatten(&a), flatten(&b));
        assert_eq!(fa.len(), fb.len());
        for ((ka, va), (kb, vb)) in fa.iter().zip(&fb) {
            assert_eq!(ka, kb);
            assert_eq!(va.to_bits(), vb.to_bits(), "{name}: {ka} {va} vs {vb}");
        }
    }
}

fn flatten(v: &serde_json::Value) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    fn walk(prefix: String, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    walk(format!("{prefix}.{k}"), v, out);
                }
            }
            serde_json::Value::Number(n) => out.push((prefix, n.as_f64().unwrap())),
            _ => {}
        }
    }
    walk(String::new(), v, &mut out);
    out
}

/// Keeps the true positions of every tick.
struct Trajectory(Vec<[f64; 6]>);

impl TickObserver for Trajectory {
    fn record(&mut self, t: &Tick<'_>) -> bool {
        self.0.push(t.truth.position);
        true
    }
}

fn trajectory(s: &Scenario) -> Vec<[f64; 6]> {
    let mut t = Trajectory(Vec::with_capacity(s.ticks() as usize));
    ClosedLoop::new(s, s.gains).run(&mut t);
    t.0
}

/// One RK4 step per 1 ms tick is converged: eight sub-steps change Exp. 1's and Exp. 4's
/// closed-loop trajectories by less than a tenth of a millimetre (measured: 1.8e-5 m).
#[test]
fn one_rk4_step_per_tick_is_converged() {
    for name in ["exp1", "exp4"] {
        let mut s = scenario(name);
        s.gains = GainsMode::Fixed;
        let coarse = trajectory(&s);
        s.plant.substeps = 8;
        let fine = trajectory(&s);
        assert_eq!(coarse.len(), fine.len());
        let mut worst: f64 = 0.0;
        for (a, b) in coarse.iter().zip(&fine) {
            for i in 0..3 {
                worst = worst.max((a[i] - b[i]).abs());
            }
        }
        eprintln!("{name}: largest position difference 1 vs 8 RK4 steps per tick: {worst:e} m");
        assert!(worst < 1e-4, "{name}: {worst} m");
    }
}

/// The adaptive gains really adapt in Exp. 1 (Fig. 8), and frozen networks do not learn.
#[test]
fn adaptive_gains_move_and_frozen_ones_stay() {
    struct GammaRange([f64; 2]);
    impl TickObserver for GammaRange {
        fn record(&mut self, t: &Tick<'_>) -> bool {
            let g = t.command.gain_params[0][0];
            self.0 = [self.0[0].min(g), self.0[1].max(g)];
            true
        }
    }
    let mut s = scenario("exp1");
    let mut adaptive = GammaRange([f64::INFINITY, f64::NEG_INFINITY]);
    ClosedLoop::new(&s, GainsMode::Adaptive).run(&mut adaptive);
    assert!(
        adaptive.0[1] - adaptive.0[0] > 0.2,
        "γ_x stayed in {:?}",
        adaptive.0
    );
    s.gains = GainsMode::Frozen;
    let mut frozen = GammaRange([f64::INFINITY, f64::NEG_INFINITY]);
    ClosedLoop::new(&s, GainsMode::Frozen).run(&mut frozen);
    // Exp. 1's x network starts with equal weights: frozen, its output never changes
    assert_eq!(frozen.0[0], frozen.0[1], "frozen γ_x moved: {:?}", frozen.0);
}

/// Exp. 1 with the controller's input cut for `gap` ticks every `period` ticks from 30 s to
/// 40 s (the plant holds the last command meanwhile, as over skipped sensor samples in real
/// time), coasting over each gap as the controller process does. Returns the largest roll
/// and pitch accelerations asked for in that window [rad/s²], or None if it tipped over.
fn peak_attitude_demand_with_gaps(gap: u64, period: u64) -> Option<f64> {
    let mut s = scenario("exp1");
    s.duration = 41.0;
    let mut l = ClosedLoop::new(&s, s.gains);
    let mut samples = Samples::default();
    let (from, to) = (30_000, 40_000);
    let mut peak: f64 = 0.0;
    while l.plant.tick() < s.ticks() {
        let k = l.plant.tick();
        if l.plant.divergence().is_some() {
            return None;
        }
        let since = k.saturating_sub(from);
        if gap > 0 && (from..to).contains(&k) && since % period > 0 && since % period <= gap {
            l.plant.step(None);
            if since % period == gap {
                l.controller.coast(gap);
            }
            continue;
        }
        l.sense_and_control(&mut samples);
        if (from..to + 1_000).contains(&k) {
            let v = samples.command.virtual_control;
            peak = peak.max(v[3].abs()).max(v[4].abs());
        }
        l.actuate(&samples);
    }
    Some(peak)
}

/// Gaps in the controller's input are bridged: with the compensators advanced over them
/// (`Controller::coast`), 24 ms gaps every 100 ms during Exp. 1's vibration leave the
/// attitude demand near that of the uncut flight (measured: 33.5 against 30.8 rad/s²);
/// without it, the compensators fall behind the vehicle and the demand peaked at
/// 502 rad/s², and 48 ms gaps every 60 ms tipped the vehicle over.
#[test]
fn gaps_in_the_controllers_input_are_coasted_over() {
    let uncut = peak_attitude_demand_with_gaps(0, 1).expect("uncut flight tipped over");
    let cut = peak_attitude_demand_with_gaps(24, 100).expect("tipped over with gaps");
    eprintln!("peak attitude demand: uncut {uncut:.1}, with 24 ms gaps {cut:.1} rad/s²");
    assert!(
        cut < 1.5 * uncut,
        "24 ms gaps: {cut:.1} rad/s² against {uncut:.1} uncut"
    );
}
