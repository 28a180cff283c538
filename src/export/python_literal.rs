//! Numbers and names written as Python literals that read back exactly.
//!
//! A finite f64 is written as Rust's shortest round-trip form (`{:?}`: `0.12075`, `1e-7`,
//! `-0.0`), which Python's correctly rounded `float()` parser reads back to the same bits;
//! the export test checks every sample of a script against the record's bits. A name is a
//! JSON string, which is also a valid Python string literal (the same escapes).

/// `value` as a Python float literal. The case refuses non-finite values before writing.
pub(super) fn float(value: f64) -> String {
    format!("{value:?}")
}

/// A tuple of floats, `(0.5, -0.5, 0.5)`.
pub(super) fn floats(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|v| float(*v)).collect();
    format!("({},)", items.join(", "))
}

/// `text` as a Python string literal.
pub(super) fn string(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_else(|_| "\"\"".to_owned())
}

/// `Some(text)` as a string literal, `None` as Python's `None`.
pub(super) fn optional_string(text: Option<&str>) -> String {
    text.map_or_else(|| "None".to_owned(), string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_written_in_a_form_that_parses_back_to_the_same_bits() {
        for v in [
            0.1,
            0.1 + 0.2,
            -0.0,
            1e300,
            f64::MIN_POSITIVE,
            5e-324,
            0.984418827888642,
            120.75e-3,
            f64::MAX,
        ] {
            let text = float(v);
            // Python's float() grammar: digits, a point, an exponent; Rust's parser is
            // correctly rounded as Python's is.
            assert!(
                text.chars()
                    .all(|c| c.is_ascii_digit() || "-.e".contains(c)),
                "{text}"
            );
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{text}"
            );
        }
        assert_eq!(floats(&[1.0]), "(1.0,)");
    }

    #[test]
    fn names_are_quoted_and_escaped() {
        assert_eq!(string("base_link"), "\"base_link\"");
        assert_eq!(string("a\"b\\c\n"), "\"a\\\"b\\\\c\\n\"");
        assert_eq!(optional_string(None), "None");
    }
}
