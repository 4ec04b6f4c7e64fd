//! Prints one JSON line per measured component.
//!
//! `cargo run --release -p posture-benches --bin report -- [--quick] [fk|gng|pso|fitness|pipeline ...]`

type Section = (&'static str, fn(bool) -> Option<serde_json::Value>);

fn main() {
    let mut quick = false;
    let mut only: Vec<String> = Vec::new();
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "--quick" => quick = true,
            "-h" | "--help" => {
                println!("usage: report [--quick] [fk|gng|pso|fitness|pipeline ...]");
                return;
            }
            name if !name.starts_with('-') => only.push(name.to_owned()),
            other => {
                eprintln!("report: unknown option {other}");
                std::process::exit(2);
            }
        }
    }
    let sections: [Section; 5] = [
        ("fk", posture_benches::fk::report),
        ("gng", posture_benches::gng::report),
        ("pso", posture_benches::pso::report),
        ("fitness", posture_benches::fitness::report),
        ("pipeline", posture_benches::pipeline::report),
    ];
    for name in &only {
        if !sections.iter().any(|(n, _)| n == name) {
            eprintln!("report: unknown section {name}");
            std::process::exit(2);
        }
    }
    for (name, run) in sections {
        if !only.is_empty() && !only.iter().any(|n| n == name) {
            continue;
        }
        match run(quick) {
            Some(line) => println!("{line}"),
            None => eprintln!("report: {name}: not measured yet"),
        }
    }
}
