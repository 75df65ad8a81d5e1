//! PNG line plots with the shipped font.
//!
//! PNG line plots (plotters drawing into a buffer, the `image` crate encoding it), with
//! the shipped DejaVu Sans font so no system fonts are needed.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::error::{AppError, AppResult};

/// The font every plot uses (DejaVu Sans, license in `assets/fonts`).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// One named line of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// The points, in x order.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub colour: RGBColor,
}

/// A line plot with a title, axis labels and a legend.
#[derive(Debug, Clone)]
pub struct LinePlot {
    /// Caption above the chart.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

impl Series {
    /// The share of `runs` runs completed by each time: a step up at each of the
    /// `completion_times_s` (of the successful runs), flat to `limit_s` (the curve ends at
    /// the success rate).
    pub fn completion(
        name: String,
        colour: RGBColor,
        mut completion_times_s: Vec<f64>,
        runs: usize,
        limit_s: f64,
    ) -> Self {
        completion_times_s.sort_by(f64::total_cmp);
        let n = runs.max(1) as f64;
        let mut points = vec![(0.0, 0.0)];
        for (i, &t) in completion_times_s.iter().enumerate() {
            points.push((t, i as f64 / n));
            points.push((t, (i + 1) as f64 / n));
        }
        points.push((limit_s, completion_times_s.len() as f64 / n));
        Self {
            name,
            points,
            colour,
        }
    }
}

const SIZE: (u32, u32) = (900, 560);

impl LinePlot {
    /// Draws the plot and writes it to `path` as PNG.
    pub fn save(&self, path: &Path) -> AppResult<()> {
        static REGISTER: Once = Once::new();
        REGISTER.call_once(|| {
            // The font is compiled in and known to parse; a failure only loses the text.
            let _ = register_font("sans-serif", FontStyle::Normal, FONT);
        });
        let mut buffer = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
        self.draw(&mut buffer)
            .map_err(|e| AppError::Plot(e.to_string()))?;
        let image = image::RgbImage::from_raw(SIZE.0, SIZE.1, buffer)
            .ok_or_else(|| AppError::Plot("buffer of the wrong size".into()))?;
        image
            .save_with_format(path, image::ImageFormat::Png)
            .map_err(|e| adof_data::FileError::unwritable(path, e).into())
    }

    fn draw(&self, buffer: &mut [u8]) -> Result<(), Box<dyn std::error::Error + '_>> {
        let root = BitMapBackend::with_buffer(buffer, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let points = self.series.iter().flat_map(|s| s.points.iter());
        let (mut x_min, mut x_max, mut y_min, mut y_max) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            (x_min, x_max) = (x_min.min(x), x_max.max(x));
            (y_min, y_max) = (y_min.min(y), y_max.max(y));
        }
        if x_min > x_max {
            (x_min, x_max, y_min, y_max) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = ((y_max - y_min) * 0.08).max(1e-3);
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d(x_min..x_max.max(x_min + 1.0), (y_min - pad)..(y_max + pad))?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .draw()?;
        for series in &self.series {
            let colour = series.colour;
            chart
                .draw_series(LineSeries::new(
                    series.points.iter().copied(),
                    colour.stroke_width(2),
                ))?
                .label(&series.name)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(2))
                });
            chart.draw_series(
                series
                    .points
                    .iter()
                    .map(|&p| Circle::new(p, 3, colour.filled())),
            )?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()?;
        root.present()?;
        Ok(())
    }
}
