//! Particle swarm optimisation over a box (Section 4.3): argmin's canonical swarm (SPSO 2011,
//! Zambrano-Bigiarini et al. 2013), evaluated in parallel on every core (rayon).
//!
//! Two choices beyond argmin's defaults:
//! - the first particle starts at the caller's starting point (clamped into the box), so the
//!   best found is never worse than where the search began; the others start uniformly in
//!   the box with velocities uniform in ±(box width), as argmin's own initialisation;
//! - one ChaCha8 stream from `seed` draws the initial swarm and every later velocity, so a
//!   seed reproduces a search bit for bit whatever the number of threads (each evaluation is
//!   a pure function of its position, and argmin updates the swarm in order).

use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Error, Executor, PopulationState, State, KV};
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// The swarm's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Swarm {
    /// Particles, at least 2.
    pub particles: usize,
    /// Iterations after the initial swarm; each evaluates every particle once.
    pub iterations: usize,
    /// The box [lo, hi] of every coordinate.
    pub bounds: [f64; 2],
    pub seed: u64,
}

impl Swarm {
    /// The paper's swarm: 50 particles in [−5, 5] (Section 4.3); 100 iterations.
    pub fn paper(seed: u64) -> Self {
        Self {
            particles: 50,
            iterations: 100,
            bounds: [-5.0, 5.0],
            seed,
        }
    }

    /// Cost evaluations a search takes: the initial swarm and one per particle an iteration.
    pub fn evaluations(&self) -> u64 {
        (self.particles * (self.iterations + 1)) as u64
    }

    /// The settings checked, as a one-line error naming the flag.
    pub fn check(&self) -> Result<(), String> {
        if self.particles < 2 {
            return Err(format!(
                "--particles: {} is too few (at least 2)",
                self.particles
            ));
        }
        let [lo, hi] = self.bounds;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!(
                "--bounds: {lo},{hi} is not a box (need finite LO < HI)"
            ));
        }
        Ok(())
    }
}

/// What a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct SwarmResult {
    /// The best position found.
    pub best: Vec<f64>,
    pub best_cost: f64,
    /// The cost of the starting point.
    pub start_cost: f64,
    /// Cost evaluations made.
    pub evaluations: u64,
}

/// Called after the initial swarm (iteration 0) and after every iteration with the best cost
/// so far.
pub type OnIteration = Arc<dyn Fn(u64, f64) + Send + Sync>;

/// Minimises `cost` over the box of `swarm`, starting one particle at `start`. A cost that is
/// NaN counts as +∞.
pub fn minimise<C>(cost: C, start: &[f64], swarm: &Swarm, on_iteration: OnIteration) -> SwarmResult
where
    C: Fn(&[f64]) -> f64 + Sync + Send,
{
    let dims = start.len();
    let [lo, hi] = swarm.bounds;
    let lower = vec![lo; dims];
    let upper = vec![hi; dims];
    let width = hi - lo;
    let mut rng = ChaCha8Rng::seed_from_u64(swarm.seed);
    let positions: Vec<Vec<f64>> = (0..swarm.particles)
        .map(|i| {
            if i == 0 {
                start.iter().map(|x| x.clamp(lo, hi)).collect()
            } else {
                (0..dims).map(|_| rng.random_range(lo..=hi)).collect()
            }
        })
        .collect();
    let velocities: Vec<Vec<f64>> = (0..swarm.particles)
        .map(|_| {
            (0..dims)
                .map(|_| rng.random_range(-width..=width))
                .collect()
        })
        .collect();
    let problem = Problem { cost: &cost };
    let costs: Vec<f64> = positions.par_iter().map(|p| problem.score(p)).collect();
    let start_cost = costs[0];
    let mut particles: Vec<Particle<Vec<f64>, f64>> = positions
        .into_iter()
        .zip(velocities)
        .zip(costs)
        .map(|((p, v), c)| Particle::new(p, c, v))
        .collect();
    // argmin expects the best particle first
    particles.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    on_iteration(0, particles[0].cost);
    let solver = ParticleSwarm::new((lower, upper), swarm.particles).with_rng_generator(rng);
    let result = Executor::new(problem, solver)
        .configure(|state| {
            state
                .population(particles)
                .max_iters(swarm.iterations as u64)
        })
        .add_observer(Progress(on_iteration), ObserverMode::Always)
        .run()
        .expect("the swarm's cost function cannot fail");
    let state = result.state();
    let best = state
        .get_best_param()
        .expect("a swarm with particles has a best one");
    SwarmResult {
        best: best.position.clone(),
        best_cost: best.cost,
        start_cost,
        evaluations: swarm.evaluations(),
    }
}

/// The cost function as argmin's problem.
struct Problem<'a, C> {
    cost: &'a C,
}

impl<C: Fn(&[f64]) -> f64> Problem<'_, C> {
    fn score(&self, x: &[f64]) -> f64 {
        let c = (self.cost)(x);
        if c.is_nan() {
            f64::INFINITY
        } else {
            c
        }
    }
}

impl<C: Fn(&[f64]) -> f64 + Sync + Send> CostFunction for Problem<'_, C> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.score(x))
    }
}

/// Reports the best cost after each iteration.
struct Progress(OnIteration);

impl Observe<PopulationState<Particle<Vec<f64>, f64>, f64>> for Progress {
    fn observe_iter(
        &mut self,
        state: &PopulationState<Particle<Vec<f64>, f64>, f64>,
        _kv: &KV,
    ) -> Result<(), Error> {
        (self.0)(state.get_iter() + 1, state.get_best_cost());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    fn quiet() -> OnIteration {
        Arc::new(|_, _| {})
    }

    #[test]
    fn finds_the_minimum_of_rosenbrock() {
        let swarm = Swarm {
            particles: 40,
            iterations: 300,
            bounds: [-5.0, 5.0],
            seed: 11,
        };
        let r = minimise(
            argmin_testfunctions::rosenbrock,
            &[-3.0, 4.0],
            &swarm,
            quiet(),
        );
        assert!(r.best_cost < 1e-6, "{r:?}");
        assert!(
            (r.best[0] - 1.0).abs() < 1e-2 && (r.best[1] - 1.0).abs() < 1e-2,
            "{r:?}"
        );
    }

    #[test]
    fn finds_an_off_centre_minimum_in_twelve_dimensions() {
        // the dimension of Exp. 3: three networks of four weights
        let target: Vec<f64> = (0..12).map(|i| -4.0 + 0.7 * i as f64).collect();
        let cost = |x: &[f64]| x.iter().zip(&target).map(|(a, b)| (a - b).powi(2)).sum();
        let r = minimise(cost, &[0.0; 12], &Swarm::paper(5), quiet());
        assert!(r.best_cost < 1e-4, "{r:?}");
        for (x, t) in r.best.iter().zip(&target) {
            assert!((x - t).abs() < 1e-2, "{r:?}");
        }
    }

    #[test]
    fn a_seed_reproduces_the_search_and_another_seed_does_not() {
        let cost = argmin_testfunctions::rastrigin;
        let swarm = |seed| Swarm {
            particles: 10,
            iterations: 10,
            bounds: [-5.12, 5.12],
            seed,
        };
        let a = minimise(cost, &[3.0, 3.0, 3.0], &swarm(1), quiet());
        let b = minimise(cost, &[3.0, 3.0, 3.0], &swarm(1), quiet());
        let c = minimise(cost, &[3.0, 3.0, 3.0], &swarm(2), quiet());
        assert_eq!(a, b);
        assert_ne!(a.best, c.best);
    }

    #[test]
    fn never_ends_worse_than_the_start_and_counts_its_evaluations() {
        let calls = AtomicU64::new(0);
        // a needle at the start: every other point is worse
        let cost = |x: &[f64]| {
            calls.fetch_add(1, Ordering::Relaxed);
            if x == [0.5, 0.5] {
                0.0
            } else {
                1.0 + x[0].abs()
            }
        };
        let swarm = Swarm {
            particles: 6,
            iterations: 4,
            bounds: [-1.0, 1.0],
            seed: 3,
        };
        let iterations = Arc::new(AtomicU64::new(0));
        let seen = iterations.clone();
        let r = minimise(
            cost,
            &[0.5, 0.5],
            &swarm,
            Arc::new(move |_, _| {
                seen.fetch_add(1, Ordering::Relaxed);
            }),
        );
        assert_eq!(r.best, vec![0.5, 0.5]);
        assert_eq!(r.best_cost, 0.0);
        assert_eq!(r.start_cost, 0.0);
        assert_eq!(calls.load(Ordering::Relaxed), swarm.evaluations());
        assert_eq!(r.evaluations, 30);
        assert_eq!(iterations.load(Ordering::Relaxed), 5);
    }

    #[test]
    fn nan_costs_lose_and_bad_settings_are_refused() {
        let r = minimise(
            |x| if x[0] > 0.0 { f64::NAN } else { -x[0] },
            &[0.9],
            &Swarm {
                particles: 8,
                iterations: 20,
                bounds: [-1.0, 1.0],
                seed: 4,
            },
            quiet(),
        );
        assert!(r.best[0] <= 0.0 && r.best_cost.is_finite(), "{r:?}");
        assert!(Swarm {
            particles: 1,
            ..Swarm::paper(0)
        }
        .check()
        .unwrap_err()
        .starts_with("--particles: 1"));
        assert!(Swarm {
            bounds: [2.0, 1.0],
            ..Swarm::paper(0)
        }
        .check()
        .unwrap_err()
        .starts_with("--bounds: 2,1"));
    }
}
