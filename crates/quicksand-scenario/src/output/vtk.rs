//! VTK XML snapshots for ParaView (SPEC §6.3): grains as PolyData (`.vtp`), the fluid as
//! ImageData (`.vti`), and a ParaView collection (`.pvd`) listing them by time.
//!
//! Format: VTK XML file format version 1.0, `header_type="UInt64"`, little-endian, every
//! `DataArray` inline with `format="binary"`: base64 of one stream holding the byte count
//! (UInt64) followed by the raw values, as VTK's own writer emits uncompressed data. That
//! keeps the files valid XML (parsable by any XML reader) at 4/3 of the binary size; the
//! fluid is written in Float32 (snapshots are for viewing; checkpoints keep the exact state).
//!
//! Every file is written atomically (temporary file, fsync, rename), and the `.pvd` is
//! rewritten after its new data file is in place, so ParaView or a crash never sees a
//! collection naming a truncated file.
//!
//! The writers take plain slices, in the caller's units (the runner writes model SI units
//! with the prototype time in the collection), so this module does not depend on the solvers.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;

use super::{write_atomic, OutputError};

/// One snapshot of the grains; every slice has one entry per grain.
#[derive(Clone, Copy, Debug)]
pub struct GrainFrame<'a> {
    /// Centres, m.
    pub positions: &'a [[f64; 3]],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Velocities, m/s.
    pub velocity: &'a [[f64; 3]],
    /// Total force on each grain, N.
    pub force: &'a [[f64; 3]],
    /// Number of contacts of each grain.
    pub contact_count: &'a [u32],
    /// Grain identifiers (stable across snapshots).
    pub id: &'a [u64],
}

/// One snapshot of the fluid on a regular lattice of `dims` nodes; every slice has one
/// entry per node, x fastest, then y, then z (index `i + nx (j + ny k)`, VTK's order).
#[derive(Clone, Copy, Debug)]
pub struct FluidFrame<'a> {
    /// Nodes along x, y, z.
    pub dims: [usize; 3],
    /// Position of node (0, 0, 0), m.
    pub origin: [f64; 3],
    /// Node spacing along x, y, z, m.
    pub spacing: [f64; 3],
    /// Density, kg/m³.
    pub density: &'a [f64],
    /// Pressure, Pa.
    pub pressure: &'a [f64],
    /// Velocity, m/s.
    pub velocity: &'a [[f64; 3]],
    /// Phase: 0 vapour, 1 liquid (solid nodes: either; see `solid`).
    pub phase: &'a [u8],
    /// 1 where the node lies inside a grain or wall, else 0.
    pub solid: &'a [u8],
    /// Density of the gas component, kg/m³, when the fluid has one (`bubbles.kind =
    /// "gas"`): written as `gas_density`.
    pub gas_density: Option<&'a [f64]>,
}

/// Scalar types of `DataArray`s.
trait VtkScalar: Copy {
    const NAME: &'static str;
    fn put(self, out: &mut Vec<u8>);
}

impl VtkScalar for f64 {
    const NAME: &'static str = "Float64";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}
impl VtkScalar for f32 {
    const NAME: &'static str = "Float32";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}
impl VtkScalar for u8 {
    const NAME: &'static str = "UInt8";
    fn put(self, out: &mut Vec<u8>) {
        out.push(self);
    }
}
impl VtkScalar for u32 {
    const NAME: &'static str = "UInt32";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}
impl VtkScalar for u64 {
    const NAME: &'static str = "UInt64";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}
impl VtkScalar for i64 {
    const NAME: &'static str = "Int64";
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

/// Appends `<DataArray>` with `values` (flattened tuples of `components`).
fn data_array<T: VtkScalar>(
    xml: &mut String,
    indent: &str,
    name: &str,
    components: usize,
    values: impl ExactSizeIterator<Item = T>,
) {
    let mut raw = Vec::with_capacity(8 + values.len() * std::mem::size_of::<T>());
    raw.extend_from_slice(&[0u8; 8]);
    for v in values {
        v.put(&mut raw);
    }
    let nbytes = (raw.len() - 8) as u64;
    raw[..8].copy_from_slice(&nbytes.to_le_bytes());
    let _ = write!(
        xml,
        "{indent}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{components}\" format=\"binary\">\n{indent}  ",
        T::NAME,
        escape(name)
    );
    base64::engine::general_purpose::STANDARD.encode_string(&raw, xml);
    let _ = writeln!(xml, "\n{indent}</DataArray>");
}

fn header(kind: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"{kind}\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    )
}

fn check_len(path: &Path, what: &str, len: usize, n: usize) -> Result<(), OutputError> {
    if len == n {
        Ok(())
    } else {
        Err(OutputError::Invalid {
            path: path.to_path_buf(),
            why: format!("{what} has {len} entries, expected {n}"),
        })
    }
}

/// Tuples flattened component by component.
fn flat3<T: Copy>(v: &[[T; 3]]) -> impl ExactSizeIterator<Item = T> + '_ {
    (0..v.len() * 3).map(move |k| v[k / 3][k % 3])
}

/// Writes the grains of `frame` as VTK PolyData at `path`: points at the centres (with a
/// vertex cell each, so they show without a filter; use a Glyph scaled by `radius` for
/// spheres), point data `radius`, `velocity`, `force`, `contact_count`, `id`.
pub fn write_grains_vtp(path: &Path, frame: &GrainFrame<'_>) -> Result<(), OutputError> {
    let n = frame.positions.len();
    check_len(path, "radius", frame.radius.len(), n)?;
    check_len(path, "velocity", frame.velocity.len(), n)?;
    check_len(path, "force", frame.force.len(), n)?;
    check_len(path, "contact_count", frame.contact_count.len(), n)?;
    check_len(path, "id", frame.id.len(), n)?;
    let mut xml = header("PolyData");
    let _ = writeln!(
        xml,
        "  <PolyData>\n    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n      <PointData Scalars=\"radius\" Vectors=\"velocity\">"
    );
    let ind = "        ";
    data_array(&mut xml, ind, "radius", 1, frame.radius.iter().copied());
    data_array(&mut xml, ind, "velocity", 3, flat3(frame.velocity));
    data_array(&mut xml, ind, "force", 3, flat3(frame.force));
    data_array(
        &mut xml,
        ind,
        "contact_count",
        1,
        frame.contact_count.iter().copied(),
    );
    data_array(&mut xml, ind, "id", 1, frame.id.iter().copied());
    xml.push_str("      </PointData>\n      <Points>\n");
    data_array(&mut xml, ind, "Points", 3, flat3(frame.positions));
    xml.push_str("      </Points>\n      <Verts>\n");
    data_array(&mut xml, ind, "connectivity", 1, (0..n).map(|i| i as i64));
    data_array(&mut xml, ind, "offsets", 1, (1..n + 1).map(|i| i as i64));
    xml.push_str("      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    write_atomic(path, xml.as_bytes())
}

/// Writes the fluid of `frame` as VTK ImageData at `path`, point data `density`,
/// `pressure`, `velocity` (Float32), `phase`, `solid` (UInt8), and `gas_density`
/// (Float32) when the frame has it.
pub fn write_fluid_vti(path: &Path, frame: &FluidFrame<'_>) -> Result<(), OutputError> {
    let [nx, ny, nz] = frame.dims;
    if nx == 0 || ny == 0 || nz == 0 {
        return Err(OutputError::Invalid {
            path: path.to_path_buf(),
            why: format!("lattice dimensions {nx} × {ny} × {nz} must all be positive"),
        });
    }
    if frame.spacing.iter().any(|&s| !(s > 0.0 && s.is_finite()))
        || frame.origin.iter().any(|o| !o.is_finite())
    {
        return Err(OutputError::Invalid {
            path: path.to_path_buf(),
            why: format!(
                "origin {:?} must be finite and spacing {:?} positive",
                frame.origin, frame.spacing
            ),
        });
    }
    let n = nx * ny * nz;
    check_len(path, "density", frame.density.len(), n)?;
    check_len(path, "pressure", frame.pressure.len(), n)?;
    check_len(path, "velocity", frame.velocity.len(), n)?;
    check_len(path, "phase", frame.phase.len(), n)?;
    check_len(path, "solid", frame.solid.len(), n)?;
    if let Some(g) = frame.gas_density {
        check_len(path, "gas_density", g.len(), n)?;
    }
    let extent = format!("0 {} 0 {} 0 {}", nx - 1, ny - 1, nz - 1);
    let [ox, oy, oz] = frame.origin;
    let [sx, sy, sz] = frame.spacing;
    let mut xml = header("ImageData");
    let _ = writeln!(
        xml,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{ox:e} {oy:e} {oz:e}\" \
         Spacing=\"{sx:e} {sy:e} {sz:e}\">\n    <Piece Extent=\"{extent}\">\n      \
         <PointData Scalars=\"density\" Vectors=\"velocity\">"
    );
    let ind = "        ";
    data_array(
        &mut xml,
        ind,
        "density",
        1,
        frame.density.iter().map(|&v| v as f32),
    );
    data_array(
        &mut xml,
        ind,
        "pressure",
        1,
        frame.pressure.iter().map(|&v| v as f32),
    );
    data_array(
        &mut xml,
        ind,
        "velocity",
        3,
        flat3(frame.velocity).map(|v| v as f32),
    );
    data_array(&mut xml, ind, "phase", 1, frame.phase.iter().copied());
    data_array(&mut xml, ind, "solid", 1, frame.solid.iter().copied());
    if let Some(g) = frame.gas_density {
        data_array(&mut xml, ind, "gas_density", 1, g.iter().map(|&v| v as f32));
    }
    xml.push_str("      </PointData>\n      <CellData>\n      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n");
    write_atomic(path, xml.as_bytes())
}

/// One dataset of a collection.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    /// Time of the snapshot (the runner uses prototype seconds).
    pub time: f64,
    /// File, relative to the collection's directory.
    pub file: String,
}

/// A ParaView collection (`.pvd`) listing snapshot files by time; rewritten atomically on
/// every [`PvdCollection::add`].
#[derive(Clone, Debug)]
pub struct PvdCollection {
    path: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdCollection {
    /// An empty collection to be written at `path` (nothing is written until `add`).
    pub fn new(path: &Path) -> Self {
        PvdCollection {
            path: path.to_path_buf(),
            entries: Vec::new(),
        }
    }

    /// Reloads the collection at `path` written by this module, keeping the entries with
    /// time ≤ `resume_time` (a resumed run rewrites the later ones). A missing file gives an
    /// empty collection.
    pub fn resume(path: &Path, resume_time: f64) -> Result<Self, OutputError> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Self::new(path)),
            Err(e) => return Err(OutputError::io(path, e)),
        };
        let mut entries = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if !line.trim_start().starts_with("<DataSet") {
                continue;
            }
            let bad = |why: &str| OutputError::Format {
                path: path.to_path_buf(),
                line: i + 1,
                why: why.to_string(),
            };
            let time = attribute(line, "timestep")
                .and_then(|t| t.parse::<f64>().ok())
                .ok_or_else(|| bad("DataSet without a numeric timestep"))?;
            let file = attribute(line, "file").ok_or_else(|| bad("DataSet without a file"))?;
            if time <= resume_time {
                entries.push(PvdEntry { time, file });
            }
        }
        let c = PvdCollection {
            path: path.to_path_buf(),
            entries,
        };
        c.write()?;
        Ok(c)
    }

    /// Adds `file` (relative to the collection's directory) at `time` and rewrites the
    /// collection. An entry with the same time and file is replaced, not duplicated.
    pub fn add(&mut self, time: f64, file: &str) -> Result<(), OutputError> {
        if !time.is_finite() {
            return Err(OutputError::Invalid {
                path: self.path.clone(),
                why: format!("snapshot time {time} is not finite"),
            });
        }
        self.entries.retain(|e| !(e.time == time && e.file == file));
        self.entries.push(PvdEntry {
            time,
            file: file.to_string(),
        });
        self.entries.sort_by(|a, b| a.time.total_cmp(&b.time));
        self.write()
    }

    /// The entries, by time.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// The collection file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn write(&self) -> Result<(), OutputError> {
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
             byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for e in &self.entries {
            let _ = writeln!(
                xml,
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
                e.time,
                escape(&e.file)
            );
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        write_atomic(&self.path, xml.as_bytes())
    }
}

/// XML attribute escaping.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The value of attribute `name` on a one-line element written by this module.
fn attribute(line: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = line.find(&key)? + key.len();
    let len = line[start..].find('"')?;
    Some(unescape(&line[start..start + len]))
}
