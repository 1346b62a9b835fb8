//! Line plots of series over time with plotters (bitmap backend into memory, encoded by [`RgbImage`] and
//! written atomically), the standard plots of a simulation's `stats.csv` and the whitewater counts of a
//! `whitewater/counts.csv`.
//!
//! Text (title, axes, legend) is drawn with a system TrueType font found through fontconfig (plotters'
//! `ttf` feature), so plot bytes may differ between machines with different fonts; renders do not (they
//! use the built-in bitmap font).

use super::raster::RgbImage;
use anyhow::{anyhow, bail, Context};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Size of every plot, pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 540);

/// Line colours, in series order (then repeated).
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// The colour of the `k`-th series.
pub fn series_colour(k: usize) -> [u8; 3] {
    let c = PALETTE[k % PALETTE.len()];
    [c.0, c.1, c.2]
}

/// An axis range covering `values` with 5 % padding; a single value or none gets a unit-wide range.
fn axis_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return 0.0..1.0;
    }
    if lo == hi {
        let pad = if lo == 0.0 { 1.0 } else { 0.5 * lo.abs() };
        return lo - pad..hi + pad;
    }
    let pad = 0.05 * (hi - lo);
    lo - pad..hi + pad
}

/// Draws the named series as lines with a legend into a `PLOT_SIZE` PNG at `path` (written atomically).
/// Points with a non-finite coordinate are left out.
pub fn plot_series(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
) -> anyhow::Result<()> {
    let img = plot_series_image(title, x_label, y_label, series)?;
    img.write_png(path)
        .with_context(|| format!("writing {}", path.display()))
}

/// [`plot_series`] into an image in memory.
pub fn plot_series_image(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
) -> anyhow::Result<RgbImage> {
    plot_series_image_sized(PLOT_SIZE, title, x_label, y_label, series)
}

/// [`plot_series_image`] at another size, pixels.
pub fn plot_series_image_sized(
    (w, h): (u32, u32),
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[(f64, f64)])],
) -> anyhow::Result<RgbImage> {
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    let draw_err = |e: &dyn std::fmt::Display| anyhow!("drawing plot {title:?}: {e}");
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let xs = axis_range(
            series
                .iter()
                .flat_map(|(_, s)| s.iter().filter(finite).map(|p| p.0)),
        );
        let ys = axis_range(
            series
                .iter()
                .flat_map(|(_, s)| s.iter().filter(finite).map(|p| p.1)),
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 26))
            .margin(18)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(xs, ys)
            .map_err(|e| draw_err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| draw_err(&e))?;
        for (k, (name, points)) in series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    points.iter().filter(finite).copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| draw_err(&e))?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        }
        if !series.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 16))
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .draw()
                .map_err(|e| draw_err(&e))?;
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    Ok(RgbImage {
        width: w,
        height: h,
        data: buf,
    })
}

/// A CSV table of numbers with a header row, such as `stats.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parses comma-separated text; every row must have as many fields as the header, each a number.
    pub fn parse(text: &str) -> anyhow::Result<Table> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| anyhow!("no header row"))?;
        let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (n, line) in lines {
            let row = line
                .split(',')
                .map(|f| f.trim().parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|e| anyhow!("line {}: {e}", n + 1))?;
            if row.len() != columns.len() {
                bail!(
                    "line {}: {} fields, the header has {}",
                    n + 1,
                    row.len(),
                    columns.len()
                );
            }
            rows.push(row);
        }
        Ok(Table { columns, rows })
    }

    /// Reads and parses a CSV file.
    pub fn read(path: &Path) -> anyhow::Result<Table> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Self::parse(&text).with_context(|| format!("parsing {}", path.display()))
    }

    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// (x, y) points of two columns.
    pub fn points(&self, x: &str, y: &str) -> anyhow::Result<Vec<(f64, f64)>> {
        let missing = |c: &str| anyhow!("no column {c:?} (columns: {})", self.columns.join(", "));
        let xi = self.column_index(x).ok_or_else(|| missing(x))?;
        let yi = self.column_index(y).ok_or_else(|| missing(y))?;
        Ok(self.rows.iter().map(|r| (r[xi], r[yi])).collect())
    }
}

/// Columns of a stats table that hold energies: names containing `energy` (e.g. `kinetic_energy`).
pub fn energy_columns(table: &Table) -> Vec<&str> {
    table
        .columns
        .iter()
        .filter(|c| c.to_ascii_lowercase().contains("energy"))
        .map(|c| c.as_str())
        .collect()
}

/// Reads `stats.csv` (columns of [`crate::io::stats::HEADER`]) and writes into `out_dir`
/// `density_error.png` (average and maximum density error of the actual densities, %, at the time of the
/// positions measured: each row's step start),
/// `iterations.png` (density and divergence solver iterations per step) and, only when the table has
/// energy columns, `energy.png`, all over simulated time. Returns the paths written.
pub fn plot_stats(stats_csv: &Path, out_dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let table = Table::read(stats_csv)?;
    let mut written = Vec::new();

    // The actual error of a row is that of the positions its step starts from, at time − Δt.
    let mut avg = table.points("time", "avg_density_error_pct")?;
    let mut max = table.points("time", "max_density_error_pct")?;
    let dt = table.points("time", "dt")?;
    for series in [&mut avg, &mut max] {
        for (p, &(_, dt)) in series.iter_mut().zip(&dt) {
            p.0 -= dt;
        }
    }
    let path = out_dir.join("density_error.png");
    plot_series(
        &path,
        "Density error (actual densities)",
        "time (s)",
        "density error (%)",
        &[("average", &avg), ("maximum", &max)],
    )?;
    written.push(path);

    let density = table.points("time", "density_iterations")?;
    let divergence = table.points("time", "divergence_iterations")?;
    let path = out_dir.join("iterations.png");
    plot_series(
        &path,
        "Solver iterations per step",
        "time (s)",
        "iterations",
        &[
            ("density solve", &density),
            ("divergence solve", &divergence),
        ],
    )?;
    written.push(path);

    let energies = energy_columns(&table);
    if !energies.is_empty() {
        let points = energies
            .iter()
            .map(|c| table.points("time", c))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let series: Vec<(&str, &[(f64, f64)])> = energies
            .iter()
            .zip(&points)
            .map(|(c, p)| (*c, p.as_slice()))
            .collect();
        let path = out_dir.join("energy.png");
        plot_series(&path, "Energy", "time (s)", "energy (J)", &series)?;
        written.push(path);
    }
    Ok(written)
}

/// Reads a whitewater `counts.csv` (columns `time`, `spray`, `foam`, `bubbles`, as
/// [`crate::pipeline::whitewater::COUNTS_HEADER`]) and writes the three counts over simulated time to
/// `out`.
pub fn plot_whitewater_counts(counts_csv: &Path, out: &Path) -> anyhow::Result<()> {
    let table = Table::read(counts_csv)?;
    let kinds = ["spray", "foam", "bubbles"];
    let points = kinds
        .iter()
        .map(|k| table.points("time", k))
        .collect::<anyhow::Result<Vec<_>>>()
        .with_context(|| format!("in {}", counts_csv.display()))?;
    let series: Vec<(&str, &[(f64, f64)])> = kinds
        .iter()
        .zip(&points)
        .map(|(k, p)| (*k, p.as_slice()))
        .collect();
    plot_series(
        out,
        "Whitewater particles per frame",
        "time (s)",
        "diffuse particles",
        &series,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(img: &RgbImage, colour: [u8; 3]) -> usize {
        img.data.chunks(3).filter(|p| *p == colour).count()
    }

    #[test]
    fn plot_has_both_series_a_legend_and_text() {
        let a: Vec<(f64, f64)> = (0..100)
            .map(|i| (i as f64 * 0.01, (i as f64 * 0.1).sin()))
            .collect();
        let b: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 * 0.01, 0.5)).collect();
        let img = plot_series_image("t", "time (s)", "y", &[("sin", &a), ("flat", &b)]).unwrap();
        assert_eq!((img.width, img.height), PLOT_SIZE);
        assert!(count(&img, series_colour(0)) > 300, "first series drawn");
        assert!(count(&img, series_colour(1)) > 300, "second series drawn");
        // Text in black (axes, ticks, legend box, labels).
        let dark = img
            .data
            .chunks(3)
            .filter(|p| p.iter().all(|&c| c < 60))
            .count();
        assert!(dark > 2000, "{dark} dark pixels");
        let white = count(&img, [255, 255, 255]);
        assert!(white > img.data.len() / 3 / 2, "mostly white background");
    }

    #[test]
    fn degenerate_and_non_finite_points_still_plot() {
        let a = [(0.0, 1.0), (f64::NAN, 2.0), (1.0, f64::INFINITY)];
        let img = plot_series_image("t", "x", "y", &[("one", &a)]).unwrap();
        assert!(count(&img, [255, 255, 255]) > 0);
        plot_series_image("empty", "x", "y", &[]).unwrap();
    }

    #[test]
    fn table_parses_and_reports_bad_rows() {
        let t = Table::parse("time,a\n0,1\n0.5,2\n").unwrap();
        assert_eq!(t.points("time", "a").unwrap(), vec![(0.0, 1.0), (0.5, 2.0)]);
        assert!(t
            .points("time", "b")
            .unwrap_err()
            .to_string()
            .contains("\"b\""));
        assert!(Table::parse("time,a\n0\n")
            .unwrap_err()
            .to_string()
            .contains("line 2"));
        assert!(Table::parse("time,a\n0,x\n").is_err());
    }
}
