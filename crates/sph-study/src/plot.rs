//! One Pareto plot per accuracy metric: error against cost, every run a point coloured by
//! solver (hollow for the drops with Müller's colour field), the frontier drawn through the
//! runs no other beats.

use crate::pareto::frontier;
use crate::report::points;
use crate::{Metric, Outcome, Solver};
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use sph_core::forces::SurfaceTensionModel;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const SIZE: (u32, u32) = (900, 600);
/// Errors below this are drawn at it (the axis is logarithmic).
const FLOOR: f64 = 1e-6;
/// Where a TrueType font is looked for when `SPHFLUID_FONT` is not set.
const FONTS: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

type PlotError = Box<dyn std::error::Error>;

/// Registers a font for the plots' text, once.
fn font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let candidates: Vec<PathBuf> = std::env::var_os("SPHFLUID_FONT")
                .map(PathBuf::from)
                .into_iter()
                .chain(FONTS.iter().map(PathBuf::from))
                .collect();
            let bytes = candidates
                .iter()
                .find_map(|p| std::fs::read(p).ok())
                .ok_or_else(|| {
                    "no TrueType font for the plots' text: set SPHFLUID_FONT to a .ttf file, or \
                     install DejaVu (Debian: fonts-dejavu-core)"
                        .to_string()
                })?;
            // plotters keeps registered fonts for the life of the program.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            register_font("sans-serif", FontStyle::Normal, bytes)
                .map_err(|_| "the plots' font is not a valid TrueType file".to_string())
        })
        .clone()
}

fn colour(solver: Solver) -> RGBColor {
    match solver {
        Solver::MullerSoft => RGBColor(230, 159, 0),
        Solver::MullerStiff => RGBColor(213, 94, 0),
        Solver::Tait => RGBColor(0, 114, 178),
        Solver::DfsphLoose => RGBColor(0, 158, 115),
        Solver::DfsphTight => RGBColor(204, 121, 167),
        Solver::Pbf => RGBColor(86, 180, 233),
    }
}

/// Writes `pareto_<metric>.png` for every traded metric some run measured.
pub fn pareto_plots(out: &Path, outcomes: &[Outcome]) -> Result<Vec<(Metric, PathBuf)>, PlotError> {
    font()?;
    let mut written = Vec::new();
    for metric in Metric::ALL.into_iter().filter(|m| m.is_traded()) {
        let found = points(outcomes, metric);
        if found.is_empty() {
            continue;
        }
        let path = out.join(format!("pareto_{}.png", metric.name()));
        let mut rgb = vec![255u8; (SIZE.0 * SIZE.1 * 3) as usize];
        draw(&mut rgb, metric, outcomes, &found)?;
        save_png(&path, &rgb)?;
        written.push((metric, path));
    }
    Ok(written)
}

fn draw(
    rgb: &mut [u8],
    metric: Metric,
    outcomes: &[Outcome],
    found: &[(usize, (f64, f64))],
) -> Result<(), PlotError> {
    let pts: Vec<(f64, f64)> = found.iter().map(|&(_, (c, e))| (c, e.max(FLOOR))).collect();
    let (x0, x1) = span(pts.iter().map(|p| p.0));
    let (y0, y1) = span(pts.iter().map(|p| p.1));
    let root = BitMapBackend::with_buffer(rgb, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(metric.description(), ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
            (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
        )?;
    chart
        .configure_mesh()
        .x_desc("wall-clock seconds per simulated second")
        .y_desc(format!("{} (error)", metric.name()))
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    let line: Vec<(f64, f64)> = frontier(&pts).into_iter().map(|i| pts[i]).collect();
    chart
        .draw_series(LineSeries::new(line, BLACK.stroke_width(2)))?
        .label("Pareto frontier")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for solver in Solver::ALL {
        let colour = colour(solver);
        let mine: Vec<(&Outcome, (f64, f64))> = found
            .iter()
            .zip(&pts)
            .map(|((i, _), &p)| (&outcomes[*i], p))
            .filter(|(o, _)| o.case.solver == solver)
            .collect();
        if mine.is_empty() {
            continue;
        }
        let (triangles, circles): (Vec<_>, Vec<_>) =
            mine.into_iter().partition(|(o, _)| brackbill(o));
        chart
            .draw_series(
                circles
                    .into_iter()
                    .map(|(o, p)| Circle::new(p, 5, marker(colour, o))),
            )?
            .label(solver.name())
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
        chart.draw_series(
            triangles
                .into_iter()
                .map(|(_, p)| TriangleMarker::new(p, 7, colour.filled())),
        )?;
    }
    if !metric.benchmark().has_walls() {
        let hollow = BLACK.stroke_width(2);
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label("hollow: muller2003 (filled: akinci2013)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, hollow));
        chart
            .draw_series(std::iter::empty::<TriangleMarker<(f64, f64), i32>>())?
            .label("triangle: brackbill1992")
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, BLACK.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(legend_corner(&pts, (x0, x1), (y0, y1)))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Whether a run is a drop with Brackbill's continuum surface force, drawn as a triangle.
fn brackbill(outcome: &Outcome) -> bool {
    !outcome.case.benchmark.has_walls()
        && outcome.case.surface_tension == SurfaceTensionModel::Brackbill1992
}

/// A run's marker: filled, or hollow for a drop with Müller's colour field, so that the drop
/// plots tell the surface tension models apart.
fn marker(colour: RGBColor, outcome: &Outcome) -> ShapeStyle {
    let muller = !outcome.case.benchmark.has_walls()
        && outcome.case.surface_tension == SurfaceTensionModel::Muller2003;
    if muller {
        colour.stroke_width(2)
    } else {
        colour.filled()
    }
}

/// The corner of the plot with the fewest points under where the legend goes (a third of the
/// width and of the height, on log axes), so that the legend hides as few runs as it can.
fn legend_corner(pts: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    let share = |v: f64, (lo, hi): (f64, f64)| (v / lo).ln() / (hi / lo).ln();
    let under = |right: bool, top: bool| {
        pts.iter()
            .filter(|p| {
                let (u, w) = (share(p.0, x), share(p.1, y));
                (if right { u > 0.6 } else { u < 0.4 }) && (if top { w > 0.6 } else { w < 0.4 })
            })
            .count()
    };
    [
        (SeriesLabelPosition::UpperRight, under(true, true)),
        (SeriesLabelPosition::UpperLeft, under(false, true)),
        (SeriesLabelPosition::LowerRight, under(true, false)),
        (SeriesLabelPosition::LowerLeft, under(false, false)),
    ]
    .into_iter()
    .min_by_key(|&(_, n)| n)
    .map_or(SeriesLabelPosition::UpperRight, |(corner, _)| corner)
}

/// Where a logarithmic axis from `lo` to `hi` is labelled: 1, 2 and 5 in every decade over at
/// most two and a half decades, 1 and 3 up to five, powers of ten beyond (plotters' own choice
/// left an axis from 0.02 to 0.3 with no label below 0.1).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let decades = (hi / lo).log10();
    let steps: &[f64] = if decades <= 2.5 {
        &[1.0, 2.0, 5.0]
    } else if decades <= 5.0 {
        &[1.0, 3.0]
    } else {
        &[1.0]
    };
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (first..=last)
        .flat_map(|e| steps.iter().map(move |s| s * 10f64.powi(e)))
        .filter(|&v| v >= lo && v <= hi)
        .collect()
}

/// A tick label with three significant digits at most: plotters' own printed 0.1 + 0.2's
/// seventeen ("0.30000000000000004"), which the label area cut to "0000000004".
fn tick(v: f64) -> String {
    if !(v > 0.0 && v.is_finite()) {
        return format!("{v}");
    }
    if !(1e-3..1e4).contains(&v) {
        return format!("{v:.0e}");
    }
    let digits = (2 - v.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The range of `values` widened by a third of a decade each way.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
    let lo = if lo.is_finite() { lo } else { FLOOR };
    (lo / 2.0, hi.max(lo) * 2.0)
}

fn save_png(path: &Path, rgb: &[u8]) -> Result<(), PlotError> {
    let file =
        std::fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), SIZE.0, SIZE.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(rgb)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{log_ticks, tick};

    /// The study's front plot spanned 0.02 to 0.3 and was labelled only at 0.1, 0.2 and 0.3.
    #[test]
    fn log_axes_are_labelled_in_every_decade() {
        let ticks = log_ticks(0.02, 0.35);
        let labels: Vec<String> = ticks.iter().map(|&v| super::tick(v)).collect();
        assert_eq!(labels, ["0.02", "0.05", "0.1", "0.2"]);
        assert_eq!(log_ticks(0.5, 200.0), [1.0, 3.0, 10.0, 30.0, 100.0]);
        assert_eq!(log_ticks(1e-6, 1e3).len(), 10);
        assert!(log_ticks(1.0, 1.0).is_empty());
    }

    /// The study's front plot labelled its top tick "0000000004": 0.1 + 0.2 printed in full.
    #[test]
    fn tick_labels_have_at_most_three_significant_digits() {
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(0.1), "0.1");
        assert_eq!(tick(1.0), "1");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(0.0123456), "0.0123");
        assert_eq!(tick(2e-5), "2e-5");
    }
}
