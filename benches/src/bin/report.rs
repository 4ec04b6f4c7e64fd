//! Prints one JSON line per measured component.
//!
//! `cargo run --release -p posture-benches --bin report -- [--quick] [fk|gng|pso|fitness|pipeline ...]`

use clap::{Parser, ValueEnum};

type Section = (Name, fn(bool) -> Option<serde_json::Value>);

/// The components `report` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Name {
    /// Forward kinematics of the 15-joint model.
    Fk,
    /// GNG-U2 training and its nearest-node search.
    Gng,
    /// The particle swarm on test functions.
    Pso,
    /// The fitness function of the skeleton fit.
    Fitness,
    /// The whole pipeline on a rendered clip.
    Pipeline,
}

/// Measures each component and prints one JSON line for it.
#[derive(Debug, Parser)]
#[command(name = "report", version)]
struct Cli {
    /// Fewer repetitions: a quick look, not numbers to publish.
    #[arg(long)]
    quick: bool,
    /// The components to measure [default: all, in this order].
    #[arg(value_enum)]
    only: Vec<Name>,
}

fn main() {
    let cli = Cli::parse();
    let sections: [Section; 5] = [
        (Name::Fk, posture_benches::fk::report),
        (Name::Gng, posture_benches::gng::report),
        (Name::Pso, posture_benches::pso::report),
        (Name::Fitness, posture_benches::fitness::report),
        (Name::Pipeline, posture_benches::pipeline::report),
    ];
    for (name, run) in sections {
        if !cli.only.is_empty() && !cli.only.contains(&name) {
            continue;
        }
        match run(cli.quick) {
            Some(line) => println!("{line}"),
            None => {
                let shown = name.to_possible_value().map(|v| v.get_name().to_owned());
                eprintln!("report: {}: not measured yet", shown.unwrap_or_default());
            }
        }
    }
}
