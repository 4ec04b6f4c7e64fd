//! The mean joint confidence and the fit cost over a run, from the
//! `frames.csv` that `posture track` writes: `run_plot <frames.csv> [--out
//! DIR]` writes `DIR/run_plot.png` (default `out/`). Frames marked lost are
//! drawn in orange, frames without a fit leave gaps.

use std::path::PathBuf;

use plotters::prelude::*;
use posture_examples::figures::{register_font, FONT_FAMILY};

#[derive(Debug, clap::Parser)]
#[command(about = "Plot confidence and fit cost over a run from frames.csv")]
struct Cli {
    /// The frames.csv of a run.
    frames: PathBuf,
    /// Folder for run_plot.png.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// One row of `frames.csv` with a fit: time, status, cost, confidence.
type Row = (f64, String, f64, f64);

/// The rows with a fit.
fn read(path: &PathBuf) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(path)?;
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() == 5 && !f[3].is_empty() && !f[4].is_empty() {
            out.push((
                f[1].parse()?,
                f[2].to_string(),
                f[3].parse()?,
                f[4].parse()?,
            ));
        }
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = <Cli as clap::Parser>::parse();
    let rows = read(&cli.frames)?;
    if rows.is_empty() {
        return Err("frames.csv has no frame with a fit".into());
    }
    register_font();
    std::fs::create_dir_all(&cli.out)?;
    let path = cli.out.join("run_plot.png");
    let t_max = rows.iter().map(|r| r.0).fold(0.0, f64::max).max(1e-3);
    let cost_max = rows.iter().map(|r| r.2).fold(0.0, f64::max) * 1.1;
    let root = BitMapBackend::new(&path, (640, 360)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(180);
    let blue = RGBColor(0, 114, 178);
    let orange = RGBColor(230, 159, 0);
    for (area, label, max, pick) in [
        (&top, "mean joint confidence", 1.0, 3usize),
        (&bottom, "fit cost", cost_max, 2usize),
    ] {
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..t_max, 0.0..max)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(label)
            .label_style((FONT_FAMILY, 12))
            .draw()?;
        let value = |r: &Row| if pick == 3 { r.3 } else { r.2 };
        chart.draw_series(LineSeries::new(rows.iter().map(|r| (r.0, value(r))), blue))?;
        chart.draw_series(
            rows.iter()
                .filter(|r| r.1 == "lost")
                .map(|r| Circle::new((r.0, value(r)), 3, orange.filled())),
        )?;
    }
    root.present()?;
    println!("wrote {}", path.display());
    Ok(())
}
