//! SVG figures with plotters: a minimal description of a 2-D plot (points
//! for simulation data, lines for theory) rendered to a string, so it can be
//! written atomically like every other output.

use plotters::prelude::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Simulation data: unconnected markers.
    Points,
    /// Analytic curve: a solid line.
    Line,
    /// Simulation data joined by a dotted guide to the eye.
    PointsJoined,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// Index into the palette, so data and theory of one density share a colour.
    pub colour: usize,
}

#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Legend in the lower right corner instead of the upper right.
    pub legend_low: bool,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x17, 0xbe, 0xcf),
];

impl Figure {
    /// Renders to an SVG document of `w × h` pixels.
    pub fn to_svg(&self, w: u32, h: u32) -> Result<String, String> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
            self.draw(&root).map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(out)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let all = self.series.iter().flat_map(|s| s.points.iter());
        let (mut x1, mut y1) = (f64::MIN, f64::MIN);
        let (mut x0, mut y0) = (f64::MAX, 0.0f64);
        for &(x, y) in all {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            (x0, x1, y1) = (0.0, 1.0, 1.0);
        }
        let pad = (y1 - y0).max(1e-12) * 0.05;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1 + pad)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE.mix(0.0))
            // Shortest form: "10", not "10.0"; "0.25" stays.
            .x_label_formatter(&|x| format!("{}", (x * 1e6).round() / 1e6))
            .draw()?;
        for s in &self.series {
            let colour = PALETTE[s.colour % PALETTE.len()];
            let style = colour.stroke_width(2);
            match s.mark {
                Mark::Line => {
                    chart
                        .draw_series(LineSeries::new(s.points.iter().copied(), style))?
                        .label(&s.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                        });
                }
                Mark::Points | Mark::PointsJoined => {
                    if s.mark == Mark::PointsJoined {
                        chart.draw_series(DashedLineSeries::new(
                            s.points.iter().copied(),
                            2,
                            4,
                            colour.stroke_width(1),
                        ))?;
                    }
                    chart
                        .draw_series(
                            s.points
                                .iter()
                                .map(|&p| Cross::new(p, 4, colour.stroke_width(2))),
                        )?
                        .label(&s.label)
                        .legend(move |(x, y)| Cross::new((x + 10, y), 4, colour.stroke_width(2)));
                }
            }
        }
        chart
            .configure_series_labels()
            .position(if self.legend_low {
                SeriesLabelPosition::LowerRight
            } else {
                SeriesLabelPosition::UpperRight
            })
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }
}
