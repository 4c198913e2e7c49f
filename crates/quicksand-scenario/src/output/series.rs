//! Streaming CSV time series (SPEC §6.3): one file per quantity, `DIR/series/<stem>.csv`,
//! header `time_s,<name> [<unit>],...`, first column the prototype time in seconds, one
//! column per probe depth (labelled `{:.2}m`, e.g. `ru_0.60m`).
//!
//! Durability: each row is formatted into a buffer and handed to the OS with a single
//! `write(2)` on the unbuffered `File`. Once `push` returns, the row is in the kernel's page
//! cache and survives any crash of the process (panic, kill, out of memory); only a power
//! loss or kernel crash could lose it, which would need an fsync per row and is not worth
//! its cost for a time series. A `BufWriter` flushed per row would do the same one write
//! per row with an extra copy; the explicit buffer makes "one row, one write" visible. Rows
//! are small and sampled every many LBM steps, so the system call costs nothing against a
//! step. The reader drops a torn last line, so even a power loss leaves a readable file.
//!
//! Numbers are written in the shortest form that parses back to the same `f64` (Rust's
//! `Display`, or `LowerExp` for very small or large magnitudes), so a series round-trips
//! exactly; `NaN` and `inf` are written as such (readable by Rust, NumPy and pandas).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::{OutputError, SERIES_DIR};

/// The bubbles' budget under `series/` (runs with bubbles only; written by
/// `run::bubbles`, drawn by the figures).
pub const BUBBLES_FILE: &str = "bubbles.csv";

/// Name of the first column: prototype time in seconds.
pub const TIME_COLUMN: &str = "time_s";

/// One data column of a series: a name and its unit, written `name [unit]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// Column name, e.g. `ru_0.60m`.
    pub name: String,
    /// Unit, e.g. `kPa`, `-` for dimensionless.
    pub unit: String,
}

impl Column {
    /// A column `name [unit]`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Column {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// The header cell, `name [unit]`.
    pub fn header(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }
}

/// The label of a probe depth in column names, `{:.2}m` (0.6 → `0.60m`).
pub fn depth_label(depth_m: f64) -> String {
    format!("{depth_m:.2}m")
}

/// A per-depth column name, `<prefix>_<depth>`, e.g. `probe_column("ru", 0.6)` = `ru_0.60m`.
pub fn probe_column(prefix: &str, depth_m: f64) -> String {
    format!("{prefix}_{}", depth_label(depth_m))
}

/// The depth of a per-depth column `<prefix>_<d>m`, or `None` when `name` is not one
/// (`cn_mech_0.60m` is not a `cn` column: its rest does not parse as a depth).
pub fn column_depth(name: &str, prefix: &str) -> Option<f64> {
    let rest = name.strip_prefix(prefix)?.strip_prefix('_')?;
    let d = rest.strip_suffix('m')?;
    d.parse::<f64>().ok().filter(|d| d.is_finite())
}

/// Column prefixes and names shared by the runner (which writes) and the plotter (which
/// reads). Per-depth columns are `<PREFIX>_<depth>` via [`probe_column`].
pub mod names {
    /// motion.csv: base acceleration, g.
    pub const ACCEL_G: &str = "accel_g";
    /// motion.csv: base velocity, m/s.
    pub const VELOCITY_M_S: &str = "velocity_m_s";
    /// pore_pressure.csv: excess pore pressure u_e per depth, kPa.
    pub const UE: &str = "ue";
    /// ru.csv: excess pore pressure ratio u_e/σ'_v0 per depth.
    pub const RU: &str = "ru";
    /// effective_stress.csv: vertical effective stress σ'_zz per depth, kPa.
    pub const SIGMA_ZZ: &str = "sigma_zz";
    /// shear_stress.csv: τ_xz per depth, kPa.
    pub const TAU_XZ: &str = "tau_xz";
    /// shear_strain.csv: γ per depth, %.
    pub const GAMMA: &str = "gamma";
    /// settlement.csv: mean settlement of the deposit surface, m (positive down).
    pub const SETTLEMENT_M: &str = "settlement_m";
    /// acceleration.csv: mean grain x-acceleration per depth, g.
    pub const ACCEL: &str = "accel";
    /// saturation.csv: degree of saturation per depth.
    pub const S: &str = "S";
    /// saturation.csv: degree of saturation of the whole deposit.
    pub const S_TOTAL: &str = "S_total";
    /// coordination.csv: coordination number per depth.
    pub const CN: &str = "cn";
    /// coordination.csv: mechanical coordination number (rattlers excluded) per depth.
    pub const CN_MECH: &str = "cn_mech";
    /// health.csv: relative drift of the fluid mass.
    pub const MASS_DRIFT: &str = "mass_drift";
    /// health.csv: largest lattice velocity / c_s.
    pub const MACH_MAX: &str = "mach_max";
    /// health.csv: kinetic energy of the grains, J (prototype).
    pub const KINETIC_ENERGY_J: &str = "kinetic_energy_j";
    /// health.csv: LBM steps per wall-clock second.
    pub const LBM_STEPS_PER_S: &str = "lbm_steps_per_s";
}

/// The quantities a run records, one file each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Base motion: acceleration (g) and velocity (m/s), prototype (Fig. 7).
    Motion,
    /// Excess pore pressure per depth, kPa.
    PorePressure,
    /// Excess pore pressure ratio per depth (Fig. 8).
    Ru,
    /// Vertical effective stress σ'_zz per depth, kPa (Fig. 9).
    EffectiveStress,
    /// Shear stress τ_xz per depth, kPa (Fig. 10).
    ShearStress,
    /// Shear strain γ per depth, % (Figs. 10–11).
    ShearStrain,
    /// Surface settlement, m (Fig. 12).
    Settlement,
    /// Mean grain x-acceleration per depth, g (Fig. 13).
    Acceleration,
    /// Degree of saturation per depth and total (Figs. 14–15).
    Saturation,
    /// Coordination numbers per depth (Fig. 16).
    Coordination,
    /// Run health: mass drift, Mach, kinetic energy, throughput.
    Health,
}

impl Quantity {
    /// Every quantity, in file order.
    pub const ALL: [Quantity; 11] = [
        Quantity::Motion,
        Quantity::PorePressure,
        Quantity::Ru,
        Quantity::EffectiveStress,
        Quantity::ShearStress,
        Quantity::ShearStrain,
        Quantity::Settlement,
        Quantity::Acceleration,
        Quantity::Saturation,
        Quantity::Coordination,
        Quantity::Health,
    ];

    /// File stem, e.g. `pore_pressure`.
    pub fn stem(self) -> &'static str {
        match self {
            Quantity::Motion => "motion",
            Quantity::PorePressure => "pore_pressure",
            Quantity::Ru => "ru",
            Quantity::EffectiveStress => "effective_stress",
            Quantity::ShearStress => "shear_stress",
            Quantity::ShearStrain => "shear_strain",
            Quantity::Settlement => "settlement",
            Quantity::Acceleration => "acceleration",
            Quantity::Saturation => "saturation",
            Quantity::Coordination => "coordination",
            Quantity::Health => "health",
        }
    }

    /// The file of this quantity in a run directory: `run_dir/series/<stem>.csv`.
    pub fn path(self, run_dir: &Path) -> PathBuf {
        run_dir
            .join(SERIES_DIR)
            .join(format!("{}.csv", self.stem()))
    }

    /// The data columns (after `time_s`) for probes at `depths_m` (prototype metres).
    pub fn columns(self, depths_m: &[f64]) -> Vec<Column> {
        use names::*;
        let per_depth = |prefix: &str, unit: &str| -> Vec<Column> {
            depths_m
                .iter()
                .map(|&d| Column::new(probe_column(prefix, d), unit))
                .collect()
        };
        match self {
            Quantity::Motion => vec![Column::new(ACCEL_G, "g"), Column::new(VELOCITY_M_S, "m/s")],
            Quantity::PorePressure => per_depth(UE, "kPa"),
            Quantity::Ru => per_depth(RU, "-"),
            Quantity::EffectiveStress => per_depth(SIGMA_ZZ, "kPa"),
            Quantity::ShearStress => per_depth(TAU_XZ, "kPa"),
            Quantity::ShearStrain => per_depth(GAMMA, "%"),
            Quantity::Settlement => vec![Column::new(SETTLEMENT_M, "m")],
            Quantity::Acceleration => per_depth(ACCEL, "g"),
            Quantity::Saturation => {
                let mut c = per_depth(S, "-");
                c.push(Column::new(S_TOTAL, "-"));
                c
            }
            Quantity::Coordination => {
                let mut c = per_depth(CN, "-");
                c.extend(per_depth(CN_MECH, "-"));
                c
            }
            Quantity::Health => vec![
                Column::new(MASS_DRIFT, "-"),
                Column::new(MACH_MAX, "-"),
                Column::new(KINETIC_ENERGY_J, "J"),
                Column::new(LBM_STEPS_PER_S, "1/s"),
            ],
        }
    }
}

/// The header line (without newline) of a series with `columns`.
pub fn header_line(columns: &[Column]) -> String {
    let mut h = String::from(TIME_COLUMN);
    for c in columns {
        h.push(',');
        h.push_str(&c.header());
    }
    h
}

/// Appends `x` in its shortest round-trip form.
fn push_number(out: &mut String, x: f64) {
    use std::fmt::Write as _;
    let a = x.abs();
    // Display never uses an exponent: 1e-300 would print 300 zeros.
    if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        let _ = write!(out, "{x}");
    } else {
        let _ = write!(out, "{x:e}");
    }
}

/// Streams rows of one series to its CSV file; each row reaches the OS before `push`
/// returns (see the module comment).
#[derive(Debug)]
pub struct SeriesWriter {
    path: PathBuf,
    file: File,
    ncols: usize,
    last_time: Option<f64>,
    line: String,
}

impl SeriesWriter {
    /// Creates (or truncates) `path` and writes the header. Parent directories are made.
    pub fn create(path: &Path, columns: &[Column]) -> Result<Self, OutputError> {
        let header = Self::checked_header(path, columns)?;
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| OutputError::io(parent, e))?;
        }
        let mut file = File::create(path).map_err(|e| OutputError::io(path, e))?;
        file.write_all(format!("{header}\n").as_bytes())
            .map_err(|e| OutputError::io(path, e))?;
        Ok(SeriesWriter {
            path: path.to_path_buf(),
            file,
            ncols: columns.len(),
            last_time: None,
            line: String::new(),
        })
    }

    /// Reopens `path` to continue a resumed run: checks that its header is the one for
    /// `columns`, cuts every row with time > `resume_time_s` (and a torn last line), and
    /// appends after what is left. The next row pushed must be later than the last kept,
    /// so the series continues without duplicates or gaps. A missing or empty file is
    /// created as by [`SeriesWriter::create`].
    pub fn resume(
        path: &Path,
        columns: &[Column],
        resume_time_s: f64,
    ) -> Result<Self, OutputError> {
        let expected = Self::checked_header(path, columns)?;
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Self::create(path, columns)
            }
            Err(e) => return Err(OutputError::io(path, e)),
        };
        let Some(header_end) = bytes.iter().position(|&b| b == b'\n') else {
            // Empty, or a header torn before its newline: nothing worth keeping.
            return Self::create(path, columns);
        };
        let found = String::from_utf8_lossy(&bytes[..header_end])
            .trim_end_matches('\r')
            .to_string();
        if found != expected {
            return Err(OutputError::HeaderMismatch {
                path: path.to_path_buf(),
                expected,
                found,
            });
        }
        // Keep complete rows with time <= resume time; stop at the first later or torn one.
        let mut keep = header_end + 1;
        let mut last_time = None;
        while keep < bytes.len() {
            let Some(len) = bytes[keep..].iter().position(|&b| b == b'\n') else {
                break;
            };
            let line = String::from_utf8_lossy(&bytes[keep..keep + len]);
            let t = line
                .split(',')
                .next()
                .and_then(|s| s.trim().parse::<f64>().ok());
            match t {
                Some(t) if t <= resume_time_s => {
                    last_time = Some(t);
                    keep += len + 1;
                }
                _ => break,
            }
        }
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| OutputError::io(path, e))?;
        file.set_len(keep as u64)
            .map_err(|e| OutputError::io(path, e))?;
        drop(file);
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| OutputError::io(path, e))?;
        Ok(SeriesWriter {
            path: path.to_path_buf(),
            file,
            ncols: columns.len(),
            last_time,
            line: String::new(),
        })
    }

    /// Reopens `path` to continue a resumed run after exactly `rows` data rows (the count a
    /// checkpoint recorded): checks the header, keeps it and the first `rows` complete rows,
    /// cuts everything after them (rows written after the checkpoint, a torn last line) and
    /// appends there. A file holding fewer complete rows has lost output written before the
    /// checkpoint, so the series could not continue without a gap: that is an error.
    pub fn resume_rows(path: &Path, columns: &[Column], rows: u64) -> Result<Self, OutputError> {
        let expected = Self::checked_header(path, columns)?;
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && rows == 0 => {
                return Self::create(path, columns)
            }
            Err(e) => return Err(OutputError::io(path, e)),
        };
        let lost = |found: u64| OutputError::Invalid {
            path: path.to_path_buf(),
            why: format!(
                "holds {found} complete rows but the checkpoint was written after {rows}: \
                 output from before the checkpoint is missing, so the series cannot continue \
                 without a gap"
            ),
        };
        let Some(header_end) = bytes.iter().position(|&b| b == b'\n') else {
            return if rows == 0 {
                Self::create(path, columns)
            } else {
                Err(lost(0))
            };
        };
        let found = String::from_utf8_lossy(&bytes[..header_end])
            .trim_end_matches('\r')
            .to_string();
        if found != expected {
            return Err(OutputError::HeaderMismatch {
                path: path.to_path_buf(),
                expected,
                found,
            });
        }
        let mut keep = header_end + 1;
        let mut last_time = None;
        for n in 0..rows {
            let Some(len) = bytes[keep..].iter().position(|&b| b == b'\n') else {
                return Err(lost(n));
            };
            let line = String::from_utf8_lossy(&bytes[keep..keep + len]);
            let t = line
                .split(',')
                .next()
                .and_then(|s| s.trim().parse::<f64>().ok())
                .ok_or_else(|| OutputError::Format {
                    path: path.to_path_buf(),
                    line: n as usize + 2,
                    why: format!("no time in {line:?}"),
                })?;
            last_time = Some(t);
            keep += len + 1;
        }
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| OutputError::io(path, e))?;
        file.set_len(keep as u64)
            .map_err(|e| OutputError::io(path, e))?;
        drop(file);
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| OutputError::io(path, e))?;
        Ok(SeriesWriter {
            path: path.to_path_buf(),
            file,
            ncols: columns.len(),
            last_time,
            line: String::new(),
        })
    }

    fn checked_header(path: &Path, columns: &[Column]) -> Result<String, OutputError> {
        for c in columns {
            let bad = |s: &str| s.is_empty() || s.contains([',', '[', ']', '\n', '\r', '"']);
            if bad(&c.name) || c.unit.contains([',', '[', ']', '\n', '\r', '"']) {
                return Err(OutputError::Invalid {
                    path: path.to_path_buf(),
                    why: format!(
                        "column {:?} [{:?}]: names must be non-empty and free of , [ ] \" and newlines",
                        c.name, c.unit
                    ),
                });
            }
        }
        Ok(header_line(columns))
    }

    /// Writes one row: `time_s` (prototype seconds) and one value per column. Times must
    /// increase strictly, so a resumed run cannot duplicate a row.
    pub fn push(&mut self, time_s: f64, values: &[f64]) -> Result<(), OutputError> {
        if values.len() != self.ncols {
            return Err(OutputError::Invalid {
                path: self.path.clone(),
                why: format!("{} values for {} columns", values.len(), self.ncols),
            });
        }
        if !time_s.is_finite() || self.last_time.is_some_and(|t| time_s <= t) {
            return Err(OutputError::Invalid {
                path: self.path.clone(),
                why: format!(
                    "time {time_s} s does not follow the last row's {:?} s",
                    self.last_time
                ),
            });
        }
        self.line.clear();
        push_number(&mut self.line, time_s);
        for &v in values {
            self.line.push(',');
            push_number(&mut self.line, v);
        }
        self.line.push('\n');
        self.file
            .write_all(self.line.as_bytes())
            .map_err(|e| OutputError::io(&self.path, e))?;
        self.last_time = Some(time_s);
        Ok(())
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Time of the last row in the file, if any.
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }
}

/// A series read back from its CSV file.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The file read.
    pub path: PathBuf,
    /// The data columns (after `time_s`).
    pub columns: Vec<Column>,
    /// Prototype time of each row, s.
    pub time_s: Vec<f64>,
    /// `values[c][row]`: column-major data, one vector per column.
    pub values: Vec<Vec<f64>>,
    /// Whether a torn last line (a crash mid-write, or a run still writing) was dropped.
    pub dropped_partial_line: bool,
}

impl Series {
    /// Reads a series file. A last line that is incomplete (no newline, a wrong number of
    /// fields, or an unparsable number) is dropped and flagged; the same defect on an
    /// earlier line is an error naming the line.
    pub fn read(path: &Path) -> Result<Series, OutputError> {
        let text = std::fs::read(path).map_err(|e| OutputError::io(path, e))?;
        let text = String::from_utf8_lossy(&text);
        Self::parse(path, &text)
    }

    /// Parses the text of a series file (see [`Series::read`]); `path` names it in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Series, OutputError> {
        let fmt = |line: usize, why: String| OutputError::Format {
            path: path.to_path_buf(),
            line,
            why,
        };
        let complete = text.ends_with('\n');
        let lines: Vec<&str> = text.lines().collect();
        let Some(header) = lines.first().filter(|_| complete || lines.len() > 1) else {
            return Err(fmt(1, "no header line".into()));
        };
        let mut cells = header.trim_end_matches('\r').split(',');
        if cells.next().map(str::trim) != Some(TIME_COLUMN) {
            return Err(fmt(1, format!("the first column must be {TIME_COLUMN:?}")));
        }
        let mut columns = Vec::new();
        for cell in cells {
            let cell = cell.trim();
            let (name, unit) = match cell.strip_suffix(']').and_then(|c| c.rsplit_once(" [")) {
                Some((n, u)) => (n.trim(), u),
                None => (cell, ""),
            };
            columns.push(Column::new(name, unit));
        }
        let mut series = Series {
            path: path.to_path_buf(),
            values: vec![Vec::new(); columns.len()],
            columns,
            time_s: Vec::new(),
            dropped_partial_line: false,
        };
        let mut row = Vec::with_capacity(series.columns.len() + 1);
        for (i, line) in lines.iter().enumerate().skip(1) {
            let is_last = i + 1 == lines.len();
            let line = line.trim_end_matches('\r');
            if line.trim().is_empty() && is_last {
                continue;
            }
            row.clear();
            let mut bad = None;
            for cell in line.split(',') {
                match cell.trim().parse::<f64>() {
                    Ok(v) => row.push(v),
                    Err(_) => {
                        bad = Some(format!("{:?} is not a number", cell.trim()));
                        break;
                    }
                }
            }
            if bad.is_none() && row.len() != series.columns.len() + 1 {
                bad = Some(format!(
                    "{} fields, the header has {}",
                    row.len(),
                    series.columns.len() + 1
                ));
            }
            let torn = is_last && !complete;
            if bad.is_none() && !torn {
                series.time_s.push(row[0]);
                for (col, &v) in series.values.iter_mut().zip(&row[1..]) {
                    col.push(v);
                }
            } else if is_last {
                // A torn last line may still parse (a number cut short): drop it anyway.
                series.dropped_partial_line = true;
            } else {
                return Err(fmt(i + 1, bad.unwrap_or_default()));
            }
        }
        Ok(series)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Index of the column called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// The values of the column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index_of(name).map(|i| self.values[i].as_slice())
    }

    /// The per-depth columns `<prefix>_<d>m`: (depth in m, column index), by depth.
    pub fn probe_columns(&self, prefix: &str) -> Vec<(f64, usize)> {
        let mut v: Vec<(f64, usize)> = self
            .columns
            .iter()
            .enumerate()
            .filter_map(|(i, c)| column_depth(&c.name, prefix).map(|d| (d, i)))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }
}
