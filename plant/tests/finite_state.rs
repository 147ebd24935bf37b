//! The plant never holds a NaN (issue 28, "verdicts that don't lie"): from any command that
//! passes its checks ([`plant::failsafe::check_command`]), however extreme within the limits,
//! and over overruns of any length, every state the plant holds is finite. A vehicle driven
//! past the plant's bounds ends diverged with the bound it left named
//! ([`plant::Divergence`]), never as "NaN or infinite", and a diverged plant integrates no
//! further.
//!
//! A property test over a seeded random loop (conventions, habit 11): random accepted
//! commands on the built-in scenarios under both fidelities and several sub-step counts,
//! with deadline misses and overruns of 1 to 50 ticks stepped as the plant process catches
//! up (`plant::process`), one [`Plant::step`] a tick with the held command.

use bus::CommandSample;
use plant::failsafe::CommandLimits;
use plant::{Divergence, Plant};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use reference::{start_pose, ReferenceGenerator};
use scenario::{Fidelity, Scenario};

/// The scenarios flown: every disturbance (vibration, ground effect without a ground model,
/// gusts, mass variation), the ground model and the `rigid-body` plant.
const SCENARIOS: [(&str, &str); 7] = [
    ("exp1", include_str!("../../scenarios/exp1.toml")),
    (
        "exp2-case1",
        include_str!("../../scenarios/exp2-case1.toml"),
    ),
    ("exp3", include_str!("../../scenarios/exp3.toml")),
    ("exp4", include_str!("../../scenarios/exp4.toml")),
    ("exp5", include_str!("../../scenarios/exp5.toml")),
    (
        "exp1-ground",
        include_str!("../../scenarios/exp1-ground.toml"),
    ),
    ("yaw-turn", include_str!("../../scenarios/yaw-turn.toml")),
];

const SEED: u64 = 28;
const CASES: u64 = 700;
/// [ticks] The commanded ticks of a case, each perhaps followed by an overrun.
const TICKS: u64 = 200;
/// [ticks] The longest overrun.
const MAX_OVERRUN: u64 = 50;

/// One case: the scenario, fidelity and sub-steps flown, and how hard the commands push.
#[derive(Debug, Clone, Copy)]
struct Case {
    /// Which case of the seed's sequence: read only in a failure's message (`Debug`).
    #[allow(dead_code)]
    index: u64,
    scenario: &'static str,
    fidelity: Fidelity,
    substeps: u32,
    /// [-] Commands are drawn up to this fraction of the limits ...
    scale: f64,
    /// [-] ... and each value is at a limit or zero with this probability.
    extremes: f64,
}

impl Case {
    fn draw(index: u64, rng: &mut ChaCha8Rng) -> Self {
        let fidelity = if rng.random_bool(0.5) {
            Fidelity::Ideal
        } else {
            Fidelity::Rotors
        };
        Self {
            index,
            scenario: SCENARIOS[rng.random_range(0..SCENARIOS.len())].0,
            fidelity,
            substeps: [1, 1, 1, 1, 2, 2, 8, 64][rng.random_range(0..8)],
            scale: [1e-4, 1e-3, 1e-2, 0.1, 1.0][rng.random_range(0..5)],
            extremes: [0.0, 1e-3, 0.03][rng.random_range(0..3)],
        }
    }

    fn scenario(&self) -> Scenario {
        let (name, text) = SCENARIOS.iter().find(|(n, _)| *n == self.scenario).unwrap();
        let mut s = Scenario::parse(text, name).unwrap();
        s.fidelity = self.fidelity;
        s.plant.substeps = self.substeps;
        s
    }
}

/// A value in [−limit, limit] of `case`: at −limit, 0 or limit with the case's probability,
/// else up to its scale of the limit.
fn value(rng: &mut ChaCha8Rng, limit: f64, case: &Case) -> f64 {
    if rng.random_bool(case.extremes) {
        return [-limit, 0.0, limit][rng.random_range(0..3)];
    }
    rng.random_range(-limit..=limit) * case.scale
}

/// A command for tick `k` of `case` that passes the plant's checks: about `hover` [N] and,
/// in `rotors`, about the rotor speed `spin` [rad/s].
fn command(rng: &mut ChaCha8Rng, k: u64, limits: &CommandLimits, case: &Case) -> CommandSample {
    let (hover, spin) = (limits.thrust / 50.0, 0.6 * limits.rotor_speed);
    let mut c = CommandSample {
        seq: k,
        thrust: (hover + value(rng, limits.thrust, case)).clamp(-limits.thrust, limits.thrust),
        ..Default::default()
    };
    for t in &mut c.torque {
        *t = value(rng, limits.torque, case);
    }
    for w in &mut c.rotor_speed {
        *w = (spin + value(rng, limits.rotor_speed, case)).clamp(0.0, limits.rotor_speed);
    }
    assert_eq!(
        plant::failsafe::check_command(&c, k, limits),
        Ok(()),
        "{c:?}"
    );
    c
}

/// Panics naming the case unless every value of the plant's state is finite.
fn assert_finite(plant: &Plant, case: &Case, what: &str) {
    let state = plant.state();
    assert!(
        state.iter().all(|v| v.is_finite()),
        "{case:?}, tick {}, {what}: the state is not finite ({:?}; divergence {:?}): {:?}",
        plant.tick(),
        state.iter().position(|v| !v.is_finite()),
        plant.divergence(),
        state.as_slice()
    );
}

/// Flies one case; returns the bound it left, if it left one.
fn fly(case: &Case, rng: &mut ChaCha8Rng) -> Option<Divergence> {
    let s = case.scenario();
    let limits = CommandLimits::new(&s);
    let mut plant = Plant::new(&s, start_pose(&s, &ReferenceGenerator::new(&s.reference)));
    for _ in 0..TICKS {
        // the plant process, at the start of each tick
        if let Some(d) = plant.divergence() {
            assert_ne!(d, Divergence::NotFinite, "{case:?}, tick {}", plant.tick());
            // and stepped on regardless, as by a caller that does not look
            for j in 0..MAX_OVERRUN {
                plant.step(None);
                assert_finite(&plant, case, &format!("tick {j} after the divergence"));
            }
            return Some(d);
        }
        let k = plant.tick();
        if rng.random_bool(0.05) {
            plant.step(None); // a deadline miss: the last command held
            assert_finite(&plant, case, "after a miss");
        } else {
            let c = command(rng, k, &limits, case);
            plant.step(Some((&c, 0)));
            assert_finite(&plant, case, &format!("after {c:?}"));
        }
        if rng.random_bool(0.2) {
            // an overrun: the elapsed ticks integrated with the held command
            let ticks = rng.random_range(1..=MAX_OVERRUN);
            for j in 0..ticks {
                plant.step(None);
                assert_finite(&plant, case, &format!("overrun tick {j} of {ticks}"));
            }
        }
    }
    None
}

/// Random accepted commands, extreme ones included, and random overruns never make the
/// state non-finite; a divergence names a bound.
#[test]
fn random_accepted_commands_and_overruns_keep_the_state_finite() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut ends = std::collections::BTreeMap::<String, u64>::new();
    for index in 0..CASES {
        let case = Case::draw(index, &mut rng);
        let end = fly(&case, &mut rng).map_or("held".into(), |d| format!("{d:?}"));
        *ends.entry(end).or_default() += 1;
    }
    println!("{CASES} cases: {ends:?}");
    // both kinds of case were flown: some held, some were driven past a bound
    let held = ends.get("held").copied().unwrap_or(0);
    assert!(held > CASES / 10 && held < CASES * 9 / 10, "{ends:?}");
}
