//! Which anatomical coordinate system a model file's coordinates are in. 3D Slicer writes models
//! in LPS since 2020 and says so in the header (`SPACE=LPS`, or `SPACE=RAS` for older files);
//! a file that says nothing is taken as LPS, as Slicer takes it.

use std::io::Read;
use std::path::Path;

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Space {
    /// x to the patient's left, y to the back, z up (DICOM's, Slicer's files).
    #[default]
    #[serde(rename = "LPS")]
    Lps,
    /// x to the right, y to the front, z up (Slicer's scene).
    #[serde(rename = "RAS")]
    Ras,
}

impl Space {
    pub fn name(self) -> &'static str {
        match self {
            Space::Lps => "LPS",
            Space::Ras => "RAS",
        }
    }

    pub fn parse(s: &str) -> Option<Space> {
        match s.trim().to_ascii_uppercase().as_str() {
            "LPS" => Some(Space::Lps),
            "RAS" => Some(Space::Ras),
            _ => None,
        }
    }

    /// A point of this space in `other`: LPS and RAS differ in the sign of x and y.
    pub fn to(self, other: Space, p: [f64; 3]) -> [f64; 3] {
        if self == other { p } else { [-p[0], -p[1], p[2]] }
    }

    /// What a file's header says (its first 4 kB: the STL header, the OBJ, PLY or VTK comments).
    pub fn of_file(path: &Path) -> Space {
        let mut head = Vec::with_capacity(4096);
        if let Ok(f) = crate::files::open_regular(path, true) {
            let _ = f.take(4096).read_to_end(&mut head);
        }
        Space::of_header(&head)
    }

    pub fn of_header(head: &[u8]) -> Space {
        let text = String::from_utf8_lossy(head).to_ascii_uppercase().replace(' ', "");
        if text.contains("SPACE=RAS") { Space::Ras } else { Space::Lps }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_name_their_space() {
        assert_eq!(Space::of_header(b"solid SPACE=RAS\nfacet"), Space::Ras);
        assert_eq!(Space::of_header(b"# SPACE=LPS\nv 1 2 3"), Space::Lps);
        assert_eq!(Space::of_header(b"ply\ncomment nothing\n"), Space::Lps);
        assert_eq!(Space::Lps.to(Space::Ras, [1.0, 2.0, 3.0]), [-1.0, -2.0, 3.0]);
        assert_eq!(Space::Ras.to(Space::Ras, [1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]);
    }
}
