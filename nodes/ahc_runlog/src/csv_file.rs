//! Writing the channel CSV at a fixed row rate, and reading it back (plots).

use crate::channels::{csv_header, csv_row, Channels, TIME};
use crate::error::RunLogError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The channel CSV being written.
pub struct CsvWriter {
    out: BufWriter<File>,
    path: PathBuf,
    rows: u64,
}

impl CsvWriter {
    /// Creates the file and writes the header.
    pub fn create(path: &Path) -> Result<CsvWriter, RunLogError> {
        let f = File::create(path).map_err(|e| RunLogError::io(path, e))?;
        let mut w = CsvWriter { out: BufWriter::new(f), path: path.to_path_buf(), rows: 0 };
        writeln!(w.out, "{}", csv_header()).map_err(|e| RunLogError::io(path, e))?;
        Ok(w)
    }

    pub fn write_row(&mut self, t: f64, c: &Channels) -> Result<(), RunLogError> {
        self.rows += 1;
        writeln!(self.out, "{}", csv_row(t, c)).map_err(|e| RunLogError::io(&self.path, e))
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Hands what is buffered to the operating system.
    pub fn flush(&mut self) -> Result<(), RunLogError> {
        self.out.flush().map_err(|e| RunLogError::io(&self.path, e))
    }
}

/// When rows are due: at `k / rate` s for k = 0, 1, ...
#[derive(Debug, Clone)]
pub struct RowClock {
    period: f64,
    next: u64,
}

/// After a gap longer than this (s) with no data, the rows of the gap are
/// not filled in: one row, then the grid continues from the new time.
const MAX_FILL: f64 = 1.0;

impl RowClock {
    /// `rate` in Hz.
    pub fn new(rate: f64) -> RowClock {
        RowClock { period: 1.0 / rate, next: 0 }
    }

    /// The grid times in (last call, `t`] at which a row is due, given that
    /// data up to `t` has arrived (a half period of tolerance absorbs the
    /// rounding of tick times). After a gap of more than a second only the
    /// newest grid time is returned.
    pub fn due(&mut self, t: f64) -> Vec<f64> {
        let eps = 1e-9;
        let mut out = Vec::new();
        if (self.next as f64) * self.period > t + eps {
            return out;
        }
        let last = ((t + eps) / self.period).floor() as u64;
        if (last - self.next) as f64 * self.period > MAX_FILL {
            self.next = last;
        }
        while self.next <= last {
            out.push(self.next as f64 * self.period);
            self.next += 1;
        }
        out
    }
}

/// A channel CSV read back: the columns by header.
#[derive(Debug, Clone)]
pub struct RunTable {
    pub headers: Vec<String>,
    /// One vector per header; an empty cell is NaN.
    pub columns: Vec<Vec<f64>>,
}

impl RunTable {
    pub fn read(path: &Path) -> Result<RunTable, RunLogError> {
        let text = std::fs::read_to_string(path).map_err(|e| RunLogError::io(path, e))?;
        Self::parse(&text).map_err(|reason| RunLogError::format(path, reason))
    }

    /// Parses CSV text; the first column must be `t [s]`.
    pub fn parse(text: &str) -> Result<RunTable, String> {
        let mut lines = text.lines();
        let headers: Vec<String> = lines.next().ok_or("empty file")?.split(',').map(|h| h.trim().to_string()).collect();
        if headers.first().map(String::as_str) != Some(TIME) {
            return Err(format!(
                "the first column is `{}`, not `{TIME}`",
                headers.first().cloned().unwrap_or_default()
            ));
        }
        let mut columns = vec![Vec::new(); headers.len()];
        for (i, line) in lines.enumerate() {
            if line.is_empty() {
                continue;
            }
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != headers.len() {
                // A run cut short by a crash may end in half a line.
                if i > 0 && cells.len() < headers.len() && text.ends_with(line) {
                    break;
                }
                return Err(format!("line {}: {} cells, {} headers", i + 2, cells.len(), headers.len()));
            }
            for (col, cell) in columns.iter_mut().zip(&cells) {
                let cell = cell.trim();
                let v = if cell.is_empty() {
                    f64::NAN
                } else {
                    cell.parse().map_err(|_| format!("line {}: `{cell}` is not a number", i + 2))?
                };
                col.push(v);
            }
        }
        Ok(RunTable { headers, columns })
    }

    /// The column with this header, if the file has it.
    pub fn column(&self, header: &str) -> Option<&[f64]> {
        self.headers.iter().position(|h| h == header).map(|i| self.columns[i].as_slice())
    }

    pub fn time(&self) -> &[f64] {
        &self.columns[0]
    }

    pub fn rows(&self) -> usize {
        self.columns[0].len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channels::{COLUMNS, DEVIATION, PT1};

    #[test]
    fn rows_fall_on_the_grid_and_long_gaps_are_not_filled() {
        let mut c = RowClock::new(100.0);
        assert_eq!(c.due(0.0), vec![0.0]);
        assert!(c.due(0.005).is_empty());
        let d = c.due(0.0300000001);
        assert_eq!(d.len(), 3);
        assert!((d[2] - 0.03).abs() < 1e-12);
        let after_gap = c.due(10.0);
        assert_eq!(after_gap.len(), 1);
        assert!((after_gap[0] - 10.0).abs() < 1e-9);
        assert!((c.due(10.01)[0] - 10.01).abs() < 1e-9);
    }

    #[test]
    fn a_written_csv_reads_back() {
        let dir = std::env::temp_dir().join(format!("ahc-runlog-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("channels.csv");
        let mut w = CsvWriter::create(&path).unwrap();
        for i in 0..10 {
            let c = Channels { p_supply: 260e5, deviation: i as f64 * 1e-3, ..Channels::default() };
            w.write_row(i as f64 * 0.01, &c).unwrap();
        }
        w.flush().unwrap();
        let t = RunTable::read(&path).unwrap();
        assert_eq!(t.headers.len(), COLUMNS.len() + 1);
        assert_eq!(t.rows(), 10);
        assert_eq!(t.column(PT1).unwrap()[3], 260.0);
        assert_eq!(t.column(DEVIATION).unwrap()[9], 9.0);
        assert!(t.column("motor speed [rpm]").unwrap()[0].is_nan());
        assert!(t.column("nothing").is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_half_written_last_line_is_dropped_but_bad_cells_are_errors() {
        let ok = RunTable::parse("t [s],a [m]\n0.0,1\n0.1,2\n0.2").unwrap();
        assert_eq!(ok.rows(), 2);
        assert!(RunTable::parse("t [s],a [m]\n0.0,x\n").unwrap_err().contains("not a number"));
        assert!(RunTable::parse("time,a\n").is_err());
    }
}
