//! What a colour legend says: one model for the viewer's legend and `vena render`'s, which only
//! paint it (egui, or rasterised onto the picture). The title; the bar, a colour map between the
//! ends of its range or, for labels, a key of the first labels' colours; and the values' true
//! range. Numbers have four significant digits whatever the model's units.

use crate::{CATEGORICAL, ColourBy, ColourMap};

/// The most labels a key shows.
pub const KEY_LABELS: usize = 12;

#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    pub title: String,
    pub bar: Bar,
    /// The values' true range, under the bar ("values 0.1200 to 3.400"); none for a key.
    pub note: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Bar {
    /// A colour ramp and the numbers at its two ends.
    Ramp { map: ColourMap, low: String, high: String },
    /// Each label's colour and its number.
    Key(Vec<(String, [u8; 3])>),
}

impl Legend {
    /// The legend of values coloured by `colour_by`, whose least and greatest are `full`.
    pub fn of(title: &str, colour_by: ColourBy, full: [f32; 2]) -> Legend {
        if colour_by.map == ColourMap::Categorical {
            let n = (full[1].max(0.0) as usize + 1).min(KEY_LABELS);
            let key = (0..n).map(|k| (k.to_string(), CATEGORICAL[k % CATEGORICAL.len()])).collect();
            return Legend { title: title.to_owned(), bar: Bar::Key(key), note: None };
        }
        let [lo, hi] = colour_by.range;
        Legend {
            title: title.to_owned(),
            bar: Bar::Ramp { map: colour_by.map, low: number(lo), high: number(hi) },
            note: Some(format!("values {} to {}", number(full[0]), number(full[1]))),
        }
    }
}

/// Four significant digits (at most six decimals): 0.001234, 12.35, 1234.
pub fn number(v: f32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = vena_mesh::stats::decimals(f64::from(v), 4, 0, 6);
    format!("{v:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_and_keys_say_the_same_in_every_unit() {
        let by = ColourBy { map: ColourMap::Viridis, range: [0.000_123_4, 0.002] };
        let l = Legend::of("Radius", by, [0.0001, 0.0025]);
        assert_eq!(l.bar, Bar::Ramp { map: ColourMap::Viridis, low: "0.000123".into(), high: "0.002000".into() });
        assert_eq!(l.note.as_deref(), Some("values 0.000100 to 0.002500"));
        assert_eq!(number(1234.5), "1234");
        assert_eq!(number(12.345), "12.35");
        let key = Legend::of("BranchId", ColourBy { map: ColourMap::Categorical, range: [0.0, 40.0] }, [0.0, 40.0]);
        let Bar::Key(entries) = key.bar else { panic!("a key") };
        assert_eq!(entries.len(), KEY_LABELS);
        assert_eq!(entries[3].0, "3");
    }
}
