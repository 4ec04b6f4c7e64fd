//! The `pso` line of the report: our solver against argmin 0.11's
//! `ParticleSwarm` in the same run.
//!
//! - **Overhead**: 40 particles x 1,000 iterations at 26 dimensions on a
//!   trivial cost (`x[0]`), wall time divided by evaluations: what the solver
//!   itself costs per evaluation.
//! - **Quality**: mean best cost over 10 seeds on 30-D Sphere, Rosenbrock and
//!   Rastrigin at the same budget (40 x 1,000), each solver with its defaults
//!   (ours: Clerc & Kennedy 2002 constriction; argmin: SPSO 2011 weights,
//!   `w = 1/(2 ln 2)`, `c = 0.5 + ln 2`). Both draw from `Pcg64Mcg` seeded
//!   with the same value.

use std::hint::black_box;
use std::time::Instant;

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
use pso::functions::{rastrigin, rosenbrock, sphere};
use pso::{Bounds, FnProblem, Init, PsoParams};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Swarm size of every comparison.
pub const PARTICLES: usize = 40;
/// Iterations of every comparison.
pub const ITERATIONS: usize = 1000;
/// Dimension of the overhead measurement (the paper's ~26 numbers per frame).
pub const OVERHEAD_DIM: usize = 26;

/// A test function with its box.
#[derive(Debug, Clone, Copy)]
pub struct TestFunction {
    /// Name in the report.
    pub name: &'static str,
    /// The cost.
    pub f: fn(&[f64]) -> f64,
    /// Lower bound in every dimension.
    pub lower: f64,
    /// Upper bound in every dimension.
    pub upper: f64,
}

/// The trivial cost of the overhead measurement.
#[must_use]
pub fn trivial(x: &[f64]) -> f64 {
    x[0]
}

/// The overhead cost function.
pub const TRIVIAL: TestFunction = TestFunction {
    name: "trivial",
    f: trivial,
    lower: -1.0,
    upper: 1.0,
};
/// 30-D Sphere on `[-100, 100]`.
pub const SPHERE: TestFunction = TestFunction {
    name: "sphere",
    f: sphere,
    lower: -100.0,
    upper: 100.0,
};
/// 30-D Rosenbrock on `[-30, 30]`.
pub const ROSENBROCK: TestFunction = TestFunction {
    name: "rosenbrock",
    f: rosenbrock,
    lower: -30.0,
    upper: 30.0,
};
/// 30-D Rastrigin on `[-5.12, 5.12]`.
pub const RASTRIGIN: TestFunction = TestFunction {
    name: "rastrigin",
    f: rastrigin,
    lower: -5.12,
    upper: 5.12,
};

/// Best cost of one run of our solver (defaults, `particles x iterations`).
#[must_use]
pub fn ours(f: TestFunction, dim: usize, particles: usize, iterations: usize, seed: u64) -> f64 {
    let pso = PsoParams::default()
        .particles(particles)
        .iterations(iterations)
        .build()
        .expect("valid parameters");
    let bounds = Bounds::uniform(dim, f.lower, f.upper).expect("valid bounds");
    let mut problem = FnProblem::new(bounds, f.f);
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    pso.minimize(&mut problem, Init::Uniform, &mut rng)
        .expect("valid problem")
        .best_cost
}

/// argmin's view of a [`TestFunction`].
struct ArgminCost(fn(&[f64]) -> f64);

impl CostFunction for ArgminCost {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, Error> {
        Ok((self.0)(p))
    }
}

/// Best cost of one run of argmin's `ParticleSwarm` with its defaults.
#[must_use]
pub fn argmin(f: TestFunction, dim: usize, particles: usize, iterations: usize, seed: u64) -> f64 {
    let solver = ParticleSwarm::new((vec![f.lower; dim], vec![f.upper; dim]), particles)
        .with_rng_generator(Pcg64Mcg::seed_from_u64(seed));
    let result = Executor::new(ArgminCost(f.f), solver)
        .configure(|s| s.max_iters(iterations as u64))
        .timer(false)
        .run()
        .expect("argmin run");
    argmin::core::State::get_best_cost(result.state())
}

/// CPU time of the calling thread in nanoseconds (Linux
/// `/proc/thread-self/schedstat`; exact at context switches, so only good
/// over many scheduler ticks), or `None` elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Nanoseconds per evaluation of `run` on the trivial cost at
/// [`OVERHEAD_DIM`]. After a warm-up, runs repeat for at least `budget_ns`
/// of wall time; the result is the thread's CPU time over all of them divided
/// by their evaluations, so time spent preempted on a shared machine is not
/// counted (where the CPU clock is unavailable, the best single run's wall
/// time).
fn overhead(run: fn(TestFunction, usize, usize, usize, u64) -> f64, budget_ns: u128) -> f64 {
    let evaluations = (PARTICLES * (ITERATIONS + 1)) as f64;
    black_box(run(TRIVIAL, OVERHEAD_DIM, PARTICLES, ITERATIONS, 0));
    let (cpu0, start) = (thread_cpu_ns(), Instant::now());
    let (mut runs, mut best_wall) = (0u64, f64::INFINITY);
    while runs < 3 || start.elapsed().as_nanos() < budget_ns {
        let t = Instant::now();
        black_box(run(TRIVIAL, OVERHEAD_DIM, PARTICLES, ITERATIONS, runs));
        best_wall = best_wall.min(t.elapsed().as_secs_f64() * 1e9);
        runs += 1;
    }
    match (cpu0, thread_cpu_ns()) {
        (Some(a), Some(b)) if b > a => (b - a) as f64 / (runs as f64 * evaluations),
        _ => best_wall / evaluations,
    }
}

/// Mean best cost of `run` on `f` in 30-D over seeds `0..seeds`.
#[must_use]
pub fn mean_best(
    run: fn(TestFunction, usize, usize, usize, u64) -> f64,
    f: TestFunction,
    seeds: u64,
) -> f64 {
    (0..seeds)
        .map(|s| run(f, 30, PARTICLES, ITERATIONS, s))
        .sum::<f64>()
        / seeds as f64
}

/// Measures and returns the report's JSON line; `quick` keeps it under a
/// few seconds (0.3 s of timing per solver instead of 2 s; still 10 seeds).
#[must_use]
pub fn report(quick: bool) -> Option<serde_json::Value> {
    let budget_ns = if quick { 300_000_000 } else { 2_000_000_000 };
    let seeds = 10;
    Some(serde_json::json!({
        "bench": "pso",
        "overhead_ns_per_eval": overhead(ours, budget_ns),
        "argmin_overhead_ns_per_eval": overhead(argmin, budget_ns),
        "sphere30_best": mean_best(ours, SPHERE, seeds),
        "argmin_sphere30_best": mean_best(argmin, SPHERE, seeds),
        "rosenbrock30_best": mean_best(ours, ROSENBROCK, seeds),
        "argmin_rosenbrock30_best": mean_best(argmin, ROSENBROCK, seeds),
        "rastrigin30_best": mean_best(ours, RASTRIGIN, seeds),
        "argmin_rastrigin30_best": mean_best(argmin, RASTRIGIN, seeds),
    }))
}
