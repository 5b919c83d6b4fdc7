//! What a model's lengths are in. Mesh files (STL, OBJ, PLY, VTK) do not say; a volume's surfaces
//! are in millimetres (its reader places the grid in LPS millimetres), and so is the built-in
//! sample. Every number shown with a length, area or curvature says which, and a model in unknown
//! units says "model units" rather than pass for millimetres.

/// A model's length unit, as far as is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    Millimetres,
    /// The file does not say (`--units mm` says it for the command line).
    #[default]
    Unknown,
}

impl Units {
    /// A length's unit: "mm", or "model units".
    pub fn length(self) -> &'static str {
        match self {
            Units::Millimetres => "mm",
            Units::Unknown => "model units",
        }
    }

    /// An area's unit.
    pub fn area(self) -> &'static str {
        match self {
            Units::Millimetres => "mm²",
            Units::Unknown => "model units²",
        }
    }

    /// A volume's unit.
    pub fn volume(self) -> &'static str {
        match self {
            Units::Millimetres => "mm³",
            Units::Unknown => "model units³",
        }
    }

    /// A curvature's (one over a length).
    pub fn per_length(self) -> &'static str {
        match self {
            Units::Millimetres => "1/mm",
            Units::Unknown => "1/model unit",
        }
    }

    /// A Gaussian curvature's (one over an area).
    pub fn per_area(self) -> &'static str {
        match self {
            Units::Millimetres => "1/mm²",
            Units::Unknown => "1/model unit²",
        }
    }

    /// For JSON: "mm", or `None` (null) when unknown.
    pub fn name(self) -> Option<&'static str> {
        match self {
            Units::Millimetres => Some("mm"),
            Units::Unknown => None,
        }
    }

    /// `--units`: "mm", or "unknown".
    pub fn parse(s: &str) -> Option<Units> {
        match s.to_ascii_lowercase().as_str() {
            "mm" | "millimetres" | "millimeters" => Some(Units::Millimetres),
            "unknown" | "model" => Some(Units::Unknown),
            _ => None,
        }
    }

    /// What to say, once, of a model in unknown units.
    pub fn unknown_note(self) -> Option<&'static str> {
        (self == Units::Unknown).then_some("the file does not say what its lengths are in (shown as model units)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_quantity_says_its_unit_or_that_it_is_unknown() {
        let mm = Units::Millimetres;
        assert_eq!(
            (mm.length(), mm.area(), mm.per_length(), mm.per_area(), mm.name()),
            ("mm", "mm²", "1/mm", "1/mm²", Some("mm"))
        );
        let unknown = Units::Unknown;
        assert_eq!((unknown.length(), unknown.name()), ("model units", None));
        assert!(unknown.unknown_note().is_some() && mm.unknown_note().is_none());
        assert_eq!(Units::parse("MM"), Some(mm));
        assert_eq!(Units::parse("inch"), None);
    }
}
