//! The HTML report: sections of figures, tables and notes, written as one self-contained `index.html` that links
//! the SVG figures (PNG copies beside them) and the CSV copies of every table.
//!
//! A section is computed by a function of the run's configuration; it either succeeds ([`Section`]), is not yet
//! available because the crate it needs has not landed ([`Outcome::Pending`]), or fails with an error
//! ([`Outcome::Failed`]). Pending and failed sections are shown in the page as such: the report never fakes
//! numbers.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// A table cell: text, or a number (shown with 4 significant digits, written to CSV in full precision).
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Text, as is.
    Text(String),
    /// A number; non-finite values are shown as `NaN`/`inf` (and written so to CSV).
    Num(f64),
    /// An empty cell.
    Empty,
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Cell::Text(s.to_string())
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Self {
        Cell::Text(s)
    }
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Self {
        v.map(Cell::Num).unwrap_or(Cell::Empty)
    }
}

impl Cell {
    fn html(&self) -> String {
        match self {
            Cell::Text(s) => escape(s),
            Cell::Num(v) => fmt_num(*v),
            Cell::Empty => String::new(),
        }
    }
    fn csv(&self) -> String {
        match self {
            Cell::Text(s) => s.clone(),
            Cell::Num(v) => {
                if v.is_finite() && v.fract() == 0.0 && v.abs() < 9.007_199_254_740_992e15 {
                    // a count or an integer-valued figure as an integer (`20`, not `2e1`)
                    format!("{}", *v as i64)
                } else if v.is_finite() {
                    format!("{v:e}")
                } else if v.is_nan() {
                    "NaN".into()
                } else if *v > 0.0 {
                    "inf".into()
                } else {
                    "-inf".into()
                }
            }
            Cell::Empty => String::new(),
        }
    }
}

/// A number with 4 significant digits, in scientific notation outside 1e-3..1e5.
pub fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// A table, shown in the page and written to `tables/<name>.csv`.
#[derive(Debug, Clone)]
pub struct Table {
    /// File stem of the CSV copy (letters, digits, `_`, `-`).
    pub name: String,
    /// Caption above the table.
    pub caption: String,
    /// Column headers.
    pub header: Vec<String>,
    /// Rows (each as long as the header).
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// A table with a name, caption and header.
    pub fn new(name: &str, caption: &str, header: &[&str]) -> Self {
        Table {
            name: name.into(),
            caption: caption.into(),
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: vec![],
        }
    }

    /// Appends a row.
    pub fn row(&mut self, cells: Vec<Cell>) {
        self.rows.push(cells);
    }

    /// The ranked table of an order sweep ([`cefas_sysid::sweep::sweep`]): rank, model, orders, delay, fits on
    /// the estimation, validation and each cross-validation set (`cross_names`), MSE, FPE, AIC, stability.
    /// `cefas identify sweep` prints it as Markdown; the report's identification tables use the same type.
    pub fn from_sweep(rows: &[cefas_sysid::sweep::SweepRow], cross_names: &[&str]) -> Self {
        let cross: Vec<String> = cross_names.iter().map(|c| format!("fit {c} (%)")).collect();
        let mut header: Vec<&str> = vec![
            "rank",
            "model",
            "poles",
            "zeros",
            "delay",
            "fit est. (%)",
            "fit val. (%)",
        ];
        header.extend(cross.iter().map(String::as_str));
        header.extend(["MSE", "FPE", "AIC", "stable"]);
        let mut t = Table::new("sweep", "Order sweep, ranked by validation fit", &header);
        for (i, r) in rows.iter().enumerate() {
            let mut cells: Vec<Cell> = vec![
                Cell::Num((i + 1) as f64),
                r.name.as_str().into(),
                Cell::Num(r.n_poles as f64),
                Cell::Num(r.n_zeros as f64),
                Cell::Num(r.delay as f64),
                Cell::Num(r.fit_estimation),
                Cell::Num(r.fit_validation),
            ];
            cells.extend(r.fit_cross.iter().map(|f| Cell::Num(*f)));
            cells.extend([
                Cell::Num(r.mse),
                Cell::Num(r.fpe),
                Cell::Num(r.aic),
                if r.stable { "yes" } else { "no" }.into(),
            ]);
            t.row(cells);
        }
        t
    }

    /// The table as Markdown (numbers with 4 significant digits), for terminals and documents.
    pub fn to_markdown(&self) -> String {
        let mut o = String::new();
        let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
        o.push_str(&line(self.header.clone()));
        o.push_str(&line(self.header.iter().map(|_| "---".to_string()).collect()));
        for r in &self.rows {
            o.push_str(&line(
                r.iter()
                    .map(|c| match c {
                        Cell::Text(s) => s.replace('|', "/"),
                        Cell::Num(v) => fmt_num(*v),
                        Cell::Empty => String::new(),
                    })
                    .collect(),
            ));
        }
        o
    }

    /// The table as CSV text (numbers in full precision), with `keys` as the header row when given (machine
    /// names) instead of the display header.
    pub fn to_csv(&self, keys: Option<&[&str]>) -> Result<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        match keys {
            Some(k) => w.write_record(k)?,
            None => w.write_record(&self.header)?,
        }
        for r in &self.rows {
            w.write_record(r.iter().map(Cell::csv))?;
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
        Ok(String::from_utf8(bytes)?)
    }
}

/// A figure written by a section: the SVG (and PNG) path relative to the report folder.
#[derive(Debug, Clone)]
pub struct FigureRef {
    /// The SVG, relative to the report folder.
    pub svg: String,
    /// The PNG copy, relative to the report folder.
    pub png: String,
    /// Caption (what is drawn, and the thesis figure it corresponds to).
    pub caption: String,
}

/// A computed section of the report.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// Paragraphs of explanation (plain text, escaped).
    pub text: Vec<String>,
    /// Figures.
    pub figures: Vec<FigureRef>,
    /// Tables.
    pub tables: Vec<Table>,
    /// Notes: findings, deviations from the thesis, caveats (plain text).
    pub notes: Vec<String>,
}

/// What became of a section.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// Computed.
    Done(Section),
    /// Not available in this build (the crate it needs has not landed); the reason says which.
    Pending(String),
    /// Failed with an error (the run goes on).
    Failed(String),
}

/// A section with its heading.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Anchor id.
    pub id: String,
    /// Heading.
    pub title: String,
    /// The thesis figures/tables it reproduces (e.g. "figs. 3.7, 3.9").
    pub thesis: String,
    /// Outcome.
    pub outcome: Outcome,
    /// Seconds it took.
    pub seconds: f64,
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// Writes a table as CSV to `dir/tables/<name>.csv`; returns the path relative to `dir`.
pub fn write_csv(dir: &Path, t: &Table) -> Result<String> {
    let rel = format!("tables/{}.csv", t.name);
    let path = dir.join(&rel);
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).with_context(|| format!("cannot create {}", p.display()))?;
    }
    std::fs::write(&path, t.to_csv(None)?).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(rel)
}

const STYLE: &str = r#"
body { font-family: "DejaVu Sans", Verdana, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { font-size: 1.8em; margin-bottom: 0.2em; }
h2 { border-bottom: 2px solid #1f77b4; padding-bottom: 0.2em; margin-top: 2.2em; }
.meta { color: #666; font-size: 0.9em; }
nav ol { columns: 2; font-size: 0.95em; }
figure { margin: 1.2em 0; }
figure img { width: 100%; max-width: 900px; border: 1px solid #ddd; }
figcaption { font-size: 0.92em; color: #444; margin-top: 0.3em; }
table { border-collapse: collapse; margin: 0.8em 0 0.3em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f0f4f8; }
td:first-child, th:first-child { text-align: left; }
caption { caption-side: top; text-align: left; font-weight: bold; padding-bottom: 0.3em; }
.csv { font-size: 0.85em; }
.notes { background: #fffbe6; border-left: 4px solid #e0b000; padding: 0.4em 1em; }
.pending { background: #eef3fb; border-left: 4px solid #1f77b4; padding: 0.6em 1em; }
.failed { background: #fdecea; border-left: 4px solid #d62728; padding: 0.6em 1em; }
.failed pre { white-space: pre-wrap; }
.status { font-size: 0.8em; padding: 0.1em 0.5em; border-radius: 0.6em; margin-left: 0.5em; vertical-align: middle; }
.s-done { background: #e3f4e3; } .s-pending { background: #e3ecf8; } .s-failed { background: #f8e0e0; }
"#;

/// Writes `dir/index.html` (and the CSV tables). `meta` lines are shown under the title.
pub fn write_html(dir: &Path, title: &str, intro: &[String], meta: &[String], entries: &[Entry]) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(title),
        escape(title)
    );
    for m in meta {
        let _ = writeln!(h, "<p class=\"meta\">{}</p>", escape(m));
    }
    for p in intro {
        let _ = writeln!(h, "<p>{}</p>", escape(p));
    }
    let (nd, np, nf) = entries.iter().fold((0, 0, 0), |(d, p, f), e| match e.outcome {
        Outcome::Done(_) => (d + 1, p, f),
        Outcome::Pending(_) => (d, p + 1, f),
        Outcome::Failed(_) => (d, p, f + 1),
    });
    let _ = writeln!(
        h,
        "<p class=\"meta\">{} sections: {nd} computed, {np} not yet available in this build, {nf} failed.</p>",
        entries.len()
    );
    h.push_str("<nav><ol>\n");
    for e in entries {
        let (cls, word) = status_word(&e.outcome);
        let _ = writeln!(
            h,
            "<li><a href=\"#{}\">{}</a> <span class=\"status {cls}\">{word}</span></li>",
            escape(&e.id),
            escape(&e.title)
        );
    }
    h.push_str("</ol></nav>\n");
    for e in entries {
        let (cls, word) = status_word(&e.outcome);
        let _ = writeln!(
            h,
            "<section id=\"{}\">\n<h2>{}<span class=\"status {cls}\">{word}</span></h2>",
            escape(&e.id),
            escape(&e.title)
        );
        if !e.thesis.is_empty() {
            let _ = writeln!(
                h,
                "<p class=\"meta\">Thesis: {} · computed in {:.2} s</p>",
                escape(&e.thesis),
                e.seconds
            );
        }
        match &e.outcome {
            Outcome::Done(s) => {
                for p in &s.text {
                    let _ = writeln!(h, "<p>{}</p>", escape(p));
                }
                for f in &s.figures {
                    let _ = writeln!(
                        h,
                        "<figure><a href=\"{svg}\"><img src=\"{svg}\" alt=\"{cap}\"></a>\
                         <figcaption>{cap} <a href=\"{png}\">(PNG)</a></figcaption></figure>",
                        svg = escape(&f.svg),
                        png = escape(&f.png),
                        cap = escape(&f.caption)
                    );
                }
                for t in &s.tables {
                    let rel = write_csv(dir, t)?;
                    h.push_str("<table>\n");
                    let _ = writeln!(h, "<caption>{}</caption>", escape(&t.caption));
                    h.push_str("<tr>");
                    for c in &t.header {
                        let _ = write!(h, "<th>{}</th>", escape(c));
                    }
                    h.push_str("</tr>\n");
                    for r in &t.rows {
                        h.push_str("<tr>");
                        for c in r {
                            let _ = write!(h, "<td>{}</td>", c.html());
                        }
                        h.push_str("</tr>\n");
                    }
                    h.push_str("</table>\n");
                    let _ = writeln!(
                        h,
                        "<p class=\"csv\"><a href=\"{}\">CSV: {}</a></p>",
                        escape(&rel),
                        escape(&rel)
                    );
                }
                if !s.notes.is_empty() {
                    h.push_str("<div class=\"notes\"><ul>\n");
                    for n in &s.notes {
                        let _ = writeln!(h, "<li>{}</li>", escape(n));
                    }
                    h.push_str("</ul></div>\n");
                }
            }
            Outcome::Pending(why) => {
                let _ = writeln!(
                    h,
                    "<div class=\"pending\"><p>Not available in this build: {}</p></div>",
                    escape(why)
                );
            }
            Outcome::Failed(err) => {
                let _ = writeln!(
                    h,
                    "<div class=\"failed\"><p>This section failed; the rest of the report was still produced.</p>\
                     <pre>{}</pre></div>",
                    escape(err)
                );
            }
        }
        h.push_str("</section>\n");
    }
    h.push_str("</body>\n</html>\n");
    let path = dir.join("index.html");
    std::fs::write(&path, h).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

fn status_word(o: &Outcome) -> (&'static str, &'static str) {
    match o {
        Outcome::Done(_) => ("s-done", "computed"),
        Outcome::Pending(_) => ("s-pending", "pending"),
        Outcome::Failed(_) => ("s-failed", "failed"),
    }
}
