//! MATLAB's `.fis` text format (Fuzzy Logic Toolbox): reading and writing, Mamdani and Sugeno.
//!
//! A `.fis` file carries no integration resolution: its Mamdani outputs are read as
//! `Centroid` (etc.) without one, so they are defuzzified exactly where the aggregate is
//! piecewise linear and otherwise at [`crate::DEFAULT_RESOLUTION`] samples, not MATLAB's 101.
//!
//! Each membership function's `.fis` name and parameter order come from the shape table
//! (`term::SHAPES`) that the FLL reader shares, so the reader and the writer cannot disagree.

mod read;
mod write;

pub use read::parse_str;
pub use write::to_string;

fn unquote(v: &str) -> &str {
    v.trim().trim_matches('\'')
}

fn numbers(v: &str) -> Option<Vec<f64>> {
    let v = v.trim().trim_start_matches('[').trim_end_matches(']');
    v.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().ok())
        .collect()
}

/// fuzzylite's `.fis` name of a norm: its class name in snake case (`EinsteinProduct` ->
/// `einstein_product`).
fn snake(name: &str) -> String {
    let mut o = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                o.push('_');
            }
            o.push(c.to_ascii_lowercase());
        } else {
            o.push(c);
        }
    }
    o
}
