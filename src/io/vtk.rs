//! ParaView/VTK XML files: particles as an unstructured grid of vertices (`.vtu`), the contact
//! network as polydata lines and mesh walls as polydata triangles (`.vtp`), coarse-grained
//! fields as image data (`.vti`), and `.pvd` collections that index snapshots by physical
//! time. Reads nothing from the world; every file is written atomically.
//!
//! Written by hand (appended raw binary, little-endian, 64-bit headers — the format VTK's own
//! `vtkXMLWriter` produces with `SetDataModeToAppended` and raw encoding): the subset we need
//! is small, and the maintained Rust VTK crate (`vtkio` 0.6) last released in 2021 and brings
//! an XML stack along for it.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::Result;
use crate::io::atomic::write_atomic;

/// One data array: a name, components per tuple, and its values.
#[derive(Debug, Clone)]
pub enum Array<'a> {
    /// 64-bit floats.
    F64(&'a str, usize, Vec<f64>),
    /// 32-bit signed integers.
    I32(&'a str, usize, Vec<i32>),
}

impl Array<'_> {
    fn header(&self, offset: usize) -> String {
        let (ty, name, nc) = match self {
            Array::F64(n, c, _) => ("Float64", n, c),
            Array::I32(n, c, _) => ("Int32", n, c),
        };
        format!(
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{nc}\" \
             format=\"appended\" offset=\"{offset}\"/>\n"
        )
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Array::F64(_, _, v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Array::I32(_, _, v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }
}

/// Collects arrays and lays them out in the appended block.
struct Appended {
    data: Vec<u8>,
}

impl Appended {
    fn push(&mut self, bytes: &[u8]) -> usize {
        let offset = self.data.len();
        self.data
            .extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        self.data.extend_from_slice(bytes);
        offset
    }
}

fn i64_bytes(v: impl Iterator<Item = i64>) -> Vec<u8> {
    v.flat_map(|x| x.to_le_bytes()).collect()
}

fn finish(mut xml: String, appended: Appended) -> Vec<u8> {
    xml.push_str("<AppendedData encoding=\"raw\">\n_");
    let mut out = xml.into_bytes();
    out.extend_from_slice(&appended.data);
    out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    out
}

/// Writes points (`points`, flattened xyz) as VTK_VERTEX cells with per-point arrays.
pub fn write_points_vtu(path: &Path, points: &[f64], arrays: &[Array]) -> Result<()> {
    let n = points.len() / 3;
    let mut app = Appended { data: Vec::new() };
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n",
    );
    let _ = writeln!(xml, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    xml.push_str("<PointData>\n");
    for a in arrays {
        let off = app.push(&a.bytes());
        xml.push_str(&a.header(off));
    }
    xml.push_str("</PointData>\n<Points>\n");
    let off = app.push(&Array::F64("", 3, points.to_vec()).bytes());
    let _ = writeln!(
        xml,
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{off}\"/>"
    );
    xml.push_str("</Points>\n<Cells>\n");
    let conn = app.push(&i64_bytes(0..n as i64));
    let offs = app.push(&i64_bytes(1..=n as i64));
    let types = app.push(&vec![1u8; n]);
    let _ = write!(
        xml,
        "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{conn}\"/>\n\
         <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{offs}\"/>\n\
         <DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"{types}\"/>\n"
    );
    xml.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n");
    write_atomic(path, &finish(xml, app))
}

/// Writes line segments between `points` (flattened xyz), `lines` as point-index pairs, with
/// per-line arrays: a contact network for ParaView's Tube filter.
pub fn write_lines_vtp(
    path: &Path,
    points: &[f64],
    lines: &[[u32; 2]],
    arrays: &[Array],
) -> Result<()> {
    write_cells_vtp(path, points, Cells::Lines(lines), arrays)
}

/// Writes triangles of `points` (flattened xyz), `triangles` as point-index triples, with
/// per-triangle arrays: a mesh wall's surface.
pub fn write_triangles_vtp(
    path: &Path,
    points: &[f64],
    triangles: &[[u32; 3]],
    arrays: &[Array],
) -> Result<()> {
    write_cells_vtp(path, points, Cells::Polys(triangles), arrays)
}

/// The cells of a polydata piece.
enum Cells<'a> {
    Lines(&'a [[u32; 2]]),
    Polys(&'a [[u32; 3]]),
}

fn write_cells_vtp(path: &Path, points: &[f64], cells: Cells, arrays: &[Array]) -> Result<()> {
    let n = points.len() / 3;
    let (tag, count, size, conn): (&str, usize, i64, Vec<i64>) = match cells {
        Cells::Lines(l) => (
            "Lines",
            l.len(),
            2,
            l.iter().flat_map(|c| c.map(|i| i as i64)).collect(),
        ),
        Cells::Polys(t) => (
            "Polys",
            t.len(),
            3,
            t.iter().flat_map(|c| c.map(|i| i as i64)).collect(),
        ),
    };
    let (lines, polys) = if tag == "Lines" {
        (count, 0)
    } else {
        (0, count)
    };
    let mut app = Appended { data: Vec::new() };
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
    );
    let _ = writeln!(
        xml,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"{lines}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">"
    );
    xml.push_str("<CellData>\n");
    for a in arrays {
        let off = app.push(&a.bytes());
        xml.push_str(&a.header(off));
    }
    xml.push_str("</CellData>\n<Points>\n");
    let off = app.push(&Array::F64("", 3, points.to_vec()).bytes());
    let _ = writeln!(
        xml,
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{off}\"/>"
    );
    let _ = writeln!(xml, "</Points>\n<{tag}>");
    let conn = app.push(&i64_bytes(conn.into_iter()));
    let offs = app.push(&i64_bytes((1..=count as i64).map(|k| size * k)));
    let _ = write!(
        xml,
        "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{conn}\"/>\n\
         <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{offs}\"/>\n"
    );
    let _ = writeln!(xml, "</{tag}>\n</Piece>\n</PolyData>");
    write_atomic(path, &finish(xml, app))
}

/// Writes a regular grid (`.vti`, VTK ImageData): `dims` points per axis from `origin` (m)
/// at `spacing` (m), with per-point `arrays` in x-fastest order: coarse-grained fields for
/// ParaView's slices and contours.
pub fn write_image_vti(
    path: &Path,
    origin: [f64; 3],
    spacing: [f64; 3],
    dims: [usize; 3],
    arrays: &[Array],
) -> Result<()> {
    let mut app = Appended { data: Vec::new() };
    let extent = format!(
        "0 {} 0 {} 0 {}",
        dims[0].saturating_sub(1),
        dims[1].saturating_sub(1),
        dims[2].saturating_sub(1)
    );
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    let _ = writeln!(
        xml,
        "<ImageData WholeExtent=\"{extent}\" Origin=\"{:e} {:e} {:e}\" Spacing=\"{:e} {:e} {:e}\">",
        origin[0], origin[1], origin[2], spacing[0], spacing[1], spacing[2]
    );
    let _ = writeln!(xml, "<Piece Extent=\"{extent}\">\n<PointData>");
    for a in arrays {
        let off = app.push(&a.bytes());
        xml.push_str(&a.header(off));
    }
    xml.push_str("</PointData>\n<CellData>\n</CellData>\n</Piece>\n</ImageData>\n");
    write_atomic(path, &finish(xml, app))
}

/// Writes a `.pvd` collection of `(time s, file relative to the .pvd)` entries.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<()> {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            xml,
            "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    xml.push_str("</Collection>\n</VTKFile>\n");
    write_atomic(path, xml.as_bytes())
}

/// Reads back one appended array of a file written here: the bytes of the block at `offset`
/// (for tests and tools).
pub fn appended_block(file: &[u8], offset: usize) -> Option<&[u8]> {
    let start = file.windows(2).position(|w| w == b"\n_")? + 2 + offset;
    let len = u64::from_le_bytes(file.get(start..start + 8)?.try_into().ok()?) as usize;
    file.get(start + 8..start + 8 + len)
}

/// The points and arrays of a `.vtu` written by [`write_points_vtu`] or a `.vtp` written by
/// [`write_lines_vtp`] (every array as f64, components interleaved; the lines' point pairs
/// under `connectivity`).
#[derive(Debug, Clone, Default)]
pub struct PointFile {
    /// Point coordinates, m.
    pub points: Vec<[f64; 3]>,
    /// Arrays by name: (components, values).
    pub arrays: std::collections::BTreeMap<String, (usize, Vec<f64>)>,
}

impl PointFile {
    /// The values of array `name`, or an error naming it.
    pub fn array(&self, name: &str) -> Result<&[f64]> {
        self.arrays
            .get(name)
            .map(|a| a.1.as_slice())
            .ok_or_else(|| {
                crate::error::UnjamError::new(
                    crate::error::ErrorKind::Io,
                    format!("a snapshot file has no `{name}` array"),
                )
            })
    }
}

/// Reads a `.vtu` file written by [`write_points_vtu`] (or a `.vtp` by [`write_lines_vtp`]);
/// errors name the file and what is missing.
pub fn read_points_vtu(path: &Path) -> Result<PointFile> {
    use crate::error::{ErrorKind, UnjamError};
    let bad = |what: &str| UnjamError::new(ErrorKind::Io, format!("{}: {what}", path.display()));
    let file = std::fs::read(path).map_err(|e| bad(&e.to_string()))?;
    let head_end = file
        .windows(2)
        .position(|w| w == b"\n_")
        .ok_or_else(|| bad("no appended data block"))?;
    let head = std::str::from_utf8(&file[..head_end]).map_err(|_| bad("header is not UTF-8"))?;
    let attr = |tag: &str, key: &str| -> Option<String> {
        let at = tag.find(&format!("{key}=\""))? + key.len() + 2;
        Some(tag[at..at + tag[at..].find('"')?].to_string())
    };
    let mut out = PointFile::default();
    let mut in_points = false;
    for line in head.lines() {
        if line.starts_with("<Points>") {
            in_points = true;
        }
        if line.starts_with("</Points>") {
            in_points = false;
        }
        if !line.starts_with("<DataArray") {
            continue;
        }
        let ty = attr(line, "type").ok_or_else(|| bad("DataArray without type"))?;
        let offset: usize = attr(line, "offset")
            .and_then(|o| o.parse().ok())
            .ok_or_else(|| bad("DataArray without offset"))?;
        let comps: usize = attr(line, "NumberOfComponents")
            .and_then(|o| o.parse().ok())
            .unwrap_or(1);
        let block = appended_block(&file, offset).ok_or_else(|| bad("truncated data block"))?;
        let values: Vec<f64> = match ty.as_str() {
            "Float64" => block
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect(),
            "Int32" => block
                .chunks_exact(4)
                .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")) as f64)
                .collect(),
            "Int64" => block
                .chunks_exact(8)
                .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")) as f64)
                .collect(),
            _ => continue,
        };
        if in_points {
            out.points = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        } else if let Some(name) = attr(line, "Name") {
            out.arrays.insert(name, (comps, values));
        }
    }
    Ok(out)
}

/// The (time, file) entries of a `.pvd` collection written by [`write_pvd`].
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>> {
    use crate::error::{ErrorKind, UnjamError};
    let text = std::fs::read_to_string(path)
        .map_err(|e| UnjamError::new(ErrorKind::Io, format!("{}: {e}", path.display())))?;
    let mut out = Vec::new();
    for line in text.lines().filter(|l| l.contains("<DataSet")) {
        let get = |key: &str| -> Option<&str> {
            let at = line.find(&format!("{key}=\""))? + key.len() + 2;
            Some(&line[at..at + line[at..].find('"')?])
        };
        if let (Some(t), Some(f)) = (get("timestep").and_then(|t| t.parse().ok()), get("file")) {
            out.push((t, f.to_string()));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offset_of(xml: &str, name: &str) -> usize {
        let at = xml.find(&format!("Name=\"{name}\"")).unwrap();
        let rest = &xml[at..];
        let o = rest.find("offset=\"").unwrap() + 8;
        rest[o..o + rest[o..].find('"').unwrap()].parse().unwrap()
    }

    #[test]
    fn vtu_blocks_round_trip() {
        let dir = std::env::temp_dir().join(format!("unjam-vtk-{}", std::process::id()));
        let p = dir.join("a.vtu");
        let pts = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        write_points_vtu(
            &p,
            &pts,
            &[
                Array::F64("radius", 1, vec![0.5, 0.25]),
                Array::I32("id", 1, vec![7, 9]),
            ],
        )
        .unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let head =
            String::from_utf8_lossy(&bytes[..bytes.windows(2).position(|w| w == b"\n_").unwrap()])
                .into_owned();
        assert!(head.contains("NumberOfPoints=\"2\""));
        let r = appended_block(&bytes, offset_of(&head, "radius")).unwrap();
        assert_eq!(r, [0.5f64.to_le_bytes(), 0.25f64.to_le_bytes()].concat());
        let id = appended_block(&bytes, offset_of(&head, "id")).unwrap();
        assert_eq!(id, [7i32.to_le_bytes(), 9i32.to_le_bytes()].concat());
        let off = appended_block(&bytes, offset_of(&head, "offsets")).unwrap();
        assert_eq!(off, [1i64.to_le_bytes(), 2i64.to_le_bytes()].concat());
        assert!(bytes.ends_with(b"</VTKFile>\n"));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn points_and_collections_read_back() {
        let dir = std::env::temp_dir().join(format!("unjam-vtk-read-{}", std::process::id()));
        let p = dir.join("b.vtu");
        write_points_vtu(
            &p,
            &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            &[
                Array::F64("velocity", 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
                Array::I32("id", 1, vec![7, 9]),
            ],
        )
        .unwrap();
        let f = read_points_vtu(&p).unwrap();
        assert_eq!(f.points, [[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]);
        assert_eq!(f.arrays["id"], (1, vec![7.0, 9.0]));
        assert_eq!(f.arrays["velocity"].1[5], 6.0);
        write_pvd(&dir.join("c.pvd"), &[(0.0, "a".into()), (0.25, "b".into())]).unwrap();
        assert_eq!(
            read_pvd(&dir.join("c.pvd")).unwrap(),
            [(0.0, "a".to_string()), (0.25, "b".to_string())]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
