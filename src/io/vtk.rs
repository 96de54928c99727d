//! VTK output of fibre-network frames for ParaView.
//!
//! This module owns the on-disk visualisation format: one XML PolyData file
//! (`.vtp`) per output frame and a ParaView collection (`.pvd`) that ties the
//! frames to simulation time.  It knows nothing about the simulation itself;
//! callers hand it borrowed slices in a [`VtkFrame`] plus the CSR fibre
//! offsets, and it guarantees that a file either appears complete under its
//! final name or not at all.
//!
//! Layout of a `.vtp` file:
//! * points are the current node positions (nm);
//! * cells are the intact material ([`intact_cells`]): a fibre is cut into one
//!   polyline (`Lines`) per run of consecutive nodes still joined by an intact
//!   bond to the next node, a run of one node is a vertex (`Verts`), and every
//!   intact crosslink bond is a two-point line of its own.  A frame without
//!   bond information ([`VtkFrame::intact`] = `None`, e.g. a scene without
//!   bonds) draws each fibre whole;
//! * point data: `displacement`, `velocity`, `force` (3 × Float64),
//!   `damage` (Float64), `fibre` (UInt32) and any scalars the effects add
//!   (e.g. `bending_zJ`);
//! * cell data: `fibre` (UInt32; of a crosslink, the fibre of its lower-numbered
//!   node) and `kind` (UInt8: [`CellKind::Fibre`] = 0 for a piece of fibre,
//!   [`CellKind::Crosslink`] = 1 for a crosslink bond).  VTK numbers PolyData
//!   cells verts first, then lines, so the cell arrays follow that order: the
//!   vertices, the fibre polylines in fibre order, then the crosslinks.
//!
//! Float data is written as uncompressed little-endian base64 binary, streamed
//! array by array into the file: the bytes `vtkio`'s writer gives for the same
//! model (checked in the tests), without holding the encoded document in
//! memory; vtkio stays the reader (studies, Python). The files round-trip
//! bit-exactly through VTK 9's `vtkXMLPolyDataReader` (checked by
//! `tests/vtk_readback.rs`).

use nalgebra::Vector3;
use std::io::Write;
use std::path::{Component, Path, PathBuf};

/// One output frame of a fibre network.
pub struct VtkFrame<'a> {
    /// Simulation time, ns.
    pub time: f64,
    /// Current positions, nm.
    pub positions: &'a [Vector3<f64>],
    /// Reference positions, nm: the frame's `displacement` is `positions − reference`,
    /// computed as it is written (never held as an array of its own).
    pub reference: &'a [Vector3<f64>],
    /// Velocity, nm/ns.
    pub velocity: &'a [Vector3<f64>],
    /// Total force, pN.
    pub force: &'a [Vector3<f64>],
    /// Damage in 0..1 per node.
    pub damage: &'a [f64],
    /// Fibre id per node.
    pub fibre: &'a [u32],
    /// Which bonds are intact, for cells that follow them; `None` draws every
    /// fibre as one polyline.
    pub intact: Option<Intact<'a>>,
    /// Further per-node scalars the effects provide (name, one value per node).
    pub extra: &'a [(String, Vec<f64>)],
}

/// The intact bonds of a frame, as plain data.
#[derive(Debug, Clone, Copy)]
pub struct Intact<'a> {
    /// Per node: whether the bond between this node and the next node of its
    /// fibre is intact (`false` when there is no such bond).  Ignored on the
    /// last node of each fibre.
    pub next_intact: &'a [bool],
    /// Node pairs of the intact crosslink bonds.
    pub crosslinks: &'a [(u32, u32)],
}

/// What a cell stands for (the `kind` cell array).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum CellKind {
    /// A piece of fibre: a polyline, or a vertex for a piece of one node.
    Fibre = 0,
    /// An intact crosslink bond: a line of two points.
    Crosslink = 1,
}

/// The cells of one frame, in VTK order (verts, then lines), with their cell
/// data.  Point ids index the frame's points.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Cells {
    /// One point per vertex cell.
    pub verts: Vec<u64>,
    /// Concatenated point ids of the line cells and the end offset of each.
    pub line_connectivity: Vec<u64>,
    pub line_ends: Vec<u64>,
    /// Per cell (verts first, then lines): fibre id and kind.
    pub fibre: Vec<u32>,
    pub kind: Vec<CellKind>,
}

impl Cells {
    /// Number of cells of each kind: (fibre pieces, crosslinks).
    pub fn counts(&self) -> (usize, usize) {
        let xl = self
            .kind
            .iter()
            .filter(|&&k| k == CellKind::Crosslink)
            .count();
        (self.kind.len() - xl, xl)
    }
}

/// The cells that show the intact material of a frame: each fibre of
/// `offsets` (nodes `offsets[k]..offsets[k + 1]`) split after every node whose
/// `next_intact` flag is false, one polyline per run of two or more nodes and
/// one vertex per run of one, then one line per intact crosslink pair.  With
/// `intact = None` every fibre is one run.  `fibre` is the per-node fibre id
/// the cells are labelled with.
///
/// A pure function of plain data: the run loop derives the flags from its
/// bonds, tests and other writers can give them directly.  Errors (as text)
/// when the inputs do not fit together.
pub fn intact_cells(
    offsets: &[usize],
    fibre: &[u32],
    intact: Option<&Intact>,
) -> Result<Cells, String> {
    let n = fibre.len();
    if offsets.first() != Some(&0) || offsets.last() != Some(&n) {
        return Err(format!("fibre_offsets must run from 0 to {n} nodes"));
    }
    if let Some(k) = offsets.windows(2).position(|w| w[0] > w[1]) {
        return Err(format!("fibre_offsets decreases at fibre {k}"));
    }
    if let Some(i) = intact {
        if i.next_intact.len() != n {
            return Err(format!(
                "next_intact has {} flags for {n} nodes",
                i.next_intact.len()
            ));
        }
        if let Some(&(a, b)) = i
            .crosslinks
            .iter()
            .find(|&&(a, b)| a as usize >= n || b as usize >= n)
        {
            return Err(format!(
                "crosslink ({a}, {b}) names a node beyond the {n} nodes"
            ));
        }
    }
    // Runs of consecutive joined nodes: (first, end) node ranges.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for w in offsets.windows(2) {
        let (start, end) = (w[0], w[1]);
        let mut first = start;
        for i in start..end {
            let joined = i + 1 < end && intact.is_none_or(|t| t.next_intact[i]);
            if !joined {
                runs.push((first, i + 1));
                first = i + 1;
            }
        }
    }
    let mut c = Cells::default();
    let mut line_fibre = Vec::new();
    let mut line_kind = Vec::new();
    for &(a, b) in &runs {
        if b - a == 1 {
            c.verts.push(a as u64);
            c.fibre.push(fibre[a]);
            c.kind.push(CellKind::Fibre);
        } else {
            c.line_connectivity.extend((a..b).map(|i| i as u64));
            c.line_ends.push(c.line_connectivity.len() as u64);
            line_fibre.push(fibre[a]);
            line_kind.push(CellKind::Fibre);
        }
    }
    for &(p, q) in intact.map_or(&[][..], |t| t.crosslinks) {
        let (p, q) = (p.min(q), p.max(q));
        c.line_connectivity.extend([u64::from(p), u64::from(q)]);
        c.line_ends.push(c.line_connectivity.len() as u64);
        line_fibre.push(fibre[p as usize]);
        line_kind.push(CellKind::Crosslink);
    }
    c.fibre.extend(line_fibre);
    c.kind.extend(line_kind);
    Ok(c)
}

/// Failure to write a `.vtp` or `.pvd` file.  Every variant names the file
/// that was being written, since a run writes hundreds of them.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    #[error(
        "cannot write {path}: `{field}` has length {actual}, expected {expected}",
        path = .path.display()
    )]
    LengthMismatch {
        path: PathBuf,
        field: &'static str,
        expected: usize,
        actual: usize,
    },
    #[error("cannot write {path}: {reason}", path = .path.display())]
    Invalid { path: PathBuf, reason: String },
}

/// Writes one `.vtp` PolyData file for `frame`.
///
/// Fibre `k` consists of nodes `fibre_offsets[k]..fibre_offsets[k + 1]`, in
/// order along the fibre.  The file is written to a temporary name in the
/// same directory and renamed into place, so readers (e.g. ParaView watching
/// a running simulation) never see a partial frame.
pub fn write_vtp(path: &Path, fibre_offsets: &[usize], frame: &VtkFrame) -> crate::Result<()> {
    validate(path, fibre_offsets, frame)?;
    let cells = intact_cells(fibre_offsets, frame.fibre, frame.intact.as_ref())
        .map_err(|r| invalid(path, r))?;
    // Streamed to the file, each array encoded as it is written: a frame of a large network
    // is never held a second time in memory (vtkio's writer builds the whole document first,
    // every array copied, then base64-encoded, then serialised: it took the peak of a
    // 10⁶-node run with frames from 1.01 to 1.90 KiB per node).
    crate::io::atomic::write_with(path, |w| {
        write_polydata(w, &cells, frame).map_err(|e| crate::error::Error::io(path, e))
    })
}

/// A value as VTK stores it in a binary array (little-endian).
trait Le: Copy {
    const TYPE: &'static str;
    const SIZE: usize;
    fn put(self, out: &mut Vec<u8>);
}

macro_rules! le {
    ($t:ty, $name:literal) => {
        impl Le for $t {
            const TYPE: &'static str = $name;
            const SIZE: usize = std::mem::size_of::<$t>();
            #[inline]
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    };
}
le!(f64, "Float64");
le!(u64, "UInt64");
le!(u32, "UInt32");
le!(u8, "UInt8");

/// One inline binary `DataArray`: the tag, then base64 of the array's byte count (UInt64,
/// the file's `header_type`) followed by its values, encoded in blocks as they are read.
fn data_array<T: Le>(
    w: &mut dyn Write,
    name: Option<&str>,
    components: usize,
    values: impl ExactSizeIterator<Item = T>,
) -> std::io::Result<()> {
    write!(w, "<DataArray type=\"{}\"", T::TYPE)?;
    if let Some(name) = name {
        write!(w, " Name=\"{}\"", xml_escape(name))?;
    }
    write!(w, " format=\"binary\" NumberOfComponents=\"{components}\">")?;
    {
        let mut enc = base64::write::EncoderWriter::new(&mut *w, base64::STANDARD);
        let mut block = Vec::with_capacity(BLOCK + 8);
        block.extend_from_slice(&((values.len() * T::SIZE) as u64).to_le_bytes());
        for v in values {
            v.put(&mut block);
            if block.len() >= BLOCK {
                enc.write_all(&block)?;
                block.clear();
            }
        }
        enc.write_all(&block)?;
        enc.finish()?;
    }
    w.write_all(b"</DataArray>")
}

/// Bytes gathered before they go to the base64 encoder.
const BLOCK: usize = 1 << 16;

fn xyz(v: &[Vector3<f64>]) -> impl ExactSizeIterator<Item = f64> + '_ {
    // Three values per node: the iterator's length is known, as a DataArray's header needs.
    (0..3 * v.len()).map(move |k| v[k / 3][k % 3])
}

/// The `.vtp` document of a frame, streamed into `w`: the same bytes vtkio writes for the
/// same data (`tests::streamed_frame_is_vtkio_byte_for_byte`), see the module's layout.
fn write_polydata(w: &mut dyn Write, cells: &Cells, frame: &VtkFrame) -> std::io::Result<()> {
    let n = frame.positions.len();
    // 1.0 is the XML version that introduced 64-bit block headers; VTK warns about versions
    // newer than it knows.
    w.write_all(
        b"<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
          header_type=\"UInt64\"><PolyData>",
    )?;
    write!(
        w,
        "<Piece NumberOfPoints=\"{n}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" \
         NumberOfPolys=\"0\" NumberOfVerts=\"{}\">",
        cells.line_ends.len(),
        cells.verts.len()
    )?;
    // Marking displacement as the active vector lets ParaView's "Warp By Vector" and glyph
    // filters pick it without configuration; damage is the active scalar.
    w.write_all(b"<PointData Scalars=\"damage\" Vectors=\"displacement\">")?;
    let displacement =
        (0..3 * n).map(|k| frame.positions[k / 3][k % 3] - frame.reference[k / 3][k % 3]);
    data_array(w, Some("displacement"), 3, displacement)?;
    data_array(w, Some("velocity"), 3, xyz(frame.velocity))?;
    data_array(w, Some("force"), 3, xyz(frame.force))?;
    data_array(w, Some("damage"), 1, frame.damage.iter().copied())?;
    data_array(w, Some("fibre"), 1, frame.fibre.iter().copied())?;
    for (name, v) in frame.extra {
        data_array(w, Some(name), 1, v.iter().copied())?;
    }
    w.write_all(b"</PointData><CellData>")?;
    data_array(w, Some("fibre"), 1, cells.fibre.iter().copied())?;
    data_array(w, Some("kind"), 1, cells.kind.iter().map(|&k| k as u8))?;
    w.write_all(b"</CellData><Points>")?;
    data_array(w, None, 3, xyz(frame.positions))?;
    w.write_all(b"</Points>")?;
    if !cells.verts.is_empty() {
        w.write_all(b"<Verts>")?;
        data_array(w, Some("connectivity"), 1, cells.verts.iter().copied())?;
        data_array(
            w,
            Some("offsets"),
            1,
            (1..cells.verts.len() + 1).map(|k| k as u64),
        )?;
        w.write_all(b"</Verts>")?;
    }
    if !cells.line_ends.is_empty() {
        w.write_all(b"<Lines>")?;
        data_array(
            w,
            Some("connectivity"),
            1,
            cells.line_connectivity.iter().copied(),
        )?;
        data_array(w, Some("offsets"), 1, cells.line_ends.iter().copied())?;
        w.write_all(b"</Lines>")?;
    }
    w.write_all(b"</Piece></PolyData></VTKFile>")
}

/// Writes a ParaView `.pvd` collection with one `DataSet` per `(time, file)`.
///
/// Files are stored relative to the directory of `path` so the output folder
/// can be moved or copied as a whole.  Entries may be given either relative
/// to that directory or as paths that start with it (e.g. the same
/// `out_dir.join(..)` that was passed to [`write_vtp`]); absolute paths
/// elsewhere are kept absolute, which ParaView also accepts.
pub fn write_pvd(path: &Path, entries: &[(f64, PathBuf)]) -> crate::Result<()> {
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
         \x20 <Collection>\n",
    );
    for (time, file) in entries {
        if !time.is_finite() {
            return Err(invalid(path, format!("non-finite timestep {time}")).into());
        }
        let rel = relative_to(dir, file);
        let rel = path_to_slash_string(&rel)
            .ok_or_else(|| invalid(path, format!("non-UTF-8 file name {}", file.display())))?;
        // `{:?}` gives the shortest string that parses back to the same f64,
        // so time steps keep their exact value.
        xml.push_str(&format!(
            "    <DataSet timestep=\"{time:?}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            xml_escape(&rel)
        ));
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    crate::io::atomic::write(path, xml.as_bytes())
}

fn invalid(path: &Path, reason: String) -> VtkError {
    VtkError::Invalid {
        path: path.to_path_buf(),
        reason,
    }
}

fn validate(path: &Path, offsets: &[usize], frame: &VtkFrame) -> Result<(), VtkError> {
    let n = frame.positions.len();
    let lengths = [
        ("reference", frame.reference.len()),
        ("velocity", frame.velocity.len()),
        ("force", frame.force.len()),
        ("damage", frame.damage.len()),
        ("fibre", frame.fibre.len()),
    ];
    for (field, actual) in lengths {
        if actual != n {
            return Err(VtkError::LengthMismatch {
                path: path.to_path_buf(),
                field,
                expected: n,
                actual,
            });
        }
    }
    if let Some((name, v)) = frame.extra.iter().find(|(_, v)| v.len() != n) {
        return Err(invalid(
            path,
            format!("point array `{name}` has length {}, expected {n}", v.len()),
        ));
    }
    let Some(&last) = offsets.last() else {
        return Err(invalid(
            path,
            "fibre_offsets is empty; it needs nfibres + 1 entries".into(),
        ));
    };
    if offsets[0] != 0 || last != n {
        return Err(invalid(
            path,
            format!(
                "fibre_offsets must run from 0 to {n} nodes, got {}..{last}",
                offsets[0]
            ),
        ));
    }
    if let Some(k) = offsets.windows(2).position(|w| w[0] > w[1]) {
        return Err(invalid(
            path,
            format!(
                "fibre_offsets decreases at fibre {k}: {} > {}",
                offsets[k],
                offsets[k + 1]
            ),
        ));
    }
    Ok(())
}

/// Path of `file` relative to `dir` when it lies lexically below it,
/// otherwise `file` unchanged (already relative to `dir`, or absolute).
fn relative_to(dir: &Path, file: &Path) -> PathBuf {
    if dir.as_os_str().is_empty() {
        return file.to_path_buf();
    }
    match file.strip_prefix(dir) {
        Ok(rel) => rel.to_path_buf(),
        Err(_) => file.to_path_buf(),
    }
}

/// VTK splits file names on `/` on every platform.
fn path_to_slash_string(p: &Path) -> Option<String> {
    let mut out = String::new();
    for c in p.components() {
        let s = match c {
            Component::RootDir => {
                out.push('/');
                continue;
            }
            Component::Prefix(pre) => pre.as_os_str().to_str()?,
            Component::CurDir => ".",
            Component::ParentDir => "..",
            Component::Normal(s) => s.to_str()?,
        };
        if !out.is_empty() && !out.ends_with('/') {
            out.push('/');
        }
        out.push_str(s);
    }
    Some(out)
}

fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    struct Data {
        pos: Vec<Vector3<f64>>,
        reference: Vec<Vector3<f64>>,
        vel: Vec<Vector3<f64>>,
        force: Vec<Vector3<f64>>,
        damage: Vec<f64>,
        fibre: Vec<u32>,
    }

    impl Data {
        fn new(offsets: &[usize]) -> Self {
            let n = *offsets.last().unwrap();
            let v = |s: f64| -> Vec<Vector3<f64>> {
                (0..n)
                    .map(|i| {
                        let t = i as f64 + s;
                        Vector3::new(t.sin(), t.cos() * 0.5, t.sqrt())
                    })
                    .collect()
            };
            let fibre = offsets
                .windows(2)
                .enumerate()
                .flat_map(|(k, w)| std::iter::repeat_n(k as u32, w[1] - w[0]))
                .collect();
            Data {
                pos: v(0.1),
                reference: v(0.2),
                vel: v(0.3),
                force: v(0.4),
                damage: (0..n).map(|i| (i as f64 * 0.37).fract()).collect(),
                fibre,
            }
        }

        fn frame(&self) -> VtkFrame<'_> {
            VtkFrame {
                time: 0.25,
                positions: &self.pos,
                reference: &self.reference,
                velocity: &self.vel,
                force: &self.force,
                damage: &self.damage,
                fibre: &self.fibre,
                intact: None,
                extra: &[],
            }
        }
    }

    use vtkio::model::{
        Attribute, Attributes, ByteOrder, DataSet, ElementType, IOBuffer, PolyDataPiece, Version,
        VertexNumbers, Vtk,
    };

    fn flatten(v: &[Vector3<f64>]) -> Vec<f64> {
        v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
    }

    /// The frame as vtkio's model, whose writer the streamed one must match byte for byte.
    fn build_polydata(cells: Cells, frame: &VtkFrame) -> Vtk {
        let topo = |connectivity: Vec<u64>, offsets: Vec<u64>| {
            (!offsets.is_empty()).then_some(VertexNumbers::XML {
                connectivity,
                offsets,
            })
        };
        let vert_ends = (1..=cells.verts.len() as u64).collect();
        let kind: Vec<u8> = cells.kind.iter().map(|&k| k as u8).collect();

        let mut point_data = vec![
            // Marking displacement as the active vector lets ParaView's
            // "Warp By Vector" and glyph filters pick it without configuration.
            Attribute::DataArray(vtkio::model::DataArray {
                name: "displacement".into(),
                elem: ElementType::Vectors,
                data: IOBuffer::F64(
                    frame
                        .positions
                        .iter()
                        .zip(frame.reference)
                        .flat_map(|(x, x0)| {
                            let u = x - x0;
                            [u.x, u.y, u.z]
                        })
                        .collect(),
                ),
            }),
            Attribute::generic("velocity", 3).with_data(flatten(frame.velocity)),
            Attribute::generic("force", 3).with_data(flatten(frame.force)),
            Attribute::scalars("damage", 1).with_data(frame.damage.to_vec()),
            Attribute::generic("fibre", 1).with_data(frame.fibre.to_vec()),
        ];
        point_data.extend(
            frame
                .extra
                .iter()
                .map(|(name, v)| Attribute::scalars(name.as_str(), 1).with_data(v.clone())),
        );
        let cell_data = vec![
            Attribute::generic("fibre", 1).with_data(cells.fibre),
            Attribute::generic("kind", 1).with_data(kind),
        ];

        Vtk {
            // 1.0 is the XML version that introduced 64-bit block headers, which
            // vtkio always writes; VTK warns about versions newer than it knows.
            version: Version::new((1, 0)),
            byte_order: ByteOrder::LittleEndian,
            title: String::new(),
            file_path: None,
            data: DataSet::inline(PolyDataPiece {
                points: IOBuffer::F64(flatten(frame.positions)),
                verts: topo(cells.verts, vert_ends),
                lines: topo(cells.line_connectivity, cells.line_ends),
                polys: None,
                strips: None,
                data: Attributes {
                    point: point_data,
                    cell: cell_data,
                },
            }),
        }
    }

    /// The streamed writer gives vtkio's bytes for the same frame: whole fibres, broken ones
    /// (vertices), crosslinks, extra scalars, and an empty network.
    #[test]
    fn streamed_frame_is_vtkio_byte_for_byte() {
        let offsets = [0, 3, 4, 6, 6, 11];
        let d = Data::new(&offsets);
        let next: Vec<bool> = (0..11).map(|i| i % 4 != 1).collect();
        let xl = [(0u32, 7u32), (9, 2)];
        let extra = vec![(
            "bending_zJ".to_string(),
            (0..11).map(|i| i as f64 * 0.1).collect(),
        )];
        let empty = Data::new(&[0]);
        let cases: Vec<(Vec<usize>, VtkFrame)> = vec![
            (offsets.to_vec(), d.frame()),
            (
                offsets.to_vec(),
                VtkFrame {
                    intact: Some(Intact {
                        next_intact: &next,
                        crosslinks: &xl,
                    }),
                    extra: &extra,
                    ..d.frame()
                },
            ),
            (vec![0], empty.frame()),
        ];
        for (offsets, frame) in cases {
            let cells = intact_cells(&offsets, frame.fibre, frame.intact.as_ref()).unwrap();
            let mut streamed = Vec::new();
            write_polydata(&mut streamed, &cells, &frame).unwrap();
            let mut want = Vec::new();
            build_polydata(cells, &frame).write_xml(&mut want).unwrap();
            assert_eq!(
                String::from_utf8(streamed).unwrap(),
                String::from_utf8(want).unwrap()
            );
        }
    }

    fn dir_is_empty(dir: &Path) -> bool {
        fs::read_dir(dir).unwrap().next().is_none()
    }

    #[test]
    fn writes_polylines_verts_and_arrays() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.vtp");
        let offsets = [0, 3, 4, 6, 6];
        let d = Data::new(&offsets);
        write_vtp(&path, &offsets, &d.frame()).unwrap();

        let text = fs::read_to_string(&path).unwrap();
        assert!(text.contains("type=\"PolyData\""));
        assert!(text.contains("byte_order=\"LittleEndian\""));
        assert!(text.contains("NumberOfPoints=\"6\""));
        assert!(text.contains("NumberOfLines=\"2\""));
        assert!(text.contains("NumberOfVerts=\"1\""));
        for name in ["displacement", "velocity", "force", "damage", "fibre"] {
            assert!(text.contains(&format!("Name=\"{name}\"")), "{name}");
        }
        assert!(text.contains("type=\"Float64\""));
        assert!(text.contains("type=\"UInt32\""));
        // Only the final file: the temp file was renamed away.
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);

        // vtkio can read back what it wrote: topology in VTK cell order.
        let vtk = Vtk::import(&path).unwrap();
        let DataSet::PolyData { pieces, .. } = vtk.data else {
            panic!("not polydata")
        };
        let piece = pieces[0].clone().into_loaded_piece_data(None).unwrap();
        let (conn, ends) = piece.lines.unwrap().into_xml();
        assert_eq!(conn, vec![0, 1, 2, 4, 5]);
        assert_eq!(ends, vec![3, 5]);
        let (vconn, vends) = piece.verts.unwrap().into_xml();
        assert_eq!((vconn, vends), (vec![3], vec![1]));
        let Attribute::DataArray(cell) = &piece.data.cell[0] else {
            panic!("cell fibre missing")
        };
        assert_eq!(cell.data, IOBuffer::U32(vec![1, 0, 2]));
        let Attribute::DataArray(kind) = &piece.data.cell[1] else {
            panic!("cell kind missing")
        };
        assert_eq!(kind.data, IOBuffer::U8(vec![0, 0, 0]));
        let Attribute::DataArray(pts) = &piece.data.point[3] else {
            panic!("damage missing")
        };
        assert_eq!(pts.data, IOBuffer::F64(d.damage.clone()));
    }

    #[test]
    fn empty_network_is_valid() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.vtp");
        let d = Data::new(&[0]);
        write_vtp(&path, &[0], &d.frame()).unwrap();
        assert!(fs::read_to_string(&path)
            .unwrap()
            .contains("NumberOfPoints=\"0\""));
    }

    #[test]
    fn length_mismatch_is_an_error_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vtp");
        let offsets = [0, 2, 5];
        let mut d = Data::new(&offsets);
        d.damage.pop();
        let err = write_vtp(&path, &offsets, &d.frame()).unwrap_err();
        assert!(matches!(
            err,
            crate::Error::Vtk(VtkError::LengthMismatch {
                field: "damage",
                expected: 5,
                actual: 4,
                ..
            })
        ));
        assert!(err.to_string().contains("bad.vtp"));
        assert!(dir_is_empty(dir.path()));
    }

    #[test]
    fn bad_offsets_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vtp");
        let d = Data::new(&[0, 2, 5]);
        for offsets in [&[][..], &[0, 2][..], &[1, 2, 5][..], &[0, 4, 3, 5][..]] {
            let err = write_vtp(&path, offsets, &d.frame()).unwrap_err();
            assert!(
                matches!(err, crate::Error::Vtk(VtkError::Invalid { .. })),
                "{offsets:?}"
            );
        }
        assert!(dir_is_empty(dir.path()));
    }

    #[test]
    fn io_error_names_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing").join("f.vtp");
        let d = Data::new(&[0, 2]);
        let err = write_vtp(&path, &[0, 2], &d.frame()).unwrap_err();
        assert!(matches!(err, crate::Error::Io { .. }));
        assert!(err.to_string().contains("missing"));
    }

    #[test]
    fn failed_rename_leaves_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        // Renaming a file over a non-empty directory fails on every platform.
        let path = dir.path().join("taken.vtp");
        fs::create_dir(&path).unwrap();
        fs::write(path.join("x"), "x").unwrap();
        let d = Data::new(&[0, 2]);
        let err = write_vtp(&path, &[0, 2], &d.frame()).unwrap_err();
        assert!(matches!(err, crate::Error::Io { .. }));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn overwrites_existing_frame() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.vtp");
        fs::write(&path, "old").unwrap();
        let d = Data::new(&[0, 2]);
        write_vtp(&path, &[0, 2], &d.frame()).unwrap();
        assert!(fs::read_to_string(&path).unwrap().starts_with("<VTKFile"));
    }

    /// Fibres 0..5 and 5..8, crosslink (1, 6): the bonds 1-2 and 3-4 of fibre 0 broken.
    #[test]
    fn cells_split_at_broken_bonds_and_add_crosslinks() {
        let offsets = [0, 5, 8];
        let fibre = [0, 0, 0, 0, 0, 9, 9, 9];
        let next = [true, false, true, false, true, true, true, true];
        let xl = [(6, 1)];
        let intact = Intact {
            next_intact: &next,
            crosslinks: &xl,
        };
        let c = intact_cells(&offsets, &fibre, Some(&intact)).unwrap();
        // Runs 0-1, 2-3, 4 (a vertex), 5-7; then the crosslink, lower node first.
        assert_eq!(c.verts, vec![4]);
        assert_eq!(c.line_connectivity, vec![0, 1, 2, 3, 5, 6, 7, 1, 6]);
        assert_eq!(c.line_ends, vec![2, 4, 7, 9]);
        assert_eq!(c.fibre, vec![0, 0, 0, 9, 0]);
        use CellKind::{Crosslink as X, Fibre as F};
        assert_eq!(c.kind, vec![F, F, F, F, X]);
        assert_eq!(c.counts(), (4, 1));
        // Without bond information each fibre is whole, whatever the flags say.
        let whole = intact_cells(&offsets, &fibre, None).unwrap();
        assert_eq!(whole.line_ends, vec![5, 8]);
        assert!(whole.verts.is_empty());
        // The flag of a fibre's last node never joins it to the next fibre.
        let all = [true; 8];
        let none: [(u32, u32); 0] = [];
        let c = intact_cells(
            &offsets,
            &fibre,
            Some(&Intact {
                next_intact: &all,
                crosslinks: &none,
            }),
        )
        .unwrap();
        assert_eq!(c, whole);
    }

    #[test]
    fn cells_reject_inputs_that_do_not_fit() {
        let fibre = [0, 0, 1];
        let check = |next: &[bool], xl: &[(u32, u32)], want: &str| {
            let intact = Intact {
                next_intact: next,
                crosslinks: xl,
            };
            let e = intact_cells(&[0, 2, 3], &fibre, Some(&intact)).unwrap_err();
            assert!(e.contains(want), "{e}");
        };
        check(&[true, true], &[], "2 flags for 3 nodes");
        check(&[true; 3], &[(0, 3)], "(0, 3)");
        assert!(intact_cells(&[0, 2], &fibre, None).is_err());
        assert!(intact_cells(&[0, 3, 2, 3], &fibre, None).is_err());
    }

    #[test]
    fn intact_flags_of_the_wrong_length_are_an_error_and_leave_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vtp");
        let d = Data::new(&[0, 2, 5]);
        let mut f = d.frame();
        let next = [true; 4];
        f.intact = Some(Intact {
            next_intact: &next,
            crosslinks: &[],
        });
        let err = write_vtp(&path, &[0, 2, 5], &f).unwrap_err();
        assert!(
            matches!(err, crate::Error::Vtk(VtkError::Invalid { .. })),
            "{err}"
        );
        assert!(err.to_string().contains("4 flags for 5 nodes"), "{err}");
        assert!(dir_is_empty(dir.path()));
    }

    #[test]
    fn pvd_lists_relative_files_and_exact_times() {
        let dir = tempfile::tempdir().unwrap();
        let pvd = dir.path().join("run.pvd");
        let entries = vec![
            (0.1, dir.path().join("frames").join("f_0.vtp")),
            (1e-7, PathBuf::from("f&<1>.vtp")),
            (2.0, PathBuf::from("/abs/f_2.vtp")),
        ];
        write_pvd(&pvd, &entries).unwrap();
        let text = fs::read_to_string(&pvd).unwrap();
        assert!(text.contains("type=\"Collection\""));
        assert!(text.contains("timestep=\"0.1\" group=\"\" part=\"0\" file=\"frames/f_0.vtp\""));
        assert!(
            text.contains("timestep=\"1e-7\" group=\"\" part=\"0\" file=\"f&amp;&lt;1&gt;.vtp\"")
        );
        assert!(text.contains("timestep=\"2.0\" group=\"\" part=\"0\" file=\"/abs/f_2.vtp\""));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn pvd_rejects_non_finite_time() {
        let dir = tempfile::tempdir().unwrap();
        let pvd = dir.path().join("run.pvd");
        let err = write_pvd(&pvd, &[(f64::NAN, PathBuf::from("a.vtp"))]).unwrap_err();
        assert!(matches!(err, crate::Error::Vtk(VtkError::Invalid { .. })));
        assert!(dir_is_empty(dir.path()));
    }
}
