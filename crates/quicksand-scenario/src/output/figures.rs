//! The paper's Figures 7–16 (Nateghi & El Shamy 2023, Geosciences 13, 15) drawn from the
//! series of one run or overlaid for a study, in prototype units: one panel per probe
//! depth, stacked vertically; one line per scenario, labelled by the caller (e.g.
//! "S = 100 %"). Runs with bubbles add two of their own from `series/bubbles.csv`: the
//! capillary pressure and the gas volume, one panel per bubble depth.
//!
//! Rendering is pure Rust (plotters' bitmap and SVG backends), with DejaVu Sans (Bitstream
//! Vera licence, `assets/fonts/LICENSE.txt`) embedded in the binary, so figures need no
//! system library or font. Each figure is written as PNG and SVG, atomically.
//!
//! Missing series files (a run still going, a quantity not recorded) are skipped; a figure
//! with nothing to draw is not written.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::series::{depth_label, names, Quantity, Series, BUBBLES_FILE};
use super::{write_atomic, OutputError, FIGURES_DIR, SERIES_DIR};

/// Figure width, pixels.
pub const WIDTH_PX: u32 = 1000;
/// Height of one panel, pixels.
pub const PANEL_HEIGHT_PX: u32 = 300;
/// Height of the title strip, pixels.
pub const TITLE_HEIGHT_PX: u32 = 40;

/// Size in pixels of a figure with `panels` panels.
pub fn figure_size(panels: usize) -> (u32, u32) {
    (
        WIDTH_PX,
        TITLE_HEIGHT_PX + PANEL_HEIGHT_PX * panels.max(1) as u32,
    )
}

/// Turning points of γ closer than this fraction of its whole range to the previous extreme
/// are noise (DEM strains jitter), not load reversals.
pub const REVERSAL_FRACTION: f64 = 0.05;

const FONT_FAMILY: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");
static REGISTER_FONT: Once = Once::new();

fn register_font() {
    REGISTER_FONT.call_once(|| {
        // The embedded font is a fixed, tested asset: failure here is a build defect, and
        // plotters then reports a font error per figure rather than panicking.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES);
    });
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineKind {
    /// Solid line.
    Solid,
    /// Dashed line (a secondary quantity of the same scenario).
    Dashed,
    /// Markers only (one point per loading cycle).
    Markers,
}

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// Points (x, y); non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Scenario index: picks the colour.
    pub scenario: usize,
    /// Drawing style.
    pub kind: LineKind,
}

/// One panel (axes) of a figure.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Caption, e.g. "D = 2.70 m".
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Logarithmic x-axis (x ≤ 0 dropped).
    pub log_x: bool,
    /// A y range always shown (widened to fit the data), e.g. 0–1 for G/G_max.
    pub y_span: Option<(f64, f64)>,
    /// Lines.
    pub lines: Vec<Line>,
}

/// A figure: a title and panels stacked vertically.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem, e.g. `fig08_ru`.
    pub stem: String,
    /// Title.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

impl Figure {
    fn has_data(&self) -> bool {
        self.panels
            .iter()
            .any(|p| p.lines.iter().any(|l| !l.points.is_empty()))
    }
}

/// Secant shear modulus of one half loading cycle, between successive extremes of γ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleModulus {
    /// Prototype time of the extreme that closes the half cycle, s.
    pub time_s: f64,
    /// Strain amplitude of the half cycle, |Δγ|/2, %.
    pub gamma_amplitude_pct: f64,
    /// Secant modulus Δτ/Δγ, MPa.
    pub g_mpa: f64,
}

/// Secant shear moduli per half cycle from γ(t) (%) and τ(t) (kPa) sampled at the same
/// times: G = Δτ/Δγ between successive extremes (load reversals) of γ, amplitude |Δγ|/2.
/// A reversal counts once γ has come back from its extreme by [`REVERSAL_FRACTION`] of its
/// whole range, so sampling noise does not split a cycle. The quarter cycle from the start
/// to the first extreme is not a cycle and gives no modulus.
///
/// Units: Δτ [kPa] / (Δγ [%] / 100) = 100 Δτ/Δγ kPa = Δτ/Δγ / 10 MPa.
pub fn secant_moduli(time_s: &[f64], gamma_pct: &[f64], tau_kpa: &[f64]) -> Vec<CycleModulus> {
    let n = time_s.len().min(gamma_pct.len()).min(tau_kpa.len());
    let idx: Vec<usize> = (0..n)
        .filter(|&i| gamma_pct[i].is_finite() && tau_kpa[i].is_finite())
        .collect();
    if idx.len() < 3 {
        return Vec::new();
    }
    let (lo, hi) = idx
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &i| {
            (l.min(gamma_pct[i]), h.max(gamma_pct[i]))
        });
    let band = REVERSAL_FRACTION * (hi - lo);
    if band <= 0.0 {
        return Vec::new();
    }
    // Find reversals: track the running extreme in the current direction; commit it when γ
    // has moved back past the band.
    let mut extremes: Vec<usize> = Vec::new();
    let mut dir = 0i8; // +1 rising, -1 falling, 0 not yet known
    let mut cand = idx[0];
    for &i in &idx[1..] {
        let g = gamma_pct[i];
        match dir {
            0 => {
                if g >= gamma_pct[cand] + band {
                    dir = 1;
                    cand = i;
                } else if g <= gamma_pct[cand] - band {
                    dir = -1;
                    cand = i;
                }
            }
            1 => {
                if g > gamma_pct[cand] {
                    cand = i;
                } else if g <= gamma_pct[cand] - band {
                    extremes.push(cand);
                    dir = -1;
                    cand = i;
                }
            }
            _ => {
                if g < gamma_pct[cand] {
                    cand = i;
                } else if g >= gamma_pct[cand] + band {
                    extremes.push(cand);
                    dir = 1;
                    cand = i;
                }
            }
        }
    }
    extremes
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0], w[1]);
            let dg = gamma_pct[b] - gamma_pct[a];
            (dg != 0.0).then(|| CycleModulus {
                time_s: time_s[b],
                gamma_amplitude_pct: 0.5 * dg.abs(),
                g_mpa: (tau_kpa[b] - tau_kpa[a]) / dg / 10.0,
            })
        })
        .collect()
}

/// The series of one run, loaded for drawing.
struct RunData {
    label: String,
    series: Vec<(Quantity, Series)>,
    /// `series/bubbles.csv`, for runs with bubbles.
    bubbles: Option<Series>,
}

impl RunData {
    fn load(dir: &Path, label: &str) -> Result<RunData, OutputError> {
        let mut series = Vec::new();
        for q in Quantity::ALL {
            let path = q.path(dir);
            if !path.is_file() {
                continue;
            }
            series.push((q, Series::read(&path)?));
        }
        let path = dir.join(SERIES_DIR).join(BUBBLES_FILE);
        let bubbles = if path.is_file() {
            Some(Series::read(&path)?)
        } else {
            None
        };
        Ok(RunData {
            label: label.to_string(),
            series,
            bubbles,
        })
    }

    fn get(&self, q: Quantity) -> Option<&Series> {
        self.series.iter().find(|(k, _)| *k == q).map(|(_, s)| s)
    }
}

fn depth_title(d: f64) -> String {
    format!("D = {}", depth_label(d).replace('m', " m"))
}

/// Which series of a run a figure reads.
type Pick<'a> = &'a dyn Fn(&RunData) -> Option<&Series>;

/// Depths (sorted, deduplicated by label) of the `prefix` columns of `q` over all runs.
fn depths(runs: &[RunData], q: Quantity, prefix: &str) -> Vec<f64> {
    depths_of(runs, &|r| r.get(q), prefix)
}

/// [`depths`] of the series `pick` chooses.
fn depths_of(runs: &[RunData], pick: Pick<'_>, prefix: &str) -> Vec<f64> {
    let mut d: Vec<f64> = runs
        .iter()
        .filter_map(pick)
        .flat_map(|s| s.probe_columns(prefix).into_iter().map(|(d, _)| d))
        .collect();
    d.sort_by(f64::total_cmp);
    d.dedup_by(|a, b| depth_label(*a) == depth_label(*b));
    d
}

fn column_at<'a>(s: &'a Series, prefix: &str, depth: f64) -> Option<&'a [f64]> {
    s.probe_columns(prefix)
        .into_iter()
        .find(|(d, _)| depth_label(*d) == depth_label(depth))
        .map(|(_, i)| s.values[i].as_slice())
}

fn xy(t: &[f64], v: &[f64], scale: f64, offset: f64) -> Vec<(f64, f64)> {
    t.iter()
        .zip(v)
        .map(|(&t, &v)| (t, scale * (v - offset)))
        .collect()
}

/// One panel per depth of `prefix` columns of `q` against time; `scale` converts units.
fn history_panels(
    runs: &[RunData],
    q: Quantity,
    prefix: &str,
    y_label: &str,
    scale: f64,
) -> Vec<Panel> {
    panels_of(runs, &|r| r.get(q), prefix, y_label, scale)
}

/// [`history_panels`] of the series `pick` chooses.
fn panels_of(
    runs: &[RunData],
    pick: Pick<'_>,
    prefix: &str,
    y_label: &str,
    scale: f64,
) -> Vec<Panel> {
    depths_of(runs, pick, prefix)
        .into_iter()
        .enumerate()
        .map(|(p, d)| Panel {
            title: depth_title(d),
            x_label: "time [s]".into(),
            y_label: y_label.into(),
            log_x: false,
            y_span: None,
            lines: runs
                .iter()
                .enumerate()
                .filter_map(|(k, r)| {
                    let s = pick(r)?;
                    Some(Line {
                        label: if p == 0 {
                            r.label.clone()
                        } else {
                            String::new()
                        },
                        points: xy(&s.time_s, column_at(s, prefix, d)?, scale, 0.0),
                        scenario: k,
                        kind: LineKind::Solid,
                    })
                })
                .collect(),
        })
        .collect()
}

/// One panel of a single column `name` of `q` against time; `zero_start` subtracts the
/// first value (a change since the start).
fn single_panel(
    runs: &[RunData],
    q: Quantity,
    name: &str,
    title: &str,
    y_label: &str,
    scale: f64,
    zero_start: bool,
) -> Panel {
    Panel {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        log_x: false,
        y_span: None,
        lines: runs
            .iter()
            .enumerate()
            .filter_map(|(k, r)| {
                let s = r.get(q)?;
                let v = s.column(name)?;
                let v0 = if zero_start { *v.first()? } else { 0.0 };
                Some(Line {
                    label: r.label.clone(),
                    points: xy(&s.time_s, v, scale, v0),
                    scenario: k,
                    kind: LineKind::Solid,
                })
            })
            .collect(),
    }
}

/// τ interpolated linearly at the times `t` (the two files may be sampled apart).
fn resample(t_src: &[f64], v_src: &[f64], t: &[f64]) -> Vec<f64> {
    if t_src == t {
        return v_src.to_vec();
    }
    let n = t_src.len().min(v_src.len());
    t.iter()
        .map(|&x| {
            let j = t_src[..n].partition_point(|&s| s < x);
            if j < n && t_src[j] == x {
                v_src[j]
            } else if j == 0 || j >= n {
                f64::NAN
            } else {
                let (t0, t1) = (t_src[j - 1], t_src[j]);
                v_src[j - 1] + (v_src[j] - v_src[j - 1]) * (x - t0) / (t1 - t0)
            }
        })
        .collect()
}

/// (γ, τ) per run at depth `d`, on γ's times.
fn strain_stress(r: &RunData, d: f64) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let sg = r.get(Quantity::ShearStrain)?;
    let st = r.get(Quantity::ShearStress)?;
    let g = column_at(sg, names::GAMMA, d)?;
    let tau = resample(&st.time_s, column_at(st, names::TAU_XZ, d)?, &sg.time_s);
    Some((sg.time_s.clone(), g.to_vec(), tau))
}

fn build_figures(runs: &[RunData]) -> Vec<Figure> {
    let mut figs = Vec::new();
    figs.push(Figure {
        stem: "fig07_motion".into(),
        title: "Input motion at the base (prototype)".into(),
        panels: vec![
            single_panel(
                runs,
                Quantity::Motion,
                names::ACCEL_G,
                "Base acceleration",
                "acceleration [g]",
                1.0,
                false,
            ),
            single_panel(
                runs,
                Quantity::Motion,
                names::VELOCITY_M_S,
                "Base velocity",
                "velocity [m/s]",
                1.0,
                false,
            ),
        ],
    });
    figs.push(Figure {
        stem: "fig08_ru".into(),
        title: "Excess pore pressure ratio".into(),
        panels: history_panels(runs, Quantity::Ru, names::RU, "r_u [-]", 1.0),
    });
    figs.push(Figure {
        stem: "fig09_effective_stress".into(),
        title: "Vertical effective stress".into(),
        panels: history_panels(
            runs,
            Quantity::EffectiveStress,
            names::SIGMA_ZZ,
            "σ'_zz [kPa]",
            1.0,
        ),
    });
    let shear_depths = depths(runs, Quantity::ShearStrain, names::GAMMA);
    figs.push(Figure {
        stem: "fig10_stress_strain".into(),
        title: "Shear stress–strain loops".into(),
        panels: shear_depths
            .iter()
            .enumerate()
            .map(|(p, &d)| Panel {
                title: depth_title(d),
                x_label: "γ [%]".into(),
                y_label: "τ_xz [kPa]".into(),
                log_x: false,
                y_span: None,
                lines: runs
                    .iter()
                    .enumerate()
                    .filter_map(|(k, r)| {
                        let (_, g, tau) = strain_stress(r, d)?;
                        Some(Line {
                            label: if p == 0 {
                                r.label.clone()
                            } else {
                                String::new()
                            },
                            points: g.into_iter().zip(tau).collect(),
                            scenario: k,
                            kind: LineKind::Solid,
                        })
                    })
                    .collect(),
            })
            .collect(),
    });
    figs.push(Figure {
        stem: "fig11_modulus_reduction".into(),
        title: "Shear modulus reduction (secant modulus per half cycle)".into(),
        panels: shear_depths
            .iter()
            .enumerate()
            .map(|(p, &d)| Panel {
                title: depth_title(d),
                x_label: "γ amplitude [%]".into(),
                y_label: "G/G_max [-]".into(),
                log_x: true,
                y_span: Some((0.0, 1.0)),
                lines: runs
                    .iter()
                    .enumerate()
                    .filter_map(|(k, r)| {
                        let (t, g, tau) = strain_stress(r, d)?;
                        let m = secant_moduli(&t, &g, &tau);
                        let g_max = m.iter().map(|c| c.g_mpa).fold(f64::NAN, f64::max);
                        Some(Line {
                            label: if p == 0 {
                                r.label.clone()
                            } else {
                                String::new()
                            },
                            points: m
                                .iter()
                                .map(|c| (c.gamma_amplitude_pct, c.g_mpa / g_max))
                                .collect(),
                            scenario: k,
                            kind: LineKind::Markers,
                        })
                    })
                    .collect(),
            })
            .collect(),
    });
    figs.push(Figure {
        stem: "fig12_settlement".into(),
        title: "Settlement of the deposit surface".into(),
        panels: vec![single_panel(
            runs,
            Quantity::Settlement,
            names::SETTLEMENT_M,
            "Surface",
            "settlement [m]",
            1.0,
            false,
        )],
    });
    figs.push(Figure {
        stem: "fig13_acceleration".into(),
        title: "Mean grain acceleration in the shaking direction".into(),
        panels: history_panels(runs, Quantity::Acceleration, names::ACCEL, "a_x [g]", 1.0),
    });
    figs.push(Figure {
        stem: "fig14_saturation".into(),
        title: "Degree of saturation".into(),
        panels: history_panels(runs, Quantity::Saturation, names::S, "S [%]", 100.0),
    });
    figs.push(Figure {
        stem: "fig15_saturation_change".into(),
        title: "Change of the degree of saturation of the deposit".into(),
        panels: vec![single_panel(
            runs,
            Quantity::Saturation,
            names::S_TOTAL,
            "Whole deposit",
            "S − S(0) [%]",
            100.0,
            true,
        )],
    });
    let mut cn = history_panels(
        runs,
        Quantity::Coordination,
        names::CN,
        "coordination number [-]",
        1.0,
    );
    for panel in &mut cn {
        let d = depths(runs, Quantity::Coordination, names::CN)
            .into_iter()
            .find(|&d| depth_title(d) == panel.title);
        let Some(d) = d else { continue };
        for (k, r) in runs.iter().enumerate() {
            let Some(s) = r.get(Quantity::Coordination) else {
                continue;
            };
            let Some(v) = column_at(s, names::CN_MECH, d) else {
                continue;
            };
            let first = panel.lines.first().is_some_and(|l| !l.label.is_empty());
            panel.lines.push(Line {
                label: if first {
                    format!("{} (mechanical)", r.label)
                } else {
                    String::new()
                },
                points: xy(&s.time_s, v, 1.0, 0.0),
                scenario: k,
                kind: LineKind::Dashed,
            });
        }
    }
    figs.push(Figure {
        stem: "fig16_coordination".into(),
        title: "Coordination number (dashed: without rattlers)".into(),
        panels: cn,
    });
    // Runs with bubbles (series/bubbles.csv): what holds each bubble, per bubble depth.
    let bubbles: Pick<'_> = &|r| r.bubbles.as_ref();
    figs.push(Figure {
        stem: "bubbles_capillary".into(),
        title: "Bubbles: capillary pressure p_g − p_l".into(),
        panels: panels_of(runs, bubbles, "capillary_kpa", "p_c [kPa]", 1.0),
    });
    figs.push(Figure {
        stem: "bubbles_gas_volume".into(),
        title: "Bubbles: gas volume (prototype)".into(),
        panels: panels_of(runs, bubbles, "gas_volume", "V_gas [m³]", 1.0),
    });
    figs
}

/// Draws the figures of one run directory (`dir/series/*.csv`) into `dir/figures/`, with
/// `label` in the legends. Returns the files written (PNG and SVG).
pub fn draw_run(dir: &Path, label: &str) -> Result<Vec<PathBuf>, OutputError> {
    draw_study(
        &[(dir.to_path_buf(), label.to_string())],
        &dir.join(FIGURES_DIR),
    )
}

/// Draws the figures of several runs (directory, legend label) overlaid, one line per run,
/// into `out_dir`. Returns the files written (PNG and SVG).
pub fn draw_study(runs: &[(PathBuf, String)], out_dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let data = runs
        .iter()
        .map(|(d, l)| RunData::load(d, l))
        .collect::<Result<Vec<_>, _>>()?;
    let mut written = Vec::new();
    for fig in build_figures(&data) {
        if !fig.has_data() {
            continue;
        }
        let png = out_dir.join(format!("{}.png", fig.stem));
        render_png(&fig, &png)?;
        written.push(png);
        let svg = out_dir.join(format!("{}.svg", fig.stem));
        render_svg(&fig, &svg)?;
        written.push(svg);
    }
    Ok(written)
}

/// Renders `fig` as a PNG of [`figure_size`] at `path`.
pub fn render_png(fig: &Figure, path: &Path) -> Result<(), OutputError> {
    register_font();
    let (w, h) = figure_size(fig.panels.len());
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(&root, fig).map_err(|why| plot_error(path, why))?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc
            .write_header()
            .map_err(|e| plot_error(path, e.to_string()))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| plot_error(path, e.to_string()))?;
        writer
            .finish()
            .map_err(|e| plot_error(path, e.to_string()))?;
    }
    write_atomic(path, &bytes)
}

/// Renders `fig` as an SVG of [`figure_size`] at `path`.
pub fn render_svg(fig: &Figure, path: &Path) -> Result<(), OutputError> {
    register_font();
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, figure_size(fig.panels.len())).into_drawing_area();
        draw(&root, fig).map_err(|why| plot_error(path, why))?;
    }
    write_atomic(path, svg.as_bytes())
}

fn plot_error(path: &Path, why: String) -> OutputError {
    OutputError::Plot {
        path: path.to_path_buf(),
        why,
    }
}

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let (title, body) = root.split_vertically(TITLE_HEIGHT_PX);
    let style = TextStyle::from((FONT_FAMILY, 22).into_font())
        .color(&BLACK)
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
    title
        .draw_text(
            &fig.title,
            &style,
            ((WIDTH_PX / 2) as i32, (TITLE_HEIGHT_PX / 2) as i32),
        )
        .map_err(err)?;
    let areas = body.split_evenly((fig.panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(err)
}

/// Finite points of a line, with x → log10 x on a logarithmic axis.
fn plotted(line: &Line, log_x: bool) -> Vec<(f64, f64)> {
    line.points
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_x || *x > 0.0))
        .map(|&(x, y)| if log_x { (x.log10(), y) } else { (x, y) })
        .collect()
}

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    (lo - pad * span, hi + pad * span)
}

fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String> {
    let lines: Vec<(&Line, Vec<(f64, f64)>)> = panel
        .lines
        .iter()
        .map(|l| (l, plotted(l, panel.log_x)))
        .collect();
    let all = || lines.iter().flat_map(|(_, p)| p.iter());
    // Time axes end at the data; loops and scatter get a margin so no point sits on a frame.
    let pad_x = !panel.x_label.starts_with("time");
    let (x0, x1) = range(all().map(|p| p.0), if pad_x { 0.05 } else { 0.0 });
    let span = panel.y_span.map(|(a, b)| [a, b]).unwrap_or([f64::NAN; 2]);
    let (y0, y1) = range(
        all()
            .map(|p| p.1)
            .chain(span.into_iter().filter(|v| v.is_finite())),
        0.08,
    );
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(20)
        .caption(&panel.title, (FONT_FAMILY, 16))
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let log_x = panel.log_x;
    // Ticks within round-off of zero (3.5e-18) print as 0.
    let (zx, zy) = (1e-9 * (x1 - x0), 1e-9 * (y1 - y0));
    let x_fmt = move |v: &f64| {
        if log_x {
            tick(10f64.powf(*v))
        } else if v.abs() < zx {
            "0".to_string()
        } else {
            tick(*v)
        }
    };
    let y_fmt = move |v: &f64| {
        if v.abs() < zy {
            "0".to_string()
        } else {
            tick(*v)
        }
    };
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT_FAMILY, 13))
        .axis_desc_style((FONT_FAMILY, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let mut labelled = false;
    for (line, pts) in lines {
        if pts.is_empty() {
            continue;
        }
        let color = PALETTE[line.scenario % PALETTE.len()];
        let style = color.stroke_width(2);
        let anno = match line.kind {
            LineKind::Solid => chart.draw_series(LineSeries::new(pts, style)),
            LineKind::Dashed => chart.draw_series(DashedLineSeries::new(pts, 8, 5, style)),
            LineKind::Markers => {
                chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, color.filled())))
            }
        }
        .map_err(err)?;
        if !line.label.is_empty() {
            labelled = true;
            let kind = line.kind;
            anno.label(line.label.as_str()).legend(move |(x, y)| {
                let end = if kind == LineKind::Dashed {
                    x + 10
                } else {
                    x + 20
                };
                PathElement::new(vec![(x, y), (end, y)], color.stroke_width(2))
            });
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT_FAMILY, 13))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}
