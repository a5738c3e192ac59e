//! Encounters from a table (`encounters = "table.csv"` or `.parquet`): one
//! row per encounter with the `[geometry]` quantities as columns, so a
//! campaign can fly samples drawn elsewhere (for example from MIT Lincoln
//! Laboratory's encounter models).
//!
//! Columns, by name, in any order (others are refused, so a misspelt one
//! is not silently ignored): the six of [`GEOMETRY_COLUMNS`] (required,
//! the same units and bounds as `[geometry]`), `side` (optional: +1 when
//! the intruder passes on the ownship's right of the relative track, −1 on
//! its left; default +1) and `id` (optional: the row's own non-negative
//! integer id, kept in runs.parquet's `table_id`; default the row number
//! from 0), and the manoeuvre's optional columns `intruder_turn_rate_deg_s`
//! (signed: positive to the right), `intruder_climb_change_m_s` and
//! `manoeuvre_before_cpa_s` ([`MANOEUVRE_BOUNDS`]). A row's noise seed is the one a drawn encounter with its index
//! would have, so wind and sensing are seeded the same way
//! ([`crate::Campaign::encounter`]).

use crate::error::CampaignError;
use std::path::Path;

/// The most rows a table may have (10⁷, about 640 MB in memory): a larger
/// one is refused while it is read, before it fills the memory. A bigger
/// campaign is several tables, one per shard's campaign file.
pub const MAX_TABLE_ROWS: usize = 10_000_000;

/// Appends `r`, refusing the row past [`MAX_TABLE_ROWS`].
fn push(rows: &mut Vec<TableRow>, file: &str, r: TableRow) -> Result<(), CampaignError> {
    if rows.len() >= MAX_TABLE_ROWS {
        return Err(CampaignError::Invalid {
            file: file.to_owned(),
            key: "encounters".into(),
            problem: format!("the table has more than {MAX_TABLE_ROWS} rows"),
        });
    }
    rows.push(r);
    Ok(())
}

/// The required columns, as `[geometry]`'s keys.
pub const GEOMETRY_COLUMNS: [&str; 6] = [
    "time_to_cpa_s",
    "horizontal_miss_m",
    "vertical_miss_m",
    "approach_angle_deg",
    "intruder_speed_m_s",
    "intruder_climb_m_s",
];

/// Each geometry quantity's bounds: `[geometry]`'s spans and a table's
/// cells lie within them.
pub const GEOMETRY_BOUNDS: [(&str, f64, f64); 6] = [
    ("time_to_cpa_s", 1e-3, 1e6),
    ("horizontal_miss_m", 0.0, 1e6),
    ("vertical_miss_m", -1e6, 1e6),
    ("approach_angle_deg", -720.0, 720.0),
    ("intruder_speed_m_s", 0.0, 3000.0),
    ("intruder_climb_m_s", -1000.0, 1000.0),
];

/// The optional manoeuvre quantities' bounds (`[geometry]`'s keys and a
/// table's optional columns): turn rate, °/s; climb change, m/s; start
/// before the CPA, s.
pub const MANOEUVRE_BOUNDS: [(&str, f64, f64); 3] = [
    ("intruder_turn_rate_deg_s", 0.0, 10.0),
    ("intruder_climb_change_m_s", -100.0, 100.0),
    ("manoeuvre_before_cpa_s", 0.0, 1e4),
];

/// The largest heading change of a manoeuvre, degrees.
pub const MAX_TURN_DEG: f64 = 150.0;

/// One row as read: the six quantities (the angle in degrees), the side
/// and the id.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableRow {
    /// The quantities, in [`GEOMETRY_COLUMNS`]' order.
    pub geometry: [f64; 6],
    /// +1 or −1.
    pub side: f64,
    /// The row's id.
    pub id: u64,
    /// Its intruder's manoeuvre, the optional columns of
    /// [`MANOEUVRE_BOUNDS`] in their order (the turn rate signed, °/s;
    /// zeros without them).
    pub manoeuvre: [f64; 3],
}

/// A table of encounters, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct EncounterTable {
    /// The rows, in file order.
    pub rows: Vec<TableRow>,
    /// SHA-256 of the bytes the rows were read from (the campaign's
    /// provenance names it; the file is read once).
    pub sha256: String,
}

/// A cell's problem, as the campaign's error: the table, the column, the
/// row (from 1, as a spreadsheet counts data rows).
fn bad(file: &str, column: &str, row: usize, problem: impl std::fmt::Display) -> CampaignError {
    CampaignError::Invalid {
        file: file.to_owned(),
        key: column.to_owned(),
        problem: format!("in row {}: {problem}", row + 1),
    }
}

/// The columns a table may have.
fn known(name: &str) -> bool {
    GEOMETRY_COLUMNS.contains(&name)
        || MANOEUVRE_BOUNDS.iter().any(|(n, _, _)| *n == name)
        || name == "side"
        || name == "id"
}

/// Checks the header: every required column once, nothing unknown.
fn check_header(file: &str, names: &[String]) -> Result<(), CampaignError> {
    let header = |problem: String| CampaignError::Invalid {
        file: file.to_owned(),
        key: "encounters".into(),
        problem,
    };
    for (i, n) in names.iter().enumerate() {
        if !known(n) {
            return Err(header(format!(
                "the table's column `{n}` is not one of {}, side, id, intruder_turn_rate_deg_s, \
                 intruder_climb_change_m_s, manoeuvre_before_cpa_s",
                GEOMETRY_COLUMNS.join(", ")
            )));
        }
        if names[..i].contains(n) {
            return Err(header(format!("the table's column `{n}` appears twice")));
        }
    }
    for c in GEOMETRY_COLUMNS {
        if !names.iter().any(|n| n == c) {
            return Err(header(format!("the table has no column `{c}`")));
        }
    }
    Ok(())
}

/// One row from its cells by column name, each checked.
fn row(
    file: &str,
    i: usize,
    cell: &dyn Fn(&str) -> Option<Result<f64, String>>,
) -> Result<TableRow, CampaignError> {
    let mut geometry = [0.0; 6];
    for (k, (name, lo, hi)) in GEOMETRY_BOUNDS.iter().enumerate() {
        let v = cell(name)
            .unwrap_or_else(|| Err("is empty".into()))
            .map_err(|p| bad(file, name, i, p))?;
        if !(v >= *lo && v <= *hi) {
            return Err(bad(
                file,
                name,
                i,
                format!("must lie within [{lo}, {hi}], got {v}"),
            ));
        }
        geometry[k] = v;
    }
    let side = match cell("side")
        .transpose()
        .map_err(|p| bad(file, "side", i, p))?
    {
        None => 1.0,
        Some(s) if s == 1.0 || s == -1.0 => s,
        Some(s) => return Err(bad(file, "side", i, format!("must be 1 or -1, got {s}"))),
    };
    let id = match cell("id").transpose().map_err(|p| bad(file, "id", i, p))? {
        None => i as u64,
        Some(x) if x >= 0.0 && x.fract() == 0.0 && x < 9.0e15 => x as u64,
        Some(x) => {
            return Err(bad(
                file,
                "id",
                i,
                format!("must be a whole number from 0 to 9e15, got {x}"),
            ));
        }
    };
    let manoeuvre = manoeuvre(file, i, cell)?;
    Ok(TableRow {
        geometry,
        side,
        id,
        manoeuvre,
    })
}

/// A row's manoeuvre from its optional columns: the turn rate signed
/// (positive: to the right), within ±[`MANOEUVRE_BOUNDS`]' rate; a turn or
/// a climb change needs `manoeuvre_before_cpa_s`; a turn of at most
/// [`MAX_TURN_DEG`].
fn manoeuvre(
    file: &str,
    i: usize,
    cell: &dyn Fn(&str) -> Option<Result<f64, String>>,
) -> Result<[f64; 3], CampaignError> {
    let mut v = [0.0; 3];
    for (k, (name, lo, hi)) in MANOEUVRE_BOUNDS.iter().enumerate() {
        let lo = if k == 0 { -hi } else { *lo };
        let Some(x) = cell(name).transpose().map_err(|p| bad(file, name, i, p))? else {
            continue;
        };
        if !(x >= lo && x <= *hi) {
            return Err(bad(
                file,
                name,
                i,
                format!("must lie within [{lo}, {hi}], got {x}"),
            ));
        }
        v[k] = x;
    }
    let [rate_deg_s, climb_change_m_s, before_cpa_s] = v;
    if before_cpa_s == 0.0 && (rate_deg_s != 0.0 || climb_change_m_s != 0.0) {
        return Err(bad(
            file,
            "manoeuvre_before_cpa_s",
            i,
            "is required with a turn rate or a climb change: when the manoeuvre starts",
        ));
    }
    if (rate_deg_s * before_cpa_s).abs() > MAX_TURN_DEG {
        return Err(bad(
            file,
            "intruder_turn_rate_deg_s",
            i,
            format!("turns more than {}°", MAX_TURN_DEG),
        ));
    }
    Ok(v)
}

/// Reads and validates the table at `path` (`.csv`, or `.parquet` with
/// the `outputs` feature); `origin` names it in messages.
pub fn load(path: &Path, origin: &str) -> Result<EncounterTable, CampaignError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let max = if ext == "csv" {
        quatvo_io::input::MAX_TEXT_BYTES
    } else {
        quatvo_io::input::MAX_BINARY_BYTES
    };
    let file = path.display().to_string();
    let bytes = match ext {
        "csv" | "parquet" => quatvo_io::input::read_bytes(path, max)?,
        _ => Vec::new(),
    };
    let sha256 = crate::provenance::sha256_hex(&bytes);
    let rows = match ext {
        "csv" => csv_rows(&file, &bytes)?,
        "parquet" => parquet_rows(&file, origin, bytes)?,
        _ => {
            return Err(CampaignError::Invalid {
                file: origin.to_owned(),
                key: "encounters".into(),
                problem: format!(
                    "`{}`: a table must be a .csv or .parquet file",
                    path.display()
                ),
            });
        }
    };
    Ok(EncounterTable { rows, sha256 })
}

fn csv_rows(file: &str, bytes: &[u8]) -> Result<Vec<TableRow>, CampaignError> {
    let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text);
    let file = file.to_owned();
    let csv_err = |e: csv::Error| CampaignError::Invalid {
        file: file.clone(),
        key: "encounters".into(),
        problem: format!("not a readable CSV table: {e}"),
    };
    let names: Vec<String> = reader
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_owned)
        .collect();
    check_header(&file, &names)?;
    let mut rows = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let rec = rec.map_err(csv_err)?;
        let cell = |name: &str| -> Option<Result<f64, String>> {
            let at = names.iter().position(|n| n == name)?;
            let s = rec.get(at).filter(|s| !s.is_empty())?;
            Some(
                s.parse::<f64>()
                    .map_err(|_| format!("`{s}` is not a number")),
            )
        };
        push(&mut rows, &file, row(&file, i, &cell)?)?;
    }
    Ok(rows)
}

#[cfg(feature = "outputs")]
fn parquet_rows(file: &str, _origin: &str, bytes: Vec<u8>) -> Result<Vec<TableRow>, CampaignError> {
    use arrow_array::{Array, Float64Array, Int64Array, UInt64Array};
    let file = file.to_owned();
    let unreadable = |e: String| CampaignError::Invalid {
        file: file.clone(),
        key: "encounters".into(),
        problem: format!("not a readable parquet table: {e}"),
    };
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
        bytes::Bytes::from(bytes),
    )
    .and_then(|b| b.build())
    .map_err(|e| unreadable(e.to_string()))?;
    let mut rows = Vec::new();
    for batch in reader {
        let b = batch.map_err(|e| unreadable(e.to_string()))?;
        let schema = b.schema();
        let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
        check_header(&file, &names)?;
        let value = |name: &str, i: usize| -> Option<Result<f64, String>> {
            let col = b.column_by_name(name)?;
            if col.is_null(i) {
                return None;
            }
            let any = col.as_any();
            if let Some(a) = any.downcast_ref::<Float64Array>() {
                Some(Ok(a.value(i)))
            } else if let Some(a) = any.downcast_ref::<Int64Array>() {
                Some(Ok(a.value(i) as f64))
            } else if let Some(a) = any.downcast_ref::<UInt64Array>() {
                Some(Ok(a.value(i) as f64))
            } else {
                Some(Err(format!(
                    "the column is {}, not float64 or int64",
                    col.data_type()
                )))
            }
        };
        let first = rows.len();
        for i in 0..b.num_rows() {
            push(
                &mut rows,
                &file,
                row(&file, first + i, &|name| value(name, i))?,
            )?;
        }
    }
    Ok(rows)
}

#[cfg(not(feature = "outputs"))]
fn parquet_rows(file: &str, origin: &str, _bytes: Vec<u8>) -> Result<Vec<TableRow>, CampaignError> {
    Err(CampaignError::Invalid {
        file: origin.to_owned(),
        key: "encounters".into(),
        problem: format!(
            "`{file}`: this build reads CSV tables only (parquet needs the `outputs` feature)"
        ),
    })
}
