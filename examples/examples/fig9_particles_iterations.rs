//! Fig. 9 of the paper: run time against the PSO's particles and
//! iterations, with the accuracy the paper does not report. The bundled CMU
//! walk is rendered once (320x240, Kinect v1 noise); then the whole pipeline
//! (`PipelineParams::default()` with the prediction step's `particles` and
//! `iterations` swept; the limb searches and the initial step unchanged)
//! tracks it on one core for each setting. Time per frame is the median
//! over the frames of the pipeline's own wall-clock time (foreground, GNG,
//! fit); accuracy is the MPJPE and PCK@10cm over the frames after the
//! T-pose and its blend.
//!
//! Writes the picture and `fig9_particles_iterations.md` (the table) to the
//! output folder.
//!
//! ```text
//! cargo run --release -p posture-examples --example fig9_particles_iterations [-- --out <dir>] [--seeds 2]
//! ```

use std::fmt::Write as _;

use plotters::prelude::*;
use posture::run::quantile;
use posture::Accuracy;
use posture::{Pipeline, PipelineParams};
use posture_examples::draw::okabe_ito;
use posture_examples::figures::{self, Clip, Rect, Sheet, INK};

/// Particle counts swept (x axis).
const PARTICLES: [usize; 5] = [5, 10, 20, 40, 80];
/// Iteration counts swept (one curve each).
const ITERATIONS: [usize; 3] = [5, 15, 30];

/// One setting's measurements.
#[derive(Debug, Clone, Copy)]
struct Point {
    particles: usize,
    iterations: usize,
    /// Median wall-clock time per frame, whole pipeline (ms).
    total_ms: f64,
    /// Mean CPU time of the thread per frame, whole pipeline (ms; Linux
    /// only), which a busy shared machine inflates less than wall-clock time.
    cpu_ms: Option<f64>,
    /// Median time per frame of the fit stage alone (ms).
    fit_ms: f64,
    /// Fitness evaluations per frame (mean).
    evaluations: f64,
    /// MPJPE after the T-pose over all seeds (cm).
    mpjpe_cm: f64,
    /// The lowest and highest MPJPE of a single seed (cm).
    mpjpe_range: (f64, f64),
    /// PCK@10cm after the T-pose.
    pck: f64,
    /// Share of frames tracked.
    tracked: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = <Cli as clap::Parser>::parse();
    let out = cli.out.out.clone();
    let clip = Clip::rendered(
        &figures::bundled_clip()?,
        &figures::walk_config(),
        None,
        "rendered CMU 02_01 walk, camera 4.5 m, yaw -30",
    )?;
    let truth = clip.truth.clone().unwrap_or_default();
    let seeds = cli.seeds;
    let mut points = Vec::new();
    for &iterations in &ITERATIONS {
        for &particles in &PARTICLES {
            let (mut total, mut fit) = (Vec::new(), Vec::new());
            let mut cpu_ns = Some(0u64);
            let (mut evals, mut tracked) = (0usize, 0usize);
            let mut per_seed = Vec::new();
            let mut acc_all = Accuracy::default();
            for s in 0..seeds {
                let mut params = PipelineParams::default();
                params.tracker.particles = particles;
                params.tracker.iterations = iterations;
                params.tracker.seed = params.tracker.seed.wrapping_add(s as u64);
                let mut p =
                    Pipeline::new(params, clip.intrinsics, clip.background.clone(), clip.floor)?;
                let mut acc = Accuracy::default();
                let c0 = thread_cpu_ns();
                for (i, depth) in clip.frames.iter().enumerate() {
                    let o = p.process(depth)?;
                    total.push(o.timings.total_ms);
                    fit.push(o.timings.fit_ms);
                    evals += o.evaluations;
                    tracked += usize::from(o.status.is_tracked());
                    if i >= clip.tpose_frames {
                        if let Some(t) = truth.get(i) {
                            acc.add(o.skeleton.as_ref(), t);
                            acc_all.add(o.skeleton.as_ref(), t);
                        }
                    }
                }
                // the kernel counts CPU time in scheduler ticks: sum over the run
                match (c0, thread_cpu_ns()) {
                    (Some(a), Some(b)) => cpu_ns = cpu_ns.map(|c| c + b.saturating_sub(a)),
                    _ => cpu_ns = None,
                }
                per_seed.push(acc.mpjpe().unwrap_or(f64::NAN) * 100.0);
            }
            let n = (clip.frames.len() * seeds).max(1) as f64;
            let pt = Point {
                particles,
                iterations,
                total_ms: quantile(&total, 0.5),
                cpu_ms: cpu_ns.map(|c| c as f64 / 1e6 / n),
                fit_ms: quantile(&fit, 0.5),
                evaluations: evals as f64 / n,
                mpjpe_cm: acc_all.mpjpe().unwrap_or(f64::NAN) * 100.0,
                mpjpe_range: (
                    per_seed.iter().copied().fold(f64::INFINITY, f64::min),
                    per_seed.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                ),
                pck: acc_all.pck().unwrap_or(0.0),
                tracked: tracked as f64 / n,
            };
            eprintln!(
                "particles {particles:3} iterations {iterations:3}: {:.2} ms/frame (cpu {:.2}, fit {:.2}), \
                 {:.0} evaluations, MPJPE {:.1} cm ({:.1}-{:.1} over {seeds} seeds), PCK {:.3}, \
                 tracked {:.0} %",
                pt.total_ms,
                pt.cpu_ms.unwrap_or(f64::NAN),
                pt.fit_ms,
                pt.evaluations,
                pt.mpjpe_cm,
                pt.mpjpe_range.0,
                pt.mpjpe_range.1,
                pt.pck,
                100.0 * pt.tracked
            );
            points.push(pt);
        }
    }

    let table = table(&points, clip.frames.len(), clip.tpose_frames, seeds);
    std::fs::create_dir_all(&out)?;
    let md = out.join("fig9_particles_iterations.md");
    std::fs::write(&md, &table)?;
    println!("{table}");
    println!("wrote {}", md.display());

    let (pw, ph, gap) = (440u32, 380u32, 10u32);
    let width = 3 * pw + 4 * gap;
    let height = ph + 70;
    let mut sheet = Sheet::new(width, height, [255, 255, 255]);
    sheet.text(
        gap as i32,
        8,
        &format!(
            "PSO particles and iterations of the prediction step: time, cost and accuracy \
             ({}, {} frames, one core)",
            clip.source,
            clip.frames.len()
        ),
        17.0,
        INK,
    );
    let charts = [
        (
            if points.iter().all(|p| p.cpu_ms.is_some()) {
                "CPU time per frame (mean)"
            } else {
                "time per frame (median, wall-clock)"
            },
            "ms",
            Measure::Time,
        ),
        (
            "fitness evaluations per frame (mean)",
            "evaluations",
            Measure::Evaluations,
        ),
        (
            "MPJPE after the T-pose (bars: seed range)",
            "cm",
            Measure::Mpjpe,
        ),
    ];
    for (i, (title, unit, m)) in charts.into_iter().enumerate() {
        let x0 = gap + i as u32 * (pw + gap);
        let r = Rect {
            x0,
            y0: 36,
            x1: x0 + pw,
            y1: 36 + ph,
        };
        sheet.plot(r, |a| curves(a, title, unit, &points, m))?;
    }
    let defaults = posture::TrackerParams::default();
    sheet.text(
        gap as i32,
        height as i32 - 26,
        &format!(
            "Whole pipeline per frame ({passes} refine passes). Each limb search ({lp} particles x \
             {li} iterations), the T-pose initial step and the recovery searches are unchanged; \
             {seeds} tracker seeds per setting.",
            passes = defaults.refine_passes,
            lp = defaults.limb_particles,
            li = defaults.limb_iterations,
        ),
        13.0,
        [80, 80, 80],
    );
    let path = out.join("fig9_particles_iterations.png");
    figures::save_and_report(
        &sheet,
        &path,
        "Fig. 9: time and MPJPE vs particles and iterations",
    )?;
    Ok(())
}

/// What a chart plots.
#[derive(Clone, Copy)]
enum Measure {
    /// Mean CPU ms per frame (median wall-clock ms where CPU time is not
    /// available).
    Time,
    /// Fitness evaluations per frame.
    Evaluations,
    /// MPJPE (cm), with the range over seeds as bars.
    Mpjpe,
}

impl Measure {
    fn value(self, p: &Point) -> f64 {
        match self {
            Measure::Time => p.cpu_ms.unwrap_or(p.total_ms),
            Measure::Evaluations => p.evaluations,
            Measure::Mpjpe => p.mpjpe_cm,
        }
    }

    fn top(self, p: &Point) -> f64 {
        match self {
            Measure::Mpjpe => p.mpjpe_range.1,
            _ => self.value(p),
        }
    }
}

/// One chart: a measure against particles (evenly spaced: the counts
/// double), a curve per iteration count.
fn curves(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    title: &str,
    unit: &str,
    points: &[Point],
    m: Measure,
) -> Result<(), Box<dyn std::error::Error>> {
    let top = points.iter().map(|p| m.top(p)).fold(0.0, f64::max) * 1.2;
    let index = |particles: usize| PARTICLES.iter().position(|&q| q == particles).unwrap_or(0);
    let mut ch = ChartBuilder::on(area)
        .caption(title, (figures::FONT_FAMILY, 15))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.3f64..(PARTICLES.len() as f64 - 0.7), 0.0..top.max(1e-3))?;
    ch.configure_mesh()
        .x_desc("particles")
        .y_desc(unit)
        .x_labels(PARTICLES.len())
        .x_label_formatter(&|v| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < PARTICLES.len() {
                PARTICLES[i as usize].to_string()
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|v| match m {
            Measure::Evaluations => format!("{v:.0}"),
            _ => format!("{v:.1}"),
        })
        .label_style((figures::FONT_FAMILY, 13))
        .axis_desc_style((figures::FONT_FAMILY, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    // Okabe–Ito, apart for every common colour-vision deficiency
    let colours = [
        okabe_ito::BLUE,
        okabe_ito::VERMILLION,
        okabe_ito::BLUISH_GREEN,
    ]
    .map(|[r, g, b]| RGBColor(r, g, b));
    for (k, (&it, &c)) in ITERATIONS.iter().zip(&colours).enumerate() {
        // nudge each curve sideways so that bars and markers do not hide
        // each other
        let dx = (k as f64 - 1.0) * 0.06;
        let series: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.iterations == it)
            .map(|p| (index(p.particles) as f64 + dx, m.value(p)))
            .collect();
        ch.draw_series(LineSeries::new(series.clone(), c.stroke_width(2)))?
            .label(format!("{it} iterations"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        ch.draw_series(
            series
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 3, c.filled())),
        )?;
        if matches!(m, Measure::Mpjpe) {
            // bars from the best to the worst seed, with caps
            for p in points.iter().filter(|p| p.iterations == it) {
                let x = index(p.particles) as f64 + dx;
                let (lo, hi) = p.mpjpe_range;
                let style = c.stroke_width(1);
                ch.draw_series([
                    PathElement::new(vec![(x, lo), (x, hi)], style),
                    PathElement::new(vec![(x - 0.04, lo), (x + 0.04, lo)], style),
                    PathElement::new(vec![(x - 0.04, hi), (x + 0.04, hi)], style),
                ])?;
            }
        }
    }
    ch.configure_series_labels()
        .position(match m {
            Measure::Mpjpe => SeriesLabelPosition::UpperRight,
            _ => SeriesLabelPosition::UpperLeft,
        })
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((figures::FONT_FAMILY, 13))
        .draw()?;
    Ok(())
}

/// The CPU time this thread has used (ns), from Linux's
/// `/proc/thread-self/schedstat`; `None` elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Draws the particles-and-iterations figure.
#[derive(Debug, clap::Parser)]
struct Cli {
    #[command(flatten)]
    out: figures::OutArg,
    /// Tracker seeds per setting.
    #[arg(long, default_value_t = 2, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=64))]
    seeds: usize,
}

/// The measurements as a markdown table.
fn table(points: &[Point], frames: usize, skip: usize, seeds: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Rendered CMU 02_01 walk (bundled clip; camera 4.5 m, yaw -30, as in the accuracy table), \
         320x240, Kinect v1 noise, {frames} frames; \
         accuracy over frames {skip}.. (after the T-pose and its blend); {seeds} tracker seeds \
         per setting (MPJPE over all, with the range of single seeds). CPU ms/frame: the \
         thread's CPU time over all frames and seeds divided by their number (T-pose initial \
         step and recovery searches included); wall ms: medians over the frames of the whole \
         pipeline's and of its fit stage's wall-clock time.\n"
    );
    let _ = writeln!(
        s,
        "| particles | iterations | CPU ms/frame | wall ms/frame | fit wall ms | evaluations/frame | MPJPE cm (seed range) | PCK@10cm | tracked |"
    );
    let _ = writeln!(s, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for p in points {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {:.2} | {:.0} | {:.1} ({:.1}-{:.1}) | {:.3} | {:.0} % |",
            p.particles,
            p.iterations,
            p.cpu_ms.map_or("n/a".to_string(), |c| format!("{c:.2}")),
            p.total_ms,
            p.fit_ms,
            p.evaluations,
            p.mpjpe_cm,
            p.mpjpe_range.0,
            p.mpjpe_range.1,
            p.pck,
            100.0 * p.tracked
        );
    }
    s
}
