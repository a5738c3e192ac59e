//! `runs.parquet`: one row per encounter and arm, written and read back
//! with the arrow and parquet crates (uncompressed: no codec is built).
//! The column names carry their units.

use crate::campaign::Row;
use crate::draw::Draw;
use crate::encounter::Outcome;
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use std::sync::Arc;

/// The columns, in order: name and type.
pub const COLUMNS: [(&str, DataType); 44] = [
    ("id", DataType::UInt64),
    ("seed", DataType::UInt64),
    ("arm", DataType::Utf8),
    ("drawn_time_to_cpa_s", DataType::Float64),
    ("drawn_horizontal_miss_m", DataType::Float64),
    ("drawn_side", DataType::Float64),
    ("drawn_vertical_miss_m", DataType::Float64),
    ("drawn_approach_angle_rad", DataType::Float64),
    ("drawn_intruder_speed_m_s", DataType::Float64),
    ("drawn_intruder_climb_m_s", DataType::Float64),
    ("drawn_turn_rate_rad_s", DataType::Float64),
    ("drawn_climb_change_m_s", DataType::Float64),
    ("drawn_manoeuvre_before_cpa_s", DataType::Float64),
    ("drawn_intruders", DataType::UInt32),
    ("noise_seed", DataType::UInt64),
    ("min_separation_m", DataType::Float64),
    ("cpa_time_s", DataType::Float64),
    ("min_horizontal_separation_m", DataType::Float64),
    ("min_vertical_separation_m", DataType::Float64),
    ("vertical_separation_at_horizontal_cpa_m", DataType::Float64),
    ("los", DataType::Boolean),
    ("alert", DataType::Boolean),
    ("mode_switches", DataType::UInt32),
    ("saturation_share", DataType::Float64),
    ("arrived", DataType::Boolean),
    ("end_time_s", DataType::Float64),
    ("path_length_m", DataType::Float64),
    ("remaining_m", DataType::Float64),
    ("extra_time_s", DataType::Float64),
    ("extra_path_m", DataType::Float64),
    ("redraws", DataType::UInt32),
    ("avoidable", DataType::Boolean),
    ("avoidable_margin_m", DataType::Float64),
    ("nmac", DataType::Boolean),
    ("lowc", DataType::Boolean),
    ("lowc_time_s", DataType::Float64),
    ("first_alert_before_cpa_s", DataType::Float64),
    ("max_climb_above_start_m", DataType::Float64),
    ("max_descent_below_start_m", DataType::Float64),
    ("max_airspeed_m_s", DataType::Float64),
    ("min_height_m", DataType::Float64),
    ("ground_collision", DataType::Boolean),
    ("table_id", DataType::UInt64),
    ("error", DataType::Utf8),
];

/// The columns that are never null: the encounter's identity and draw.
/// Every other column may be (a value that does not apply, or a failed
/// encounter's outcome).
const NEVER_NULL: [&str; 16] = [
    "id",
    "seed",
    "arm",
    "drawn_time_to_cpa_s",
    "drawn_horizontal_miss_m",
    "drawn_side",
    "drawn_vertical_miss_m",
    "drawn_approach_angle_rad",
    "drawn_intruder_speed_m_s",
    "drawn_intruder_climb_m_s",
    "drawn_turn_rate_rad_s",
    "drawn_climb_change_m_s",
    "drawn_manoeuvre_before_cpa_s",
    "drawn_intruders",
    "noise_seed",
    "redraws",
];

fn schema() -> Arc<Schema> {
    Arc::new(Schema::new(
        COLUMNS
            .iter()
            .map(|(n, t)| Field::new(*n, t.clone(), !NEVER_NULL.contains(n)))
            .collect::<Vec<_>>(),
    ))
}

/// The rows as one record batch. A failed encounter's outcome columns are
/// null, and its `error` says why.
pub fn batch(rows: &[Row], campaign_seed: u64) -> Result<RecordBatch, String> {
    let f = |g: &dyn Fn(&Row) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from(rows.iter().map(g).collect::<Vec<_>>()))
    };
    let u = |g: &dyn Fn(&Row) -> u64| -> ArrayRef {
        Arc::new(UInt64Array::from(rows.iter().map(g).collect::<Vec<_>>()))
    };
    // Outcome columns: null for a failed encounter, and where `g` has none.
    let flown = |r: &Row| r.error.is_none();
    let fo = |g: &dyn Fn(&Row) -> Option<f64>| -> ArrayRef {
        let v: Vec<Option<f64>> = rows.iter().map(|r| g(r).filter(|_| flown(r))).collect();
        Arc::new(Float64Array::from(v))
    };
    let f1 = |g: &dyn Fn(&Row) -> f64| fo(&|r| Some(g(r)));
    let bo = |g: &dyn Fn(&Row) -> Option<bool>| -> ArrayRef {
        let v: Vec<Option<bool>> = rows.iter().map(|r| g(r).filter(|_| flown(r))).collect();
        Arc::new(BooleanArray::from(v))
    };
    let b1 = |g: &dyn Fn(&Row) -> bool| bo(&|r| Some(g(r)));
    let o = |r: &Row| r.outcome;
    let cols: Vec<ArrayRef> = vec![
        u(&|r| r.draw.index),
        u(&|_| campaign_seed),
        Arc::new(StringArray::from(
            rows.iter().map(|r| r.arm.as_str()).collect::<Vec<_>>(),
        )),
        f(&|r| r.draw.time_to_cpa_s),
        f(&|r| r.draw.horizontal_miss_m),
        f(&|r| r.draw.side),
        f(&|r| r.draw.vertical_miss_m),
        f(&|r| r.draw.approach_angle_rad),
        f(&|r| r.draw.intruder_speed_m_s),
        f(&|r| r.draw.intruder_climb_m_s),
        f(&|r| r.draw.manoeuvre.turn_rate_rad_s),
        f(&|r| r.draw.manoeuvre.climb_change_m_s),
        f(&|r| r.draw.manoeuvre.before_cpa_s),
        Arc::new(UInt32Array::from(
            rows.iter().map(|r| r.draw.intruders).collect::<Vec<_>>(),
        )),
        u(&|r| r.draw.noise_seed),
        f1(&|r| o(r).min_separation_m),
        f1(&|r| o(r).cpa_time_s),
        f1(&|r| o(r).min_horizontal_m),
        f1(&|r| o(r).min_vertical_m),
        f1(&|r| o(r).vertical_at_horizontal_cpa_m),
        b1(&|r| o(r).los),
        b1(&|r| o(r).alert),
        Arc::new(UInt32Array::from(
            rows.iter()
                .map(|r| flown(r).then_some(r.outcome.mode_switches))
                .collect::<Vec<_>>(),
        )),
        f1(&|r| o(r).saturation_share),
        b1(&|r| o(r).arrived),
        f1(&|r| o(r).end_time_s),
        f1(&|r| o(r).path_length_m),
        f1(&|r| o(r).remaining_m),
        f1(&|r| r.extra_time_s),
        f1(&|r| r.extra_path_m),
        Arc::new(UInt32Array::from(
            rows.iter().map(|r| r.draw.redraws).collect::<Vec<_>>(),
        )),
        bo(&|r| o(r).avoidable),
        fo(&|r| o(r).avoidable_margin_m),
        b1(&|r| o(r).nmac),
        b1(&|r| o(r).lowc),
        f1(&|r| o(r).lowc_time_s),
        fo(&|r| o(r).first_alert_before_cpa_s),
        f1(&|r| o(r).excursion.max_climb_m),
        f1(&|r| o(r).excursion.max_descent_m),
        f1(&|r| o(r).excursion.max_airspeed_m_s),
        fo(&|r| o(r).excursion.min_height_m),
        bo(&|r| o(r).excursion.ground_collision()),
        Arc::new(UInt64Array::from(
            rows.iter().map(|r| r.draw.table_id).collect::<Vec<_>>(),
        )),
        Arc::new(StringArray::from(
            rows.iter().map(|r| r.error.as_deref()).collect::<Vec<_>>(),
        )),
    ];
    RecordBatch::try_new(schema(), cols).map_err(|e| e.to_string())
}

/// The key of the inputs' digest in the file's key-value metadata.
pub const DIGEST_KEY: &str = "quatvo.digest";

/// The key-value metadata of every Parquet file quatvo writes: the
/// inputs' `digest` under [`DIGEST_KEY`], the quatvo version under
/// `quatvo.version` and the schema version under `quatvo.schema_version`.
#[must_use]
pub fn metadata(digest: &str) -> Vec<parquet::file::metadata::KeyValue> {
    use parquet::file::metadata::KeyValue;
    vec![
        KeyValue::new(DIGEST_KEY.to_owned(), digest.to_owned()),
        KeyValue::new(
            "quatvo.version".into(),
            quatvo_sim::QUATVO_VERSION.to_owned(),
        ),
        KeyValue::new(
            "quatvo.schema_version".into(),
            quatvo_sim::SCHEMA_VERSION.to_string(),
        ),
    ]
}

/// The parquet file's bytes for `rows`, with `digest` (the SHA-256 of the
/// campaign's inputs, [`crate::Provenance`]) in its [`metadata`].
pub fn to_parquet(rows: &[Row], campaign_seed: u64, digest: &str) -> Result<Vec<u8>, String> {
    let batch = batch(rows, campaign_seed)?;
    let mut out = Vec::new();
    let props = parquet::file::properties::WriterProperties::builder()
        .set_key_value_metadata(Some(metadata(digest)))
        .build();
    let mut w = parquet::arrow::ArrowWriter::try_new(&mut out, batch.schema(), Some(props))
        .map_err(|e| e.to_string())?;
    w.write(&batch).map_err(|e| e.to_string())?;
    w.close().map_err(|e| e.to_string())?;
    Ok(out)
}

fn column<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> Result<&'a T, String> {
    b.column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<T>())
        .ok_or_else(|| format!("column `{name}` is missing or of another type"))
}

/// Reads rows back from a parquet file (written by [`to_parquet`]).
pub fn from_parquet(path: &std::path::Path) -> Result<Vec<Row>, String> {
    let bytes = quatvo_io::input::read_bytes(path, quatvo_io::input::MAX_BINARY_BYTES)
        .map_err(|e| e.to_string())?;
    from_parquet_bytes(bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads rows back from a parquet file's bytes (written by [`to_parquet`]).
pub fn from_parquet_bytes(bytes: Vec<u8>) -> Result<Vec<Row>, String> {
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
        bytes::Bytes::from(bytes),
    )
    .and_then(|b| b.build())
    .map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    for batch in reader {
        let b = batch.map_err(|e| e.to_string())?;
        rows.extend(batch_rows(&b)?);
    }
    Ok(rows)
}

fn batch_rows(b: &RecordBatch) -> Result<Vec<Row>, String> {
    let f = |n: &str| column::<Float64Array>(b, n);
    let u = |n: &str| column::<UInt64Array>(b, n);
    let bo = |n: &str| column::<BooleanArray>(b, n);
    let (id, noise, arm) = (u("id")?, u("noise_seed")?, column::<StringArray>(b, "arm")?);
    let d = [
        f("drawn_time_to_cpa_s")?,
        f("drawn_horizontal_miss_m")?,
        f("drawn_side")?,
        f("drawn_vertical_miss_m")?,
        f("drawn_approach_angle_rad")?,
        f("drawn_intruder_speed_m_s")?,
        f("drawn_intruder_climb_m_s")?,
        f("drawn_turn_rate_rad_s")?,
        f("drawn_climb_change_m_s")?,
        f("drawn_manoeuvre_before_cpa_s")?,
    ];
    let intruders = column::<UInt32Array>(b, "drawn_intruders")?;
    let o = [
        f("min_separation_m")?,
        f("cpa_time_s")?,
        f("min_horizontal_separation_m")?,
        f("min_vertical_separation_m")?,
        f("vertical_separation_at_horizontal_cpa_m")?,
        f("saturation_share")?,
        f("end_time_s")?,
        f("path_length_m")?,
        f("remaining_m")?,
        f("extra_time_s")?,
        f("extra_path_m")?,
        f("max_climb_above_start_m")?,
        f("max_descent_below_start_m")?,
        f("max_airspeed_m_s")?,
    ];
    let (los, alert, arrived) = (bo("los")?, bo("alert")?, bo("arrived")?);
    let switches = column::<UInt32Array>(b, "mode_switches")?;
    let redraws = column::<UInt32Array>(b, "redraws")?;
    let table_id = u("table_id")?;
    let error = column::<StringArray>(b, "error")?;
    let avoidable = bo("avoidable")?;
    let margin = f("avoidable_margin_m")?;
    let (nmac, lowc) = (bo("nmac")?, bo("lowc")?);
    let (lowc_time, first_alert) = (f("lowc_time_s")?, f("first_alert_before_cpa_s")?);
    let height = f("min_height_m")?;
    let opt_f = |a: &Float64Array, i: usize| a.is_valid(i).then(|| a.value(i));
    Ok((0..b.num_rows())
        .map(|i| Row {
            draw: Draw {
                index: id.value(i),
                time_to_cpa_s: d[0].value(i),
                horizontal_miss_m: d[1].value(i),
                side: d[2].value(i),
                vertical_miss_m: d[3].value(i),
                approach_angle_rad: d[4].value(i),
                intruder_speed_m_s: d[5].value(i),
                intruder_climb_m_s: d[6].value(i),
                noise_seed: noise.value(i),
                redraws: redraws.value(i),
                table_id: table_id.is_valid(i).then(|| table_id.value(i)),
                manoeuvre: crate::draw::Manoeuvre {
                    turn_rate_rad_s: d[7].value(i),
                    climb_change_m_s: d[8].value(i),
                    before_cpa_s: d[9].value(i),
                },
                intruders: intruders.value(i),
                // Only the first intruder's draw is a column; the others
                // are the campaign's to draw again from (seed, id).
                others: Default::default(),
            },
            arm: arm.value(i).to_owned(),
            outcome: Outcome {
                min_separation_m: o[0].value(i),
                cpa_time_s: o[1].value(i),
                min_horizontal_m: o[2].value(i),
                min_vertical_m: o[3].value(i),
                vertical_at_horizontal_cpa_m: o[4].value(i),
                los: los.value(i),
                alert: alert.value(i),
                mode_switches: switches.value(i),
                saturation_share: o[5].value(i),
                arrived: arrived.value(i),
                end_time_s: o[6].value(i),
                path_length_m: o[7].value(i),
                remaining_m: o[8].value(i),
                avoidable: avoidable.is_valid(i).then(|| avoidable.value(i)),
                avoidable_margin_m: opt_f(margin, i),
                nmac: nmac.value(i),
                lowc: lowc.value(i),
                lowc_time_s: lowc_time.value(i),
                first_alert_before_cpa_s: opt_f(first_alert, i),
                excursion: crate::encounter::Excursion {
                    max_climb_m: o[11].value(i),
                    max_descent_m: o[12].value(i),
                    max_airspeed_m_s: o[13].value(i),
                    min_height_m: opt_f(height, i),
                },
            },
            extra_time_s: o[9].value(i),
            extra_path_m: o[10].value(i),
            error: error.is_valid(i).then(|| error.value(i).to_owned()),
        })
        .map(|mut r| {
            if r.error.is_some() {
                (r.outcome, r.extra_time_s, r.extra_path_m) = (Outcome::NOT_FLOWN, 0.0, 0.0);
            }
            r
        })
        .collect())
}
