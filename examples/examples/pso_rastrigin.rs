//! Minimises the 30-D Rastrigin function with the `pso` crate and prints the
//! convergence per iteration (best cost so far), then the result.
//!
//! `cargo run --release -p posture-examples --example pso_rastrigin -- [dim] [particles] [iterations] [seed]`

use pso::functions::Rastrigin;
use pso::{Control, Init, PsoParams, Topology};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Minimises Rastrigin's function with the swarm.
#[derive(Debug, clap::Parser)]
struct Cli {
    /// Dimensions.
    #[arg(default_value_t = 30, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=10_000))]
    dim: usize,
    /// Particles.
    #[arg(default_value_t = 40, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000))]
    particles: usize,
    /// Iterations.
    #[arg(default_value_t = 1000, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=10_000_000))]
    iterations: usize,
    /// Seed of the swarm's random numbers.
    #[arg(default_value_t = 1)]
    seed: u64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = <Cli as clap::Parser>::parse();
    let (dim, particles, iterations, seed) = (cli.dim, cli.particles, cli.iterations, cli.seed);
    // A ring of 2 neighbours on each side explores multimodal costs better
    // than the global best (see benches/BENCHMARKS.md, `## pso`).
    let pso = PsoParams::clerc_kennedy_2002()
        .particles(particles)
        .iterations(iterations)
        .topology(Topology::Ring { k: 2 })
        .target_cost(1e-9)
        .build()?;
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    println!("# iteration evaluations best_cost");
    let result =
        pso.minimize_with_observer(&mut Rastrigin { dim }, Init::Uniform, &mut rng, |info| {
            println!(
                "{} {} {:.6}",
                info.iteration, info.evaluations, info.best_cost
            );
            Control::Continue
        })?;
    println!(
        "# {dim}-D Rastrigin: best {:.6} after {} iterations ({} evaluations, {:?}); \
         random search over the box averages about {:.0}",
        result.best_cost,
        result.iterations,
        result.evaluations,
        result.termination,
        // E[x^2 - 10 cos(2 pi x) + 10] for x ~ U(-5.12, 5.12)
        dim as f64 * (5.12f64.powi(2) / 3.0 + 10.0),
    );
    Ok(())
}
