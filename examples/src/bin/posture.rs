//! The `posture` command-line tool (work in progress).

fn main() {
    eprintln!("posture: not yet implemented");
    std::process::exit(2);
}
