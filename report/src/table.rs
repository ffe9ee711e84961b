//! A CSV file read by header name: columns are looked up by name, extra columns are ignored.

use std::path::{Path, PathBuf};

use crate::error::ReportError;

/// The records of one CSV file with a header line.
#[derive(Debug, Clone)]
pub struct CsvTable {
    path: PathBuf,
    headers: Vec<String>,
    records: Vec<csv::StringRecord>,
}

impl CsvTable {
    /// Reads the whole file. Surrounding whitespace of fields and headers is trimmed.
    pub fn read(path: &Path) -> Result<CsvTable, ReportError> {
        let bad = |e: csv::Error| ReportError::Csv { path: path.to_path_buf(), reason: e.to_string() };
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_path(path).map_err(|e| match e.kind() {
            csv::ErrorKind::Io(_) => ReportError::read(path, std::io::Error::other(e.to_string())),
            _ => bad(e),
        })?;
        let headers = reader.headers().map_err(bad)?.iter().map(str::to_string).collect();
        let records = reader.records().collect::<Result<Vec<_>, _>>().map_err(bad)?;
        Ok(CsvTable { path: path.to_path_buf(), headers, records })
    }

    pub fn len(&self) -> usize {
        self.records.len()
    }

    pub fn has(&self, column: &str) -> bool {
        self.index(column).is_some()
    }

    fn index(&self, column: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == column)
    }

    fn require(&self, column: &str) -> Result<usize, ReportError> {
        self.index(column).ok_or_else(|| ReportError::MissingColumn { path: self.path.clone(), column: column.to_string() })
    }

    /// A numeric column; empty fields read as NaN, `nan`/`inf` as usual.
    pub fn numbers(&self, column: &str) -> Result<Vec<f64>, ReportError> {
        let c = self.require(column)?;
        self.records
            .iter()
            .enumerate()
            .map(|(row, r)| {
                let field = r.get(c).unwrap_or("");
                if field.is_empty() {
                    return Ok(f64::NAN);
                }
                field.parse::<f64>().map_err(|_| ReportError::BadNumber {
                    path: self.path.clone(),
                    line: row + 2,
                    column: column.to_string(),
                    value: field.to_string(),
                })
            })
            .collect()
    }

    /// A text column.
    pub fn strings(&self, column: &str) -> Result<Vec<String>, ReportError> {
        let c = self.require(column)?;
        Ok(self.records.iter().map(|r| r.get(c).unwrap_or("").to_string()).collect())
    }

    /// Agent numbers (or edge ends) as integers.
    pub fn indices(&self, column: &str) -> Result<Vec<usize>, ReportError> {
        let values = self.numbers(column)?;
        values
            .iter()
            .enumerate()
            .map(|(row, v)| {
                if v.is_finite() && *v >= 0.0 && v.fract() == 0.0 {
                    Ok(*v as usize)
                } else {
                    Err(ReportError::BadNumber { path: self.path.clone(), line: row + 2, column: column.to_string(), value: v.to_string() })
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_by_name_with_extra_columns_and_blanks() {
        let dir = std::env::temp_dir().join(format!("report-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("t.csv");
        std::fs::write(&path, "t, agent,extra,status\n0.0,1,x,solved\n0.5,2,,max_time\n").expect("write");
        let t = CsvTable::read(&path).expect("read");
        assert_eq!(t.numbers("t").expect("t"), vec![0.0, 0.5]);
        assert_eq!(t.indices("agent").expect("agent"), vec![1, 2]);
        assert_eq!(t.strings("status").expect("status"), vec!["solved", "max_time"]);
        assert!(matches!(t.numbers("nope"), Err(ReportError::MissingColumn { .. })));
        assert!(matches!(t.numbers("extra"), Err(ReportError::BadNumber { line: 2, .. })));
        std::fs::remove_dir_all(&dir).ok();
    }
}
