//! Fig. 7 of the paper: how many points there are to process per frame
//! before and after GNG: the depth readings of the whole frame, the
//! person's foreground points, and the GNG-U2 nodes the skeleton is fitted
//! to (logarithmic scale), frame by frame, from the pipeline itself
//! (`PipelineParams::default()`).
//!
//! Left: the bundled CMU walk, rendered at 320x240. Right (when the data is
//! present in `$POSTURE_DATA_DIR/urfd`, default `../shared/data`): the real
//! UR Fall recording fall-01 at 640x480.
//!
//! ```text
//! cargo run --release -p posture-examples --example fig7_points_vs_nodes [-- --out <dir>]
//! ```

use plotters::prelude::*;
use posture::{Pipeline, PipelineParams};
use posture_examples::figures::{self, Clip, Rect, Sheet, INK};

/// One frame's counts.
#[derive(Debug, Clone, Copy)]
struct Counts {
    frame: u64,
    readings: usize,
    points: usize,
    nodes: usize,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = figures::out_dir();
    let mut clips = vec![Clip::rendered(
        &figures::bundled_clip()?,
        &figures::walk_config(),
        None,
        "rendered CMU 02_01 walk, 320x240",
    )?];
    match figures::UrFall::load()? {
        Some(ur) => {
            let mut c = Clip::from_ur_fall(&ur);
            c.source = "real UR Fall fall-01, 640x480".to_string();
            clips.push(c);
        }
        None => eprintln!("UR Fall data not found; plotting the rendered clip only"),
    }
    let mut series = Vec::new();
    for clip in &clips {
        let mut params = PipelineParams::default();
        // a real recording does not start with a T-pose
        params.tracker.tpose_init = clip.tpose_frames > 0;
        let mut p = Pipeline::new(params, clip.intrinsics, clip.background.clone(), clip.floor)?;
        let mut counts = Vec::with_capacity(clip.frames.len());
        for (depth, &n) in clip.frames.iter().zip(&clip.numbers) {
            let o = p.process(depth)?;
            counts.push(Counts {
                frame: n,
                readings: depth.data().iter().filter(|&&d| d > 0).count(),
                points: o.foreground_points,
                nodes: o.nodes,
            });
        }
        series.push(counts);
    }

    let (pw, ph, gap) = (560u32, 400u32, 10u32);
    let title = "Points to process per frame: depth readings, foreground points, GNG-U2 nodes";
    let width = (clips.len() as u32 * (pw + gap) + gap)
        .max(figures::text_width(title, 17.0) as u32 + 2 * gap);
    let height = ph + 80;
    let mut sheet = Sheet::new(width, height, [255, 255, 255]);
    sheet.text(gap as i32, 8, title, 17.0, INK);
    for (i, (clip, counts)) in clips.iter().zip(&series).enumerate() {
        let x0 = gap + i as u32 * (pw + gap);
        let r = Rect {
            x0,
            y0: 36,
            x1: x0 + pw,
            y1: 36 + ph,
        };
        sheet.plot(r, |area| chart(area, &clip.source, counts))?;
        let with_person: Vec<&Counts> = counts.iter().filter(|c| c.points > 0).collect();
        let n = with_person.len().max(1) as f64;
        let mean =
            |f: fn(&Counts) -> usize| with_person.iter().map(|c| f(c) as f64).sum::<f64>() / n;
        let (readings, points, nodes) =
            (mean(|c| c.readings), mean(|c| c.points), mean(|c| c.nodes));
        let line = format!(
            "frames with a person ({}): mean {:.0} readings, {:.0} points, {:.0} nodes ({:.0}x fewer than points)",
            with_person.len(),
            readings,
            points,
            nodes,
            points / nodes.max(1.0)
        );
        println!("{}: {line}", clip.source);
        sheet.text(
            x0 as i32 + 4,
            36 + ph as i32 + 10,
            &line,
            12.0,
            [70, 70, 70],
        );
    }
    let path = out.join("fig7_points_vs_nodes.png");
    figures::save_and_report(
        &sheet,
        &path,
        "Fig. 7: points before and after GNG per frame",
    )?;
    Ok(())
}

/// One chart: three series over the frames, logarithmic counts.
fn chart(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    title: &str,
    counts: &[Counts],
) -> Result<(), Box<dyn std::error::Error>> {
    let first = counts.first().map_or(0, |c| c.frame);
    let last = counts.last().map_or(1, |c| c.frame).max(first + 1);
    let top = counts.iter().map(|c| c.readings).max().unwrap_or(10) as f64 * 2.0;
    let mut ch = ChartBuilder::on(area)
        .caption(title, (figures::FONT_FAMILY, 16))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(first..last, (10.0f64..top).log_scale())?;
    ch.configure_mesh()
        .x_desc("frame")
        .y_desc("count (log scale)")
        .y_label_formatter(&|v| short(*v))
        .label_style((figures::FONT_FAMILY, 13))
        .axis_desc_style((figures::FONT_FAMILY, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let styles = [
        ("depth readings in the frame", RGBColor(140, 140, 140)),
        ("foreground points (person)", RGBColor(215, 95, 20)),
        ("GNG-U2 nodes", RGBColor(30, 70, 200)),
    ];
    let pick: [fn(&Counts) -> usize; 3] = [|c| c.readings, |c| c.points, |c| c.nodes];
    for ((name, colour), f) in styles.iter().zip(pick) {
        let c = *colour;
        ch.draw_series(LineSeries::new(
            counts
                .iter()
                .filter(|k| f(k) > 0)
                .map(|k| (k.frame, f(k) as f64)),
            c.stroke_width(2),
        ))?
        .label(*name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    ch.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((figures::FONT_FAMILY, 13))
        .draw()?;
    Ok(())
}

/// `1200` -> `"1.2k"`, `100000` -> `"100k"`.
fn short(v: f64) -> String {
    if v >= 1e6 {
        format!("{}M", v / 1e6)
    } else if v >= 1e3 {
        format!("{}k", v / 1e3)
    } else {
        format!("{v}")
    }
}
