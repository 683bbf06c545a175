//! Figures with plotters, each written as PNG and SVG: style error per method, achieved style
//! against relative-prompt iteration, a PCA of text embeddings, and learned latent against true
//! style. Text is drawn with the bundled DejaVu Sans (`assets/`, its licence beside it), so the
//! figures look the same on every machine.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::EvalError;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const SIZE: (u32, u32) = (900, 560);

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is a valid TrueType file; a failure would only lose the labels.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn err(e: impl std::fmt::Display) -> EvalError {
    EvalError::Unsupported(format!("drawing a figure: {e}"))
}

/// `stem` with `.ext` appended: a stem may itself hold dots (`ours-lambda-0.01`), which
/// `Path::with_extension` would take for an extension and replace.
fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.as_os_str().to_owned();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

macro_rules! on_both {
    ($stem:expr, |$root:ident| $body:block) => {{
        register_font();
        let png = with_suffix(&$stem, "png");
        let svg = with_suffix(&$stem, "svg");
        {
            let $root = BitMapBackend::new(&png, SIZE).into_drawing_area();
            $body
            $root.present().map_err(err)?;
        }
        {
            let $root = SVGBackend::new(&svg, SIZE).into_drawing_area();
            $body
            $root.present().map_err(err)?;
        }
        Ok::<Vec<PathBuf>, EvalError>(vec![png, svg])
    }};
}

/// The finite values' range widened by `pad` of its width on each side (`fallback` when empty
/// or flat).
fn padded_range(values: impl Iterator<Item = f64>, pad: f64, fallback: (f64, f64)) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo.is_finite() && hi > lo {
        (lo - pad * (hi - lo), hi + pad * (hi - lo))
    } else {
        fallback
    }
}

/// A white figure with a title and a mesh with axis labels over x × y.
fn xy_chart<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
    EvalError,
> {
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart.configure_mesh().x_desc(x_label).y_desc(y_label).label_style(("sans-serif", 15)).draw().map_err(err)?;
    Ok(chart)
}

/// The legend box every figure with several series draws.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    font_size: u32,
) -> Result<(), EvalError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font_size))
        .draw()
        .map_err(err)
}

/// One bar of the style-error figure.
#[derive(Clone, Debug)]
pub struct Bar {
    pub label: String,
    pub mean: f64,
    pub se: f64,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Mean style error per method with standard-error bars (the paper's results figure).
pub fn style_error(stem: &Path, title: &str, y_label: &str, bars: &[Bar]) -> Result<Vec<PathBuf>, EvalError> {
    let top = bars.iter().map(|b| b.mean + b.se).fold(0.0f64, f64::max).max(1e-9) * 1.2;
    let n = bars.len().max(1);
    on_both!(stem, |root| {
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(60)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..n as f64, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(y_label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        for (i, b) in bars.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let x0 = i as f64 + 0.15;
            let x1 = i as f64 + 0.85;
            chart
                .draw_series(std::iter::once(Rectangle::new([(x0, 0.0), (x1, b.mean)], c.mix(0.8).filled())))
                .map_err(err)?;
            let xm = i as f64 + 0.5;
            chart
                .draw_series(std::iter::once(ErrorBar::new_vertical(
                    xm,
                    (b.mean - b.se).max(0.0),
                    b.mean,
                    b.mean + b.se,
                    BLACK.stroke_width(2),
                    12,
                )))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    b.label.clone(),
                    (x0, -top * 0.04),
                    ("sans-serif", 15).into_font(),
                )))
                .map_err(err)?;
        }
    })
}

/// One line of the relative-prompt figure: mean achieved style per iteration and its SE.
#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub mean: Vec<f64>,
    pub se: Vec<f64>,
}

/// Achieved style against relative-prompt iteration, one line per method.
pub fn relative(stem: &Path, title: &str, y_label: &str, curves: &[Curve]) -> Result<Vec<PathBuf>, EvalError> {
    let finite = curves
        .iter()
        .flat_map(|c| c.mean.iter().zip(&c.se).map(|(m, s)| (m - s, m + s)))
        .filter(|(a, b)| a.is_finite() && b.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)));
    let (lo, hi) = if lo.is_finite() && hi > lo { (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)) } else { (0.0, 1.0) };
    let steps = curves.iter().map(|c| c.mean.len()).max().unwrap_or(1).max(2);
    on_both!(stem, |root| {
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.2..(steps - 1) as f64 + 0.2, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("relative prompt iteration (0 = start)")
            .y_desc(y_label)
            .x_labels(steps)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        for (i, c) in curves.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let pts: Vec<(f64, f64)> =
                c.mean.iter().enumerate().filter(|(_, m)| m.is_finite()).map(|(k, m)| (k as f64, *m)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(3)))
                .map_err(err)?
                .label(c.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
            chart
                .draw_series(
                    c.mean.iter().zip(&c.se).enumerate().filter(|(_, (m, s))| m.is_finite() && s.is_finite()).map(
                        |(k, (m, s))| ErrorBar::new_vertical(k as f64, m - s, *m, m + s, color.stroke_width(2), 8),
                    ),
                )
                .map_err(err)?;
        }
        draw_legend(&mut chart, 15)?;
    })
}

/// One turn of a conversation: the prompt and the style its rollout achieved.
pub struct Turn {
    pub prompt: String,
    pub achieved: Option<f64>,
}

/// The achieved style after each prompt of a conversation, each point labelled with its prompt.
pub fn conversation(stem: &Path, title: &str, y_label: &str, turns: &[Turn]) -> Result<Vec<PathBuf>, EvalError> {
    let values: Vec<f64> = turns.iter().filter_map(|t| t.achieved).filter(|v| v.is_finite()).collect();
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let (lo, hi) = if lo.is_finite() && hi > lo { (lo - 0.15 * (hi - lo), hi + 0.15 * (hi - lo)) } else { (0.0, 1.0) };
    let n = turns.len().max(2);
    on_both!(stem, |root| {
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.5..n as f64 + 0.5, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("turn")
            .y_desc(y_label)
            .x_labels(n)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        let pts: Vec<(f64, f64)> = turns
            .iter()
            .enumerate()
            .filter_map(|(k, t)| t.achieved.filter(|v| v.is_finite()).map(|v| ((k + 1) as f64, v)))
            .collect();
        let color = COLORS[0];
        chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2))).map_err(err)?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled()))).map_err(err)?;
        // Each point's prompt, alternately above and below it so that neighbours do not overlap.
        for (k, t) in turns.iter().enumerate() {
            let Some(v) = t.achieved.filter(|v| v.is_finite()) else { continue };
            let dy = if k % 2 == 0 { -22 } else { 10 };
            let label = format!("{}. {}", k + 1, t.prompt);
            // The last labels end at their point, so that they stay inside the plot.
            let dx = if k + 1 == turns.len() && k > 0 { -(7 * label.chars().count() as i32) } else { -30 };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(((k + 1) as f64, v)) + Text::new(label, (dx, dy), ("sans-serif", 13)),
                ))
                .map_err(err)?;
        }
    })
}

/// A labelled point of a scatter figure.
#[derive(Clone, Debug)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    /// Points of a group share a colour and a legend entry.
    pub group: String,
}

/// A scatter plot, one colour per group (PCA of embeddings; latent against true style).
pub fn scatter(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[Point],
) -> Result<Vec<PathBuf>, EvalError> {
    let (x0, x1) = padded_range(points.iter().map(|p| p.x), 0.08, (-1.0, 1.0));
    let (y0, y1) = padded_range(points.iter().map(|p| p.y), 0.08, (-1.0, 1.0));
    let mut groups: Vec<String> = Vec::new();
    for p in points {
        if !groups.contains(&p.group) {
            groups.push(p.group.clone());
        }
    }
    on_both!(stem, |root| {
        let mut chart = xy_chart(&root, title, x_label, y_label, x0..x1, y0..y1)?;
        for (i, g) in groups.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(
                    points
                        .iter()
                        .filter(|p| &p.group == g && p.x.is_finite() && p.y.is_finite())
                        .map(|p| Circle::new((p.x, p.y), 5, color.filled())),
                )
                .map_err(err)?
                .label(g.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
        }
        draw_legend(&mut chart, 14)?;
    })
}

/// One target of a two-style figure and what was achieved for it.
#[derive(Clone, Debug)]
pub struct Displacement {
    pub target: (f64, f64),
    pub achieved: (f64, f64),
    /// Achievements of a group share a colour and a legend entry (a method, a seed).
    pub group: String,
}

/// Targets (black crosses) and what was achieved for each (a dot, joined to its target by a
/// thin line), one colour per group: the achieved (height, speed) of a two-style evaluation.
pub fn displacements(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    items: &[Displacement],
) -> Result<Vec<PathBuf>, EvalError> {
    let xs = items.iter().flat_map(|d| [d.target.0, d.achieved.0]);
    let ys = items.iter().flat_map(|d| [d.target.1, d.achieved.1]);
    let (x0, x1) = padded_range(xs, 0.08, (0.0, 1.0));
    let (y0, y1) = padded_range(ys, 0.08, (0.0, 1.0));
    let mut groups: Vec<String> = Vec::new();
    for d in items {
        if !groups.contains(&d.group) {
            groups.push(d.group.clone());
        }
    }
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    on_both!(stem, |root| {
        let mut chart = xy_chart(&root, title, x_label, y_label, x0..x1, y0..y1)?;
        for (i, g) in groups.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let mine = || items.iter().filter(|d| &d.group == g && finite(d.target) && finite(d.achieved));
            chart
                .draw_series(mine().map(|d| PathElement::new(vec![d.target, d.achieved], color.mix(0.35))))
                .map_err(err)?;
            chart
                .draw_series(mine().map(|d| Circle::new(d.achieved, 4, color.filled())))
                .map_err(err)?
                .label(g.clone())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        }
        chart
            .draw_series(
                items.iter().filter(|d| finite(d.target)).map(|d| Cross::new(d.target, 6, BLACK.stroke_width(2))),
            )
            .map_err(err)?
            .label("target")
            .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(2)));
        draw_legend(&mut chart, 14)?;
    })
}

/// The first two principal components of `rows` (power iteration on the covariance).
pub fn pca2(rows: &[Vec<f32>]) -> Vec<(f64, f64)> {
    let n = rows.len();
    if n == 0 {
        return Vec::new();
    }
    let d = rows[0].len();
    let mean: Vec<f64> = (0..d).map(|k| rows.iter().map(|r| r[k] as f64).sum::<f64>() / n as f64).collect();
    let x: Vec<Vec<f64>> = rows.iter().map(|r| r.iter().zip(&mean).map(|(v, m)| *v as f64 - m).collect()).collect();
    let mut comps: Vec<Vec<f64>> = Vec::new();
    for c in 0..2 {
        // Deterministic start vector.
        let mut v: Vec<f64> = (0..d).map(|k| 1.0 + ((k * 7 + c * 3) % 11) as f64 / 11.0).collect();
        for _ in 0..200 {
            // w = Xᵀ X v, deflated against earlier components.
            let xv: Vec<f64> = x.iter().map(|r| r.iter().zip(&v).map(|(a, b)| a * b).sum()).collect();
            let mut w = vec![0.0; d];
            for (r, s) in x.iter().zip(&xv) {
                for k in 0..d {
                    w[k] += r[k] * s;
                }
            }
            for p in &comps {
                let dot: f64 = w.iter().zip(p).map(|(a, b)| a * b).sum();
                for k in 0..d {
                    w[k] -= dot * p[k];
                }
            }
            let norm = w.iter().map(|a| a * a).sum::<f64>().sqrt();
            if norm < 1e-12 {
                break;
            }
            v = w.into_iter().map(|a| a / norm).collect();
        }
        comps.push(v);
    }
    x.iter()
        .map(|r| {
            let a: f64 = r.iter().zip(&comps[0]).map(|(p, q)| p * q).sum();
            let b: f64 = r.iter().zip(&comps[1]).map(|(p, q)| p * q).sum();
            (a, b)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_are_written_as_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("tacstyle-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bars = vec![
            Bar { label: "Ours".into(), mean: 0.01, se: 0.002 },
            Bar { label: "Baseline (2)".into(), mean: 0.03, se: 0.004 },
        ];
        let files = style_error(&dir.join("err"), "style error", "m", &bars).unwrap();
        let curves = vec![Curve { label: "Ours".into(), mean: vec![0.05, 0.06, 0.07], se: vec![0.001, 0.002, 0.001] }];
        let more = relative(&dir.join("rel"), "relative", "m", &curves).unwrap();
        let pts = vec![Point { x: 0.0, y: 1.0, group: "a".into() }, Point { x: 1.0, y: 0.0, group: "b".into() }];
        let last = scatter(&dir.join("sc"), "scatter", "x", "y", &pts).unwrap();
        for f in files.iter().chain(&more).chain(&last) {
            let bytes = std::fs::read(f).unwrap();
            assert!(bytes.len() > 1000, "{} is {} bytes", f.display(), bytes.len());
            if f.extension().is_some_and(|e| e == "png") {
                assert_eq!(&bytes[1..4], b"PNG");
            } else {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg") && text.contains("Ours") || text.contains("scatter"));
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn stems_with_dots_keep_them_and_get_their_own_files() {
        let dir = std::env::temp_dir().join(format!("tacstyle-dots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bars = vec![Bar { label: "Ours".into(), mean: 0.01, se: 0.002 }];
        let a = style_error(&dir.join("sweep_fold_ours-lambda-0"), "a", "m", &bars).unwrap();
        let b = style_error(&dir.join("sweep_fold_ours-lambda-0.01"), "b", "m", &bars).unwrap();
        let names =
            |v: &[PathBuf]| v.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect::<Vec<_>>();
        assert_eq!(names(&a), ["sweep_fold_ours-lambda-0.png", "sweep_fold_ours-lambda-0.svg"]);
        assert_eq!(names(&b), ["sweep_fold_ours-lambda-0.01.png", "sweep_fold_ours-lambda-0.01.svg"]);
        assert!(a.iter().chain(&b).all(|f| f.is_file()));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_conversation_figure_labels_each_point_with_its_prompt() {
        let dir = std::env::temp_dir().join(format!("tacstyle-conv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let turns = vec![
            Turn { prompt: "wipe firmly".into(), achieved: Some(0.06) },
            Turn { prompt: "a bit more gently than before".into(), achieved: Some(0.08) },
            Turn { prompt: "never reached the sweep".into(), achieved: None },
        ];
        let files = conversation(&dir.join("conv"), "conversation", "m", &turns).unwrap();
        let svg = files.iter().find(|f| f.extension().is_some_and(|e| e == "svg")).unwrap();
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(text.contains("1. wipe firmly") && text.contains("2. a bit more gently than before"), "{text}");
        assert!(!text.contains("never reached"), "a turn without a style has no point to label");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn pca_finds_the_main_direction() {
        let rows: Vec<Vec<f32>> = (0..20).map(|i| vec![i as f32, 0.1 * (i % 3) as f32, 2.0 * i as f32]).collect();
        let p = pca2(&rows);
        let first: Vec<f64> = p.iter().map(|q| q.0).collect();
        let rising = first.windows(2).all(|w| w[1] > w[0]);
        let falling = first.windows(2).all(|w| w[1] < w[0]);
        assert!(rising || falling);
    }
}

/// A named polyline of a line figure.
#[derive(Clone, Debug)]
pub struct Line {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Lines over a shared x axis (e.g. achieved style against position along the axis, one line
/// per seed); non-finite points are left out.
pub fn lines(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line],
) -> Result<Vec<PathBuf>, EvalError> {
    let all: Vec<(f64, f64)> =
        lines.iter().flat_map(|l| l.points.iter().copied()).filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    let (x0, x1) = padded_range(all.iter().map(|p| p.0), 0.05, (0.0, 1.0));
    let (y0, y1) = padded_range(all.iter().map(|p| p.1), 0.05, (0.0, 1.0));
    on_both!(stem, |root| {
        let mut chart = xy_chart(&root, title, x_label, y_label, x0..x1, y0..y1)?;
        for (i, l) in lines.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            let pts: Vec<(f64, f64)> =
                l.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(err)?
                .label(l.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(err)?;
        }
        draw_legend(&mut chart, 14)?;
    })
}
