//! A minimal XLSX writer: one worksheet of a text header row and numeric rows, nothing else (no styles, no
//! shared strings, no formulas).
//!
//! The workspace reads spreadsheets with `calamine`, which cannot write, and has no writer; this one is
//! about 150 lines of pure Rust instead of a new dependency (`docs/model.md`, "Experiments 1-4"). The workbook is the
//! smallest SpreadsheetML package (ECMA-376 part 1): `[Content_Types].xml`, `_rels/.rels`,
//! `xl/workbook.xml`, `xl/_rels/workbook.xml.rels` and `xl/worksheets/sheet1.xml`, header cells as inline
//! strings, numbers in their shortest round-trip decimal form, non-finite numbers as empty cells, in a ZIP
//! archive of stored (uncompressed) entries with CRC-32 checksums (PKWARE APPNOTE 4.3). ZIP without ZIP64
//! limits the file to 4 GiB; XLSX itself limits a sheet to 1,048,576 rows and 16,384 columns. Both are
//! checked.

use std::io::Write;

use anyhow::{bail, Result};

/// Most rows of one worksheet (the XLSX format's limit, header row included).
pub const MAX_ROWS: usize = 1_048_576;
/// Most columns of one worksheet (the XLSX format's limit).
pub const MAX_COLUMNS: usize = 16_384;

fn crc32_table() -> [u32; 256] {
    let mut t = [0u32; 256];
    for (i, e) in t.iter_mut().enumerate() {
        let mut c = i as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
        *e = c;
    }
    t
}

/// CRC-32 (IEEE 802.3, reflected, as ZIP uses it).
pub fn crc32(data: &[u8]) -> u32 {
    let t = crc32_table();
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c = t[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

/// A ZIP archive of stored entries, as bytes.
pub fn zip_stored(entries: &[(&str, Vec<u8>)]) -> Result<Vec<u8>> {
    let mut out: Vec<u8> = Vec::new();
    let mut central: Vec<u8> = Vec::new();
    // 1980-01-01 00:00 in MS-DOS form: a fixed time keeps the file reproducible.
    let (time, date) = (0u16, (1u16 << 5) | 1);
    for (name, data) in entries {
        let offset = u32::try_from(out.len()).map_err(|_| anyhow::anyhow!("xlsx: archive above 4 GiB"))?;
        let size = u32::try_from(data.len()).map_err(|_| anyhow::anyhow!("xlsx: {name} above 4 GiB"))?;
        let crc = crc32(data);
        let name_b = name.as_bytes();
        let common = |v: &mut Vec<u8>| {
            v.extend_from_slice(&20u16.to_le_bytes()); // version needed: 2.0
            v.extend_from_slice(&0u16.to_le_bytes()); // flags
            v.extend_from_slice(&0u16.to_le_bytes()); // method: stored
            v.extend_from_slice(&time.to_le_bytes());
            v.extend_from_slice(&date.to_le_bytes());
            v.extend_from_slice(&crc.to_le_bytes());
            v.extend_from_slice(&size.to_le_bytes()); // compressed size
            v.extend_from_slice(&size.to_le_bytes()); // uncompressed size
            v.extend_from_slice(&(name_b.len() as u16).to_le_bytes());
            v.extend_from_slice(&0u16.to_le_bytes()); // extra field length
        };
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        common(&mut out);
        out.extend_from_slice(name_b);
        out.extend_from_slice(data);
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // version made by
        common(&mut central);
        central.extend_from_slice(&0u16.to_le_bytes()); // comment length
        central.extend_from_slice(&0u16.to_le_bytes()); // disk number
        central.extend_from_slice(&0u16.to_le_bytes()); // internal attributes
        central.extend_from_slice(&0u32.to_le_bytes()); // external attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name_b);
    }
    let cd_offset = u32::try_from(out.len()).map_err(|_| anyhow::anyhow!("xlsx: archive above 4 GiB"))?;
    let cd_size = central.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    Ok(out)
}

/// The column letters of a 0-based column index (`0 -> A`, `26 -> AA`).
pub fn column_letters(mut c: usize) -> String {
    let mut s = Vec::new();
    loop {
        s.push(b'A' + (c % 26) as u8);
        if c < 26 {
            break;
        }
        c = c / 26 - 1;
    }
    s.reverse();
    String::from_utf8(s).unwrap_or_default()
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types"><Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/><Default Extension="xml" ContentType="application/xml"/><Override PartName="/xl/workbook.xml" ContentType="application/vnd.openxmlformats-officedocument.spreadsheetml.sheet.main+xml"/><Override PartName="/xl/worksheets/sheet1.xml" ContentType="application/vnd.openxmlformats-officedocument.spreadsheetml.worksheet+xml"/></Types>"#;
const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/relationships/officeDocument" Target="xl/workbook.xml"/></Relationships>"#;
const WORKBOOK_RELS: &str = r#"<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/relationships/worksheet" Target="worksheets/sheet1.xml"/></Relationships>"#;

/// The XLSX bytes of one sheet named `sheet` with the `header` row and `columns[j][i]` as row `i + 2`,
/// column `j` (all columns equally long).
pub fn xlsx_bytes(sheet: &str, header: &[String], columns: &[&[f64]]) -> Result<Vec<u8>> {
    if header.len() != columns.len() {
        bail!("xlsx: {} header cells for {} columns", header.len(), columns.len());
    }
    if columns.len() > MAX_COLUMNS {
        bail!("xlsx: {} columns, more than the format's {MAX_COLUMNS}", columns.len());
    }
    let n = columns.first().map_or(0, |c| c.len());
    if columns.iter().any(|c| c.len() != n) {
        bail!("xlsx: columns of unequal length");
    }
    if n + 1 > MAX_ROWS {
        bail!("xlsx: {} rows, more than the format's {MAX_ROWS}", n + 1);
    }
    let letters: Vec<String> = (0..columns.len()).map(column_letters).collect();
    let mut s = String::with_capacity(64 + 24 * columns.len() * (n + 1));
    s.push_str(r#"<?xml version="1.0" encoding="UTF-8" standalone="yes"?>"#);
    s.push_str(r#"<worksheet xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main"><sheetData>"#);
    s.push_str(r#"<row r="1">"#);
    for (l, h) in letters.iter().zip(header) {
        s.push_str(&format!(
            r#"<c r="{l}1" t="inlineStr"><is><t>{}</t></is></c>"#,
            xml_escape(h)
        ));
    }
    s.push_str("</row>");
    for i in 0..n {
        let r = i + 2;
        s.push_str(&format!(r#"<row r="{r}">"#));
        for (l, c) in letters.iter().zip(columns) {
            let v = c[i];
            if v.is_finite() {
                s.push_str(&format!(r#"<c r="{l}{r}"><v>{v:?}</v></c>"#));
            }
        }
        s.push_str("</row>");
    }
    s.push_str("</sheetData></worksheet>");
    let workbook = format!(
        r#"<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<workbook xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main" xmlns:r="http://schemas.openxmlformats.org/officeDocument/2006/relationships"><sheets><sheet name="{}" sheetId="1" r:id="rId1"/></sheets></workbook>"#,
        xml_escape(sheet)
    );
    zip_stored(&[
        ("[Content_Types].xml", CONTENT_TYPES.as_bytes().to_vec()),
        ("_rels/.rels", RELS.as_bytes().to_vec()),
        ("xl/workbook.xml", workbook.into_bytes()),
        ("xl/_rels/workbook.xml.rels", WORKBOOK_RELS.as_bytes().to_vec()),
        ("xl/worksheets/sheet1.xml", s.into_bytes()),
    ])
}

/// Writes [`xlsx_bytes`] to `w`.
pub fn write_xlsx(w: &mut impl Write, sheet: &str, header: &[String], columns: &[&[f64]]) -> Result<()> {
    w.write_all(&xlsx_bytes(sheet, header, columns)?)?;
    Ok(())
}
