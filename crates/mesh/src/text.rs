//! Text read from files (names, labels, notes, header lines) as a terminal may show it: control
//! characters, which could retitle or clear the terminal or fake lines of output, are written as
//! `\u{…}` escapes, and a message quoting a file can be cut short so it is never buried.

/// `text` with every control character (C0, C1 and DEL, newlines too) written as `\u{…}`.
pub fn escape_controls(text: &str) -> String {
    printable(text, usize::MAX)
}

/// [`escape_controls`], cut to at most `max` characters (escapes included) with "…" after.
pub fn printable(text: &str, max: usize) -> String {
    let mut out = String::new();
    let mut shown = 0usize;
    for c in text.chars() {
        let piece: String = if c.is_control() { c.escape_unicode().collect() } else { c.to_string() };
        shown = shown.saturating_add(piece.chars().count());
        if shown > max {
            out.push('…');
            break;
        }
        out.push_str(&piece);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_are_escaped_and_long_text_cut() {
        assert_eq!(escape_controls("A\x1b]0;x\x07\u{9b}2J\nB"), "A\\u{1b}]0;x\\u{7}\\u{9b}2J\\u{a}B");
        assert_eq!(escape_controls("vena ü 中"), "vena ü 中");
        assert_eq!(printable("abcdef", 4), "abcd…");
        assert_eq!(printable("\0\0", 6), "\\u{0}…");
    }
}
