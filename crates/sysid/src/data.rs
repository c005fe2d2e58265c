//! Identification data: [`IdData`] holds sampled outputs and inputs of one or more experiments with a common
//! sample time, channel names and units (MATLAB `iddata`, ControlSystemIdentification.jl `iddata`).
//!
//! Import: CSV (header-aware, columns chosen by name or index) and XLSX (calamine), including the layout of the
//! thesis' script B.4 (time, pressure at (-1.25,0), pressure at (0,0), actuator movement). Export: CSV.
//! Bad files are errors that name the row (1-based line of the file) and the column: ragged rows, non-numeric or
//! empty cells, NaN/infinite values, a non-uniform time column.

use std::io::Write;
use std::ops::Range;
use std::path::Path;

use crate::error::{Result, SysidError};

/// One experiment: `y[i]` is output channel `i`, `u[j]` input channel `j`, all of the same length.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Output channels.
    pub y: Vec<Vec<f64>>,
    /// Input channels.
    pub u: Vec<Vec<f64>>,
}

impl Experiment {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.y.first().or(self.u.first()).map_or(0, |c| c.len())
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Sampled input/output data of one or more experiments.
#[derive(Debug, Clone, PartialEq)]
pub struct IdData {
    ts: f64,
    /// Output channel names.
    pub output_names: Vec<String>,
    /// Input channel names.
    pub input_names: Vec<String>,
    /// Output units (may be empty strings).
    pub output_units: Vec<String>,
    /// Input units (may be empty strings).
    pub input_units: Vec<String>,
    experiments: Vec<Experiment>,
}

impl IdData {
    /// Data of one experiment from output channels `y` and input channels `u` sampled every `ts` seconds.
    pub fn new(y: Vec<Vec<f64>>, u: Vec<Vec<f64>>, ts: f64) -> Result<Self> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(SysidError::param("ts", ts, "sample time must be positive and finite"));
        }
        let exp = Experiment { y, u };
        check_experiment(&exp, None)?;
        let ny = exp.y.len();
        let nu = exp.u.len();
        Ok(IdData {
            ts,
            output_names: (0..ny).map(|i| format!("y{}", i + 1)).collect(),
            input_names: (0..nu).map(|i| format!("u{}", i + 1)).collect(),
            output_units: vec![String::new(); ny],
            input_units: vec![String::new(); nu],
            experiments: vec![exp],
        })
    }

    /// Single-input single-output data.
    pub fn siso(y: Vec<f64>, u: Vec<f64>, ts: f64) -> Result<Self> {
        Self::new(vec![y], vec![u], ts)
    }

    /// Sets channel names (builder style); the lengths must match the channel counts.
    pub fn with_names(mut self, outputs: &[&str], inputs: &[&str]) -> Result<Self> {
        if outputs.len() != self.n_outputs() {
            return Err(SysidError::Dimension {
                what: "output names".into(),
                expected: self.n_outputs(),
                found: outputs.len(),
            });
        }
        if inputs.len() != self.n_inputs() {
            return Err(SysidError::Dimension {
                what: "input names".into(),
                expected: self.n_inputs(),
                found: inputs.len(),
            });
        }
        self.output_names = outputs.iter().map(|s| s.to_string()).collect();
        self.input_names = inputs.iter().map(|s| s.to_string()).collect();
        Ok(self)
    }

    /// Sample time in seconds.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Number of output channels.
    pub fn n_outputs(&self) -> usize {
        self.experiments[0].y.len()
    }

    /// Number of input channels.
    pub fn n_inputs(&self) -> usize {
        self.experiments[0].u.len()
    }

    /// Number of experiments.
    pub fn n_experiments(&self) -> usize {
        self.experiments.len()
    }

    /// The experiments.
    pub fn experiments(&self) -> &[Experiment] {
        &self.experiments
    }

    /// Mutable access to the experiments (lengths must stay consistent; checked by the consumers).
    pub fn experiments_mut(&mut self) -> &mut [Experiment] {
        &mut self.experiments
    }

    /// Samples of experiment `e`.
    pub fn len(&self, e: usize) -> usize {
        self.experiments.get(e).map_or(0, |x| x.len())
    }

    /// Total number of samples over all experiments.
    pub fn total_len(&self) -> usize {
        self.experiments.iter().map(|x| x.len()).sum()
    }

    /// Output channel `i` of experiment `e`.
    pub fn y(&self, i: usize, e: usize) -> &[f64] {
        &self.experiments[e].y[i]
    }

    /// Input channel `j` of experiment `e`.
    pub fn u(&self, j: usize, e: usize) -> &[f64] {
        &self.experiments[e].u[j]
    }

    /// Samples `range` of every experiment (MATLAB `data(a:b)`, 0-based, end exclusive).
    pub fn slice(&self, range: Range<usize>) -> Result<Self> {
        let mut out = self.clone();
        for (k, ex) in out.experiments.iter_mut().enumerate() {
            let n = ex.len();
            if range.start >= range.end || range.end > n {
                return Err(SysidError::param(
                    "range",
                    format!("{}..{}", range.start, range.end),
                    format!("experiment {k} has {n} samples"),
                ));
            }
            for c in ex.y.iter_mut().chain(ex.u.iter_mut()) {
                *c = c[range.clone()].to_vec();
            }
        }
        Ok(out)
    }

    /// Experiment `e` alone.
    pub fn experiment(&self, e: usize) -> Result<Self> {
        if e >= self.experiments.len() {
            return Err(SysidError::param(
                "experiment",
                e,
                format!("there are {}", self.experiments.len()),
            ));
        }
        let mut out = self.clone();
        out.experiments = vec![self.experiments[e].clone()];
        Ok(out)
    }

    /// Multi-experiment data: the experiments of `self` followed by those of `other` (MATLAB `merge`). Sample
    /// time and channel counts must agree.
    pub fn merge(&self, other: &IdData) -> Result<Self> {
        if (self.ts - other.ts).abs() > 1e-12 * self.ts.max(other.ts) {
            return Err(SysidError::param("ts", other.ts, format!("differs from {}", self.ts)));
        }
        if self.n_outputs() != other.n_outputs() || self.n_inputs() != other.n_inputs() {
            return Err(SysidError::Dimension {
                what: "channels of merged data".into(),
                expected: self.n_outputs() + self.n_inputs(),
                found: other.n_outputs() + other.n_inputs(),
            });
        }
        let mut out = self.clone();
        out.experiments.extend(other.experiments.iter().cloned());
        Ok(out)
    }

    /// Keeps only output `i` and input `j` (a SISO view).
    pub fn select(&self, output: usize, input: usize) -> Result<Self> {
        if output >= self.n_outputs() {
            return Err(SysidError::param(
                "output",
                output,
                format!("there are {} outputs", self.n_outputs()),
            ));
        }
        if input >= self.n_inputs() {
            return Err(SysidError::param(
                "input",
                input,
                format!("there are {} inputs", self.n_inputs()),
            ));
        }
        let mut out = self.clone();
        for ex in &mut out.experiments {
            ex.y = vec![ex.y[output].clone()];
            ex.u = vec![ex.u[input].clone()];
        }
        out.output_names = vec![self.output_names[output].clone()];
        out.input_names = vec![self.input_names[input].clone()];
        out.output_units = vec![self.output_units[output].clone()];
        out.input_units = vec![self.input_units[input].clone()];
        Ok(out)
    }

    /// Refuses data with a constant channel (every sample of every experiment equal, within `1e-12` of its
    /// magnitude): a constant input excites nothing and a constant output shows nothing, so any model fitted to
    /// them would be arbitrary. The error names the channel and its value.
    pub fn check_excitation(&self) -> Result<()> {
        let chans = (0..self.n_inputs())
            .map(|j| (format!("input {}", self.input_names[j]), true, j))
            .chain((0..self.n_outputs()).map(|i| (format!("output {}", self.output_names[i]), false, i)));
        for (name, is_input, k) in chans {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for ex in &self.experiments {
                let c = if is_input { &ex.u[k] } else { &ex.y[k] };
                for &v in c {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            if lo.is_finite() && hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
                return Err(SysidError::ConstantChannel {
                    channel: name,
                    value: lo,
                });
            }
        }
        Ok(())
    }

    /// Replaces the data of experiment `e` (used by preprocessing).
    pub(crate) fn set_experiment(&mut self, e: usize, ex: Experiment) {
        self.experiments[e] = ex;
    }

    /// Makes data with a new sample time (used by decimation).
    pub(crate) fn with_ts(mut self, ts: f64) -> Self {
        self.ts = ts;
        self
    }

    /// Writes experiment `e` as CSV: `time, outputs..., inputs...` with a header of the channel names.
    pub fn write_csv(&self, path: &Path, e: usize) -> Result<()> {
        let io = |err: std::io::Error| SysidError::Io {
            path: path.display().to_string(),
            reason: err.to_string(),
        };
        let f = std::fs::File::create(path).map_err(io)?;
        let mut w = std::io::BufWriter::new(f);
        self.write_csv_to(&mut w, e).map_err(io)?;
        w.flush().map_err(io)
    }

    /// Writes experiment `e` as CSV text to any writer.
    pub fn write_csv_to(&self, w: &mut impl Write, e: usize) -> std::io::Result<()> {
        let ex = &self.experiments[e];
        let mut head = vec!["time".to_string()];
        head.extend(self.output_names.iter().cloned());
        head.extend(self.input_names.iter().cloned());
        writeln!(w, "{}", head.join(","))?;
        for k in 0..ex.len() {
            let mut row = vec![format!("{}", k as f64 * self.ts)];
            row.extend(ex.y.iter().map(|c| format!("{}", c[k])));
            row.extend(ex.u.iter().map(|c| format!("{}", c[k])));
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    }
}

fn check_experiment(ex: &Experiment, expect: Option<(usize, usize)>) -> Result<()> {
    if ex.y.is_empty() && ex.u.is_empty() {
        return Err(SysidError::param("channels", 0, "data needs at least one channel"));
    }
    if let Some((ny, nu)) = expect {
        if ex.y.len() != ny {
            return Err(SysidError::Dimension {
                what: "outputs".into(),
                expected: ny,
                found: ex.y.len(),
            });
        }
        if ex.u.len() != nu {
            return Err(SysidError::Dimension {
                what: "inputs".into(),
                expected: nu,
                found: ex.u.len(),
            });
        }
    }
    let n = ex.len();
    for (name, chans) in [("output", &ex.y), ("input", &ex.u)] {
        for (i, c) in chans.iter().enumerate() {
            if c.len() != n {
                return Err(SysidError::Dimension {
                    what: format!("{name} {i} length"),
                    expected: n,
                    found: c.len(),
                });
            }
            if let Some((k, v)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SysidError::Cell {
                    row: k + 1,
                    column: format!("{name} {i}"),
                    reason: format!("non-finite value {v}"),
                });
            }
        }
    }
    Ok(())
}

/// A column chosen by header name or by 0-based index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Column {
    /// By header name (exact match, then case-insensitive).
    Name(String),
    /// By 0-based index.
    Index(usize),
}

impl Column {
    /// Parses a user string: an unsigned integer is an index, anything else a name.
    pub fn parse(s: &str) -> Column {
        match s.trim().parse::<usize>() {
            Ok(i) => Column::Index(i),
            Err(_) => Column::Name(s.trim().to_string()),
        }
    }
}

/// A numeric table read from CSV or XLSX: optional header and rows of finite numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct DataTable {
    /// Column names (from the header, or `col1..` when there was none).
    pub names: Vec<String>,
    /// Whether the file had a header row.
    pub has_header: bool,
    /// Columns of values.
    pub columns: Vec<Vec<f64>>,
}

impl DataTable {
    /// Index of a column.
    pub fn index(&self, c: &Column) -> Result<usize> {
        let available = || self.names.join(", ");
        match c {
            Column::Index(i) if *i < self.names.len() => Ok(*i),
            Column::Index(i) => Err(SysidError::NoColumn {
                name: i.to_string(),
                available: available(),
            }),
            Column::Name(n) => self
                .names
                .iter()
                .position(|h| h == n)
                .or_else(|| self.names.iter().position(|h| h.eq_ignore_ascii_case(n)))
                .ok_or_else(|| SysidError::NoColumn {
                    name: n.clone(),
                    available: available(),
                }),
        }
    }

    /// Number of data rows.
    pub fn n_rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.len())
    }

    /// The line of the file holding data row `k` (1-based, header counted).
    fn line(&self, k: usize) -> usize {
        k + 1 + usize::from(self.has_header)
    }
}

/// Which columns make an [`IdData`] and how it is sampled.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layout {
    /// Output columns.
    pub outputs: Vec<Column>,
    /// Input columns.
    pub inputs: Vec<Column>,
    /// Optional time column: must be uniformly spaced and gives the sample time.
    pub time: Option<Column>,
    /// Sample time (required without a time column; checked against it otherwise).
    pub ts: Option<f64>,
    /// Units of the outputs (optional).
    pub output_units: Vec<String>,
    /// Units of the inputs (optional).
    pub input_units: Vec<String>,
}

impl Layout {
    /// The layout of the thesis' script B.4 spreadsheet (`act_data01.xlsx`): column 0 time [s], column 1 pressure
    /// at (-1.25,0) [Pa], column 2 pressure at (0,0) [Pa], column 3 actuator movement [m]. Outputs are the two
    /// pressures, the input is the actuator movement.
    pub fn script_b4() -> Layout {
        Layout {
            outputs: vec![Column::Index(1), Column::Index(2)],
            inputs: vec![Column::Index(3)],
            time: Some(Column::Index(0)),
            ts: None,
            output_units: vec!["Pa".into(), "Pa".into()],
            input_units: vec!["m".into()],
        }
    }

    /// Builds [`IdData`] from a table.
    pub fn apply(&self, t: &DataTable) -> Result<IdData> {
        let n = t.n_rows();
        if n < 2 {
            return Err(SysidError::TooFewSamples {
                what: "data file".into(),
                needed: 2,
                found: n,
            });
        }
        let ts = match &self.time {
            Some(c) => {
                let i = t.index(c)?;
                let tc = &t.columns[i];
                let dt = tc[1] - tc[0];
                if !(dt > 0.0) {
                    return Err(SysidError::NonUniformTime {
                        row: t.line(1),
                        column: t.names[i].clone(),
                        step: dt,
                        expected: f64::NAN,
                    });
                }
                let tol = 1e-6 * dt.max(tc[n - 1].abs() * 1e-9);
                for k in 1..n {
                    let step = tc[k] - tc[k - 1];
                    // Uniform up to printing precision: relative 1e-4 of the step.
                    if (step - dt).abs() > 1e-4 * dt + tol {
                        return Err(SysidError::NonUniformTime {
                            row: t.line(k),
                            column: t.names[i].clone(),
                            step,
                            expected: dt,
                        });
                    }
                }
                let dt_mean = (tc[n - 1] - tc[0]) / (n - 1) as f64;
                if let Some(ts) = self.ts {
                    if (ts - dt_mean).abs() > 1e-4 * ts {
                        return Err(SysidError::param(
                            "ts",
                            ts,
                            format!("time column {} has step {dt_mean}", t.names[i]),
                        ));
                    }
                    ts
                } else {
                    dt_mean
                }
            }
            None => self
                .ts
                .ok_or_else(|| SysidError::param("ts", "none", "give a sample time or a time column"))?,
        };
        let pick = |cols: &[Column]| -> Result<(Vec<Vec<f64>>, Vec<String>)> {
            let mut v = vec![];
            let mut names = vec![];
            for c in cols {
                let i = t.index(c)?;
                v.push(t.columns[i].clone());
                names.push(t.names[i].clone());
            }
            Ok((v, names))
        };
        let (y, yn) = pick(&self.outputs)?;
        let (u, un) = pick(&self.inputs)?;
        let mut d = IdData::new(y, u, ts)?;
        d.output_names = yn;
        d.input_names = un;
        let units = |given: &[String], k: usize| -> Vec<String> {
            (0..k).map(|i| given.get(i).cloned().unwrap_or_default()).collect()
        };
        d.output_units = units(&self.output_units, d.n_outputs());
        d.input_units = units(&self.input_units, d.n_inputs());
        Ok(d)
    }
}

fn parse_cell(s: &str, line: usize, col: &str) -> Result<f64> {
    let t = s.trim();
    if t.is_empty() {
        return Err(SysidError::Cell {
            row: line,
            column: col.into(),
            reason: "empty cell".into(),
        });
    }
    let v: f64 = t.parse().map_err(|_| SysidError::Cell {
        row: line,
        column: col.into(),
        reason: format!("not a number: {t:?}"),
    })?;
    if !v.is_finite() {
        return Err(SysidError::Cell {
            row: line,
            column: col.into(),
            reason: format!("non-finite value {t}"),
        });
    }
    Ok(v)
}

fn is_header(fields: &[String]) -> bool {
    fields.iter().any(|f| {
        let t = f.trim();
        !t.is_empty() && t.parse::<f64>().is_err()
    })
}

fn table_from_rows(rows: Vec<Vec<String>>) -> Result<DataTable> {
    let mut it = rows.into_iter().enumerate().peekable();
    let first = match it.peek() {
        Some((_, r)) => r.clone(),
        None => {
            return Err(SysidError::TooFewSamples {
                what: "data file".into(),
                needed: 2,
                found: 0,
            })
        }
    };
    let has_header = is_header(&first);
    let width = first.len();
    let names: Vec<String> = if has_header {
        it.next();
        first.iter().map(|s| s.trim().to_string()).collect()
    } else {
        (1..=width).map(|i| format!("col{i}")).collect()
    };
    let mut columns = vec![Vec::new(); width];
    for (k, r) in it {
        let line = k + 1;
        if r.iter().all(|f| f.trim().is_empty()) {
            continue;
        }
        if r.len() != width {
            return Err(SysidError::RaggedRow {
                row: line,
                expected: width,
                found: r.len(),
            });
        }
        for (j, f) in r.iter().enumerate() {
            columns[j].push(parse_cell(f, line, &names[j])?);
        }
    }
    Ok(DataTable {
        names,
        has_header,
        columns,
    })
}

/// Reads a CSV (comma, semicolon, tab or whitespace separated; separator guessed from the first line).
pub fn read_csv_table(path: &Path) -> Result<DataTable> {
    let text = std::fs::read_to_string(path).map_err(|e| SysidError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    parse_csv_table(&text)
}

/// Parses CSV text into a [`DataTable`].
pub fn parse_csv_table(text: &str) -> Result<DataTable> {
    let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let sep = [b',', b';', b'\t'].into_iter().find(|c| first.as_bytes().contains(c));
    let rows: Vec<Vec<String>> = match sep {
        Some(sep) => {
            let mut rdr = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .delimiter(sep)
                .from_reader(text.as_bytes());
            let mut rows = vec![];
            for (k, rec) in rdr.records().enumerate() {
                let rec = rec.map_err(|e| SysidError::Io {
                    path: format!("line {}", k + 1),
                    reason: e.to_string(),
                })?;
                rows.push(rec.iter().map(|s| s.to_string()).collect());
            }
            rows
        }
        None => text
            .lines()
            .map(|l| l.split_whitespace().map(|s| s.to_string()).collect())
            .collect(),
    };
    table_from_rows(rows)
}

/// The most cells of a worksheet read as data (rows x columns of its used range, empty cells included): 2e7,
/// e.g. 4 million samples of 5 channels. calamine itself refuses ranges above 1e8 cells.
pub const MAX_SHEET_CELLS: usize = 20_000_000;

/// Reads the first worksheet (or `sheet`) of an XLSX/XLS/ODS workbook with calamine.
pub fn read_xlsx_table(path: &Path, sheet: Option<&str>) -> Result<DataTable> {
    let bytes = std::fs::read(path).map_err(|e| SysidError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    parse_xlsx_table(&bytes, sheet).map_err(|e| match e {
        SysidError::Io { reason, .. } => SysidError::Io {
            path: path.display().to_string(),
            reason,
        },
        other => other,
    })
}

/// Parses the bytes of an XLSX/XLS/ODS workbook (the format is recognized from its content) into a
/// [`DataTable`]: the first worksheet, or `sheet`.
pub fn parse_xlsx_table(bytes: &[u8], sheet: Option<&str>) -> Result<DataTable> {
    use calamine::{open_workbook_auto_from_rs, Data, Reader};
    let io = |reason: String| SysidError::Io {
        path: "workbook".into(),
        reason,
    };
    let mut wb = open_workbook_auto_from_rs(std::io::Cursor::new(bytes)).map_err(|e| io(e.to_string()))?;
    let name = match sheet {
        Some(s) => s.to_string(),
        None => wb
            .sheet_names()
            .first()
            .cloned()
            .ok_or_else(|| io("workbook has no sheet".into()))?,
    };
    let range = wb.worksheet_range(&name).map_err(|e| io(e.to_string()))?;
    let (r, c) = range.get_size();
    if r.saturating_mul(c) > MAX_SHEET_CELLS {
        return Err(io(format!(
            "worksheet {name} spans {r} rows x {c} columns: at most {MAX_SHEET_CELLS} cells"
        )));
    }
    let rows: Vec<Vec<String>> = range
        .rows()
        .map(|r| {
            r.iter()
                .map(|c| match c {
                    Data::Empty => String::new(),
                    Data::Float(f) => format!("{f:e}"),
                    Data::Int(i) => i.to_string(),
                    Data::Bool(b) => b.to_string(),
                    other => other.to_string(),
                })
                .collect()
        })
        .collect();
    table_from_rows(rows)
}

/// Reads a data file (CSV by default, XLSX/XLS/ODS by extension) and builds [`IdData`] with `layout`.
pub fn read(path: &Path, layout: &Layout) -> Result<IdData> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let t = match ext.as_str() {
        "xlsx" | "xls" | "xlsm" | "ods" => read_xlsx_table(path, None)?,
        _ => read_csv_table(path)?,
    };
    layout.apply(&t)
}
