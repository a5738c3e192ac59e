//! Encounters from a table (`encounters = "table.csv"` or `.parquet`). The
//! oracle is the drawn campaign itself: a table holding the example's own
//! draws, written out, flies the same rows bit for bit (only `table_id`
//! is added); a parquet table gives the CSV's rows; and bad tables are
//! refused with the table, the column and the row named.

use crate::common::scenario_path;
use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, UInt64Array};
use quatvo_campaign::{Campaign, fly_range};
use std::path::Path;
use std::sync::Arc;

const N: u64 = 8;

fn example() -> Campaign {
    Campaign::from_path(&scenario_path("campaigns/example.toml")).unwrap()
}

/// The example campaign's file with `encounters` naming `table`, its
/// `[geometry]` left out, in `dir` beside copies of its bases.
fn table_campaign(dir: &Path, table: &str) -> std::path::PathBuf {
    let src = scenario_path("campaigns");
    for f in std::fs::read_dir(&src).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    let text = std::fs::read_to_string(src.join("example.toml")).unwrap();
    let head = text.split("[geometry]").next().unwrap();
    let out = head.replace("encounters = 200", &format!("encounters = \"{table}\""));
    let path = dir.join("from-table.toml");
    std::fs::write(&path, out).unwrap();
    path
}

/// Degrees whose radians are `rad`'s bits exactly (a search of the
/// neighbouring floats of `rad`'s degrees), so the table holds the draw.
fn exact_deg(rad: f64) -> f64 {
    let d = rad.to_degrees();
    (-8i64..=8)
        .map(|k| f64::from_bits(d.to_bits().wrapping_add_signed(k)))
        .find(|x| x.to_radians().to_bits() == rad.to_bits())
        .expect("some float's radians are the draw's")
}

/// The draws the example's first `N` encounters flew (after any redraw).
fn flown_draws(c: &Campaign) -> Vec<quatvo_campaign::Draw> {
    let rows = fly_range(c, 0..N, &|| {}).unwrap();
    rows.iter()
        .filter(|r| r.arm == "none")
        .map(|r| r.draw)
        .collect()
}

/// Draws as CSV rows (ids 1000 + i).
fn draws_csv(draws: &[quatvo_campaign::Draw]) -> String {
    let mut s = String::from(
        "id,time_to_cpa_s,horizontal_miss_m,side,vertical_miss_m,approach_angle_deg,\
         intruder_speed_m_s,intruder_climb_m_s\n",
    );
    for (i, d) in (0..).zip(draws) {
        s.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            1000 + i,
            d.time_to_cpa_s,
            d.horizontal_miss_m,
            d.side,
            d.vertical_miss_m,
            exact_deg(d.approach_angle_rad),
            d.intruder_speed_m_s,
            d.intruder_climb_m_s
        ));
    }
    s
}

/// A table of the draws the example flew flies the drawn campaign's rows
/// bit for bit, with `table_id` the table's id (and no redraws: a table's
/// rows are flown as given; the example's redrawn encounters are among
/// them, which the test checks).
#[test]
fn a_table_of_the_drawn_encounters_flies_the_drawn_rows() {
    let drawn = example();
    let dir = tempfile::tempdir().unwrap();
    let draws = flown_draws(&drawn);
    std::fs::write(dir.path().join("t.csv"), draws_csv(&draws)).unwrap();
    let c = Campaign::from_path(&table_campaign(dir.path(), "t.csv")).unwrap();
    assert_eq!(c.count, N);
    let a = fly_range(&drawn, 0..N, &|| {}).unwrap();
    let b = fly_range(&c, 0..N, &|| {}).unwrap();
    assert_eq!(a.len(), b.len());
    assert!(
        draws.iter().any(|d| d.redraws > 0),
        "a redrawn encounter is in the set"
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(y.draw.table_id, Some(1000 + x.draw.index));
        let mut y = y.clone();
        y.draw.table_id = None;
        if x.draw.redraws > 0 {
            // A table's row is seeded as a first draw is; a redrawn
            // encounter's noise seed is its later draw's. (The base has no
            // wind or sensing, so the seed shapes nothing here.)
            assert_ne!(x.draw.noise_seed, y.draw.noise_seed);
            y.draw.noise_seed = x.draw.noise_seed;
            y.draw.redraws = x.draw.redraws;
        }
        assert_eq!(x, &y);
    }
}

/// The same table as parquet (float64 columns, a uint64 id) gives the same
/// rows as the CSV.
#[test]
fn a_parquet_table_gives_the_csv_tables_rows() {
    let dir = tempfile::tempdir().unwrap();
    let draws = flown_draws(&example());
    std::fs::write(dir.path().join("t.csv"), draws_csv(&draws)).unwrap();
    let csv = Campaign::from_path(&table_campaign(dir.path(), "t.csv")).unwrap();
    let col = |f: &dyn Fn(&quatvo_campaign::Draw) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from(draws.iter().map(f).collect::<Vec<_>>()))
    };
    let batch = RecordBatch::try_from_iter([
        (
            "id",
            Arc::new(UInt64Array::from(
                (0..N).map(|i| 1000 + i).collect::<Vec<_>>(),
            )) as ArrayRef,
        ),
        ("time_to_cpa_s", col(&|d| d.time_to_cpa_s)),
        ("horizontal_miss_m", col(&|d| d.horizontal_miss_m)),
        ("side", col(&|d| d.side)),
        ("vertical_miss_m", col(&|d| d.vertical_miss_m)),
        (
            "approach_angle_deg",
            col(&|d| exact_deg(d.approach_angle_rad)),
        ),
        ("intruder_speed_m_s", col(&|d| d.intruder_speed_m_s)),
        ("intruder_climb_m_s", col(&|d| d.intruder_climb_m_s)),
    ])
    .unwrap();
    let file = std::fs::File::create(dir.path().join("t.parquet")).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    let pq = Campaign::from_path(&table_campaign(dir.path(), "t.parquet")).unwrap();
    assert_eq!(
        csv.table,
        pq.table.as_ref().map(|t| {
            let mut t = (**t).clone();
            t.sha256 = csv.table.as_ref().unwrap().sha256.clone();
            Arc::new(t)
        })
    );
    assert_eq!(
        fly_range(&csv, 0..2, &|| {}).unwrap(),
        fly_range(&pq, 0..2, &|| {}).unwrap()
    );
}

/// Bad tables: each refused naming the table, the column and the row (or
/// the header's problem), before anything is flown.
#[test]
fn bad_tables_name_the_column_and_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let good = "time_to_cpa_s,horizontal_miss_m,vertical_miss_m,approach_angle_deg,\
                intruder_speed_m_s,intruder_climb_m_s\n30,50,0,180,40,0\n";
    let cases = [
        (
            good.replace("30,50,0", "30,-5,0"),
            "`horizontal_miss_m` in row 1: must lie within [0, 1000000]",
        ),
        (
            good.replace("30,50,0", "30,x,0"),
            "`horizontal_miss_m` in row 1: `x` is not a number",
        ),
        (
            good.replace("30,50,0", "30,,0"),
            "`horizontal_miss_m` in row 1: is empty",
        ),
        (
            good.replace("30,50,0", "30,NaN,0"),
            "`horizontal_miss_m` in row 1: must lie within",
        ),
        (
            good.replace(",intruder_climb_m_s", ",climb"),
            "the table's column `climb` is not one of",
        ),
        (
            good.replace(",intruder_climb_m_s", ""),
            "the table has no column `intruder_climb_m_s`",
        ),
        (
            format!("side,{good}").replace("\n30", "\n2,30"),
            "`side` in row 1: must be 1 or -1, got 2",
        ),
        (
            format!("id,{good}").replace("\n30", "\n-1,30"),
            "`id` in row 1: must be a whole number",
        ),
        (
            good.lines().next().unwrap().to_owned() + "\n",
            "has 0 rows; it must have from 1",
        ),
        (
            format!("{good}30,50,0,180,40\n"),
            "not a readable CSV table",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let name = format!("bad{i}.csv");
        std::fs::write(dir.path().join(&name), text).unwrap();
        let e = Campaign::from_path(&table_campaign(dir.path(), &name))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(needle) && e.contains(&name),
            "case {i}: `{needle}` not in: {e}"
        );
    }
    // Not a table's extension, outside the folder, and with [geometry].
    std::fs::write(dir.path().join("t.txt"), good).unwrap();
    for (table, needle) in [
        ("t.txt", "a table must be a .csv or .parquet file"),
        ("../t.csv", "`encounters`"),
    ] {
        let e = Campaign::from_path(&table_campaign(dir.path(), table))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "`{needle}` not in: {e}");
    }
    std::fs::write(dir.path().join("g.csv"), good).unwrap();
    let path = table_campaign(dir.path(), "g.csv");
    let example = std::fs::read_to_string(scenario_path("campaigns/example.toml")).unwrap();
    let geometry = &example[example.find("[geometry]").unwrap()..];
    let text = std::fs::read_to_string(&path).unwrap() + geometry;
    std::fs::write(&path, text).unwrap();
    let e = Campaign::from_path(&path).unwrap_err().to_string();
    assert!(
        e.contains("`geometry`") && e.contains("give no [geometry]"),
        "{e}"
    );
}

/// A row that starts within d_safe cannot be drawn again: it becomes a
/// failed encounter, one row per arm naming the table row and its id, and
/// the shard goes on. No statistic counts it, summary.json counts it as
/// failed, and runs.parquet keeps its error with null outcome columns (the
/// draw stays), read back as written.
#[test]
fn a_table_row_that_starts_inside_the_alerting_range_is_a_failed_encounter() {
    let dir = tempfile::tempdir().unwrap();
    let text = "id,time_to_cpa_s,horizontal_miss_m,vertical_miss_m,approach_angle_deg,\
                intruder_speed_m_s,intruder_climb_m_s\n7,30,50,0,180,40,0\n8,2,50,0,180,40,0\n\
                9,30,0,0,180,40,0\n";
    std::fs::write(dir.path().join("t.csv"), text).unwrap();
    let c = Campaign::from_path(&table_campaign(dir.path(), "t.csv")).unwrap();
    let rows = fly_range(&c, 0..3, &|| {}).unwrap();
    assert_eq!(rows.len(), 3 * c.arms.len());
    let failed: Vec<_> = rows.iter().filter(|r| r.error.is_some()).collect();
    assert_eq!(failed.len(), c.arms.len(), "one row per arm of encounter 1");
    for r in &failed {
        assert_eq!((r.draw.index, r.draw.table_id), (1, Some(8)));
        let e = r.error.as_deref().unwrap();
        assert!(e.contains("row 2 (id 8) starts within d_safe"), "{e}");
    }
    // The summary counts the two flown encounters, and the failed one.
    let p = quatvo_campaign::Provenance::from_inputs(Vec::new(), 3);
    let s = quatvo_campaign::summarise(&c, &p, &rows);
    assert_eq!((s.encounters, s.failed), (2, 1));
    let flown: Vec<_> = rows.iter().filter(|r| r.error.is_none()).cloned().collect();
    assert_eq!(s.arms, quatvo_campaign::summarise(&c, &p, &flown).arms);
    // runs.parquet: the error and null outcomes, and back.
    let bytes = quatvo_campaign::rows::to_parquet(&rows, c.file.seed, &p.digest).unwrap();
    assert_eq!(
        quatvo_campaign::rows::from_parquet_bytes(bytes.clone()).unwrap(),
        rows
    );
    let batch = quatvo_campaign::rows::batch(&rows, c.file.seed).unwrap();
    let k = rows.iter().position(|r| r.error.is_some()).unwrap();
    for (name, _) in quatvo_campaign::rows::COLUMNS {
        let col = batch.column_by_name(name).unwrap();
        let drawn = name.starts_with("drawn_")
            || [
                "id",
                "seed",
                "arm",
                "noise_seed",
                "redraws",
                "table_id",
                "error",
            ]
            .contains(&name);
        assert_eq!(col.is_null(k), !drawn, "`{name}` of the failed row");
    }
}

/// The table is one of the campaign's inputs: editing it changes the
/// digest, and the difference names it.
#[test]
fn the_digest_covers_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let draws = flown_draws(&example());
    let csv = dir.path().join("t.csv");
    std::fs::write(&csv, draws_csv(&draws)).unwrap();
    let path = table_campaign(dir.path(), "t.csv");
    let (a, _, _) = quatvo_campaign::shard::load(&path, None).unwrap();
    std::fs::write(&csv, draws_csv(&draws).replacen("1000,", "999,", 1)).unwrap();
    let (b, _, _) = quatvo_campaign::shard::load(&path, None).unwrap();
    let (pa, pb) = (a.provenance.unwrap(), b.provenance.unwrap());
    assert_ne!(pa.digest, pb.digest);
    let why = pa.difference(&pb).unwrap();
    assert!(why.contains("encounters file `t.csv` differs"), "{why}");
    let e = quatvo_campaign::shard::load(&path, Some(N + 1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("the table of encounters has 8 rows"), "{e}");
}
