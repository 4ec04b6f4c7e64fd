//! Learns a 2-D shape (a ring crossed by a bar) with Growing Neural Gas and
//! writes a PNG of the graph over the points.
//!
//! `cargo run --release -p posture-examples --example gng_2d [-- out.png]`
//!
//! Grey dots: the 6,000 input points; blue lines: the GNG edges; red discs:
//! the nodes.

use gng::{Gng2, GngParams, Stop};
use plotters::prelude::*;
use rand::{Rng, SeedableRng};

fn shape(n: usize, rng: &mut impl Rng) -> Vec<[f32; 2]> {
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p = [
            rng.random_range(-1.2f32..1.2),
            rng.random_range(-1.2f32..1.2),
        ];
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let in_ring = (0.7..1.0).contains(&r);
        let in_bar = p[1].abs() < 0.12 && p[0].abs() < 1.15;
        if in_ring || in_bar {
            out.push(p);
        }
    }
    out
}

/// Trains a GNG on a 2-D shape and draws it.
#[derive(Debug, clap::Parser)]
struct Cli {
    /// The picture to write.
    #[arg(default_value = "gng_2d.png")]
    picture: std::path::PathBuf,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = <Cli as clap::Parser>::parse().picture;
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(2025);
    let points = shape(6000, &mut rng);

    let mut params = GngParams::fritzke_1995();
    params.max_nodes = 120;
    let mut net = Gng2::new(params)?;
    let grown = net.train(&points, Stop::Nodes(120), &mut rng)?;
    // let it settle at full size
    net.train(&points, Stop::Signals(20_000), &mut rng)?;
    let qe = net.quantisation_error(&points)?;
    println!(
        "{} nodes, {} edges after {} signals; quantisation error {qe:.2e}",
        net.node_count(),
        net.edge_count(),
        grown.signals + 20_000
    );

    let root = BitMapBackend::new(&path, (800, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .build_cartesian_2d(-1.25f32..1.25f32, -1.25f32..1.25f32)?;
    chart.draw_series(
        points
            .iter()
            .map(|p| Circle::new((p[0], p[1]), 1, RGBColor(190, 190, 190).filled())),
    )?;
    let snap = net.snapshot();
    let pos = |id| {
        net.node(id)
            .map(|n| {
                let p = n.position();
                (p[0], p[1])
            })
            .unwrap_or((0.0, 0.0))
    };
    chart.draw_series(
        snap.edges
            .iter()
            .map(|e| PathElement::new(vec![pos(e.a), pos(e.b)], BLUE.stroke_width(2))),
    )?;
    chart.draw_series(
        snap.nodes
            .iter()
            .map(|n| Circle::new((n.position[0], n.position[1]), 5, RED.filled())),
    )?;
    root.present()?;
    println!("wrote {}", path.display());
    Ok(())
}
