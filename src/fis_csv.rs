//! `fuzzypilot fis eval`'s table: input rows as CSV (a header of input names) in, one CSV row of
//! outputs per input row out, full precision, NaN as `nan`.

use std::io::Write;

use fuzzypilot_fuzzy::{Engine, Mode};

use crate::error::StudyError;

fn fmt_value(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else {
        format!("{x}")
    }
}

/// Evaluates every row of `text` (CSV from `source`, named in errors with its line) in `mode`
/// and writes
/// the outputs to `out`. Columns may come in any order; a missing or unknown column, a bad
/// number or a short row is an error naming the line.
///
/// ```
/// use fuzzypilot_fuzzy::Mode;
/// let engine = fuzzypilot_fuzzy::Engine::new(fuzzypilot_sim::paper_fis()).unwrap();
/// let mut out = Vec::new();
/// let csv = "target_angle,target_distance,obstacle_angle,obstacle_distance\n0,3000,0,100\n";
/// fuzzypilot::eval_csv(&engine, csv, "rows.csv", Mode::Exact, &mut out).unwrap();
/// assert!(String::from_utf8(out).unwrap().starts_with("speed,heading_change\n"));
/// let err = fuzzypilot::eval_csv(&engine, "obstacle_distance\nx\n", "rows.csv", Mode::Exact, &mut Vec::new());
/// assert!(err.unwrap_err().to_string().starts_with("rows.csv: line 1: no column for input `obstacle_angle`"));
/// ```
pub fn eval_csv(
    engine: &Engine,
    text: &str,
    source: &str,
    mode: Mode,
    out: &mut impl Write,
) -> Result<(), StudyError> {
    let bad = |m: String| StudyError::Io(format!("{source}: {m}"));
    let io = |e: std::io::Error| StudyError::Io(format!("writing the outputs: {e}"));
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| bad(format!("cannot read the header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    let names = engine.input_names();
    let mut cols = Vec::new();
    for n in &names {
        let k = header.iter().position(|h| h == n).ok_or_else(|| {
            bad(format!(
                "line 1: no column for input `{n}` (header has {})",
                header.join(", ")
            ))
        })?;
        cols.push(k);
    }
    if let Some(extra) = header.iter().find(|h| !names.contains(&h.as_str())) {
        return Err(bad(format!(
            "line 1: column `{extra}` is not an input of the system (inputs: {})",
            names.join(", ")
        )));
    }
    let mut ws = engine.workspace();
    let mut y = vec![0.0; engine.n_outputs()];
    let mut x = vec![0.0; names.len()];
    writeln!(out, "{}", engine.output_names().join(",")).map_err(io)?;
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| bad(format!("line {}: {e}", i + 2)))?;
        for (k, &c) in cols.iter().enumerate() {
            let v = rec.get(c).unwrap_or("");
            x[k] = v.parse::<f64>().map_err(|_| {
                bad(format!(
                    "line {}: `{}` value `{v}` is not a number",
                    i + 2,
                    names[k]
                ))
            })?;
        }
        engine.process_mode(&x, &mut ws, &mut y, mode);
        let row: Vec<String> = y.iter().map(|v| fmt_value(*v)).collect();
        writeln!(out, "{}", row.join(",")).map_err(io)?;
    }
    Ok(())
}
