//! The CSV heave record: `t,heave[,roll,pitch]` in s, m (up), rad, rad;
//! an optional header line naming those columns, `#` comments and blank
//! lines. Rows are read one at a time so that a bad row is reported and
//! skipped like a bad sentence of a live stream.

use super::number::decimal;
use super::{excerpt, FrameError, MruSample};

/// One row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsvRow {
    /// s from the start of the record.
    pub t: f64,
    pub sample: MruSample,
}

/// The two headers a record may start with.
const HEADERS: [&str; 2] = ["t,heave", "t,heave,roll,pitch"];

/// Reads one line: a row, `Ok(None)` for a header, comment or blank line,
/// or why it is not a row.
pub fn parse_line(line: &str) -> Result<Option<CsvRow>, FrameError> {
    let line = line.trim();
    if line.is_empty() || line.starts_with('#') {
        return Ok(None);
    }
    let compact: String = line.chars().filter(|c| !c.is_whitespace()).collect();
    if HEADERS.contains(&compact.as_str()) {
        return Ok(None);
    }
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != 2 && fields.len() != 4 {
        return Err(FrameError::malformed(format!(
            "CSV row has {} columns, not 2 (t,heave) or 4 (t,heave,roll,pitch): `{}`",
            fields.len(),
            excerpt(line.as_bytes(), 60)
        )));
    }
    let mut v = [0.0; 4];
    for (i, f) in fields.iter().enumerate() {
        v[i] = decimal(f.as_bytes()).or_else(|| scientific(f)).ok_or_else(|| {
            FrameError::malformed(format!("CSV column {} is not a number: `{}`", i + 1, excerpt(line.as_bytes(), 60)))
        })?;
    }
    Ok(Some(CsvRow { t: v[0], sample: MruSample { heave: v[1], roll: v[2], pitch: v[3], ..MruSample::default() } }))
}

/// `1.5e-3` as written by `ahc sim --csv` and most tools; still no `inf`/`NaN`.
fn scientific(f: &str) -> Option<f64> {
    let (mantissa, exponent) = f.split_once(['e', 'E'])?;
    let exponent = exponent.strip_prefix('+').unwrap_or(exponent);
    let e: i32 = exponent.parse().ok().filter(|e: &i32| e.abs() <= 300)?;
    let m = decimal(mantissa.as_bytes())?;
    Some(m * 10f64.powi(e)).filter(|v| v.is_finite())
}

/// Every row of a record, with the errors of the lines that were not rows
/// (1-based line numbers), and rows whose time does not increase rejected.
pub fn parse(text: &str) -> (Vec<CsvRow>, Vec<(usize, FrameError)>) {
    let mut rows: Vec<CsvRow> = Vec::new();
    let mut errors = Vec::new();
    for (i, line) in text.lines().enumerate() {
        match parse_line(line) {
            Ok(Some(row)) => match rows.last() {
                Some(last) if row.t <= last.t => errors.push((
                    i + 1,
                    FrameError::malformed(format!("CSV time {} does not increase after {}", row.t, last.t)),
                )),
                _ => rows.push(row),
            },
            Ok(None) => {}
            Err(e) => errors.push((i + 1, e)),
        }
    }
    (rows, errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_layouts_and_reports_bad_rows() {
        let text = "t,heave,roll,pitch\n0,0.1,0.01,-0.02\n# note\n0.01, 0.2 ,0.0,0.0\n0.005,1,0,0\n0.02,x,0,0\n0.03,1e-2,0,0\n";
        let (rows, errors) = parse(text);
        assert_eq!(rows.len(), 3);
        assert_eq!((rows[0].sample.roll, rows[0].sample.pitch), (0.01, -0.02));
        assert_eq!(rows[2].sample.heave, 0.01);
        assert_eq!(errors.iter().map(|(l, _)| *l).collect::<Vec<_>>(), [5, 6]);
        assert_eq!(parse("t,heave\n1,2\n").0[0].sample.heave, 2.0);
        assert!(parse_line("1,2,3").is_err() && parse_line("1,inf").is_err() && parse_line("1,1e999").is_err());
    }
}
