//! STL files, ASCII or binary, read through the `stl_io` crate into a plain triangle soup:
//! three vertices per triangle, in the file's order and units, as f64. Welding, checks and
//! placement are the mesh's ([`TriMesh`](crate::world::mesh::TriMesh)). Reads one file;
//! writes nothing.

use std::path::Path;

use glam::DVec3;

/// The triangles of the STL file at `path`, each as its three vertices (the file's units),
/// in the file's order. The facet normals in the file are not read: the mesh takes its
/// normals from the vertex order. An unreadable, empty or non-STL file is an error that
/// names the file and what is wrong.
pub fn read_triangles(path: &Path) -> Result<Vec<[DVec3; 3]>, String> {
    let shown = path.display();
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read the STL file {shown}: {e}"))?;
    if bytes.is_empty() {
        return Err(format!("the STL file {shown} is empty"));
    }
    let looks_ascii = bytes.starts_with(b"solid");
    // A binary STL is an 80-byte header, a triangle count and 50 bytes per triangle: a file of
    // another length is not one (and the crate would read garbage from it).
    if !looks_ascii {
        if bytes.len() < 84 {
            return Err(format!(
                "{shown} is not an STL file: {} bytes, neither ASCII (`solid …`) nor a binary \
                 STL (80-byte header and a triangle count)",
                bytes.len()
            ));
        }
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() != 84 + 50 * count {
            return Err(format!(
                "{shown} is not a binary STL file: its header announces {count} triangles \
                 ({} bytes), but it holds {} bytes",
                84 + 50 * count,
                bytes.len()
            ));
        }
    }
    let mut cursor = std::io::Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| format!("{shown} is not a readable STL file: {e}"))?;
    let mut out = Vec::new();
    for (k, t) in reader.enumerate() {
        let t = t.map_err(|e| format!("{shown}: triangle {k} cannot be read: {e}"))?;
        out.push(
            t.vertices
                .map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)),
        );
    }
    if out.is_empty() {
        return Err(format!("the STL file {shown} holds no triangles"));
    }
    Ok(out)
}

/// Writes `triangles` as a binary STL file at `path` (atomically): for shipped example
/// meshes and tests. Coordinates are rounded to f32, as the format stores them.
pub fn write_triangles(path: &Path, triangles: &[[DVec3; 3]]) -> Result<(), String> {
    let mesh: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
            stl_io::Triangle {
                normal: stl_io::Normal::new(n.as_vec3().to_array()),
                vertices: t.map(|v| stl_io::Vertex::new(v.as_vec3().to_array())),
            }
        })
        .collect();
    let mut bytes = Vec::new();
    stl_io::write_stl(&mut bytes, mesh.iter()).map_err(|e| e.to_string())?;
    crate::io::atomic::write_atomic(path, &bytes).map_err(|e| e.message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_files_read_alike_and_bad_files_are_named() {
        let dir = std::env::temp_dir().join(format!("unjam-stl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tri = [
            [DVec3::ZERO, DVec3::X, DVec3::Y],
            [DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y],
        ];
        let bin = dir.join("two.stl");
        write_triangles(&bin, &tri).unwrap();
        assert_eq!(read_triangles(&bin).unwrap(), tri.to_vec());
        let ascii = dir.join("two-ascii.stl");
        std::fs::write(
            &ascii,
            "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
             endloop\nendfacet\nendsolid s\n",
        )
        .unwrap();
        assert_eq!(read_triangles(&ascii).unwrap(), vec![tri[0]]);
        let empty = dir.join("empty.stl");
        std::fs::write(&empty, "").unwrap();
        assert!(read_triangles(&empty).unwrap_err().contains("is empty"));
        let text = dir.join("notes.stl");
        std::fs::write(&text, "these are not triangles, but a note of more than 84 bytes long, written as plain text by hand").unwrap();
        let e = read_triangles(&text).unwrap_err();
        assert!(e.contains("not a binary STL file"), "{e}");
        assert!(
            read_triangles(&dir.join("missing.stl"))
                .unwrap_err()
                .contains("cannot read")
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
