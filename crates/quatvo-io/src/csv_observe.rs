//! The CSV streams of a run: [`CsvRecords`] (rows of
//! [`Record`]s under [`csv_header_with_uavs`]'s header), and the observers
//! that stream one UAV's `trajectory.csv` ([`CsvTrajectory`]) and
//! `guidance.csv` ([`CsvGuidance`]) as the run goes. Empty fields where a
//! value does not apply, never NaN.

use quatvo_guidance::GuidanceCommand;
use quatvo_sim::observe::sample;
pub use quatvo_sim::observe::{GUIDANCE_CSV_HEADER, GuidanceRow};
use quatvo_sim::record::Record;
pub use quatvo_sim::record::{csv_header, csv_header_with_uavs};
use quatvo_sim::{Observer, SimConfig, SimError, StepView};
use std::io::Write;

/// A CSV writer of records: the header with units, then one row per
/// record, streamed.
pub struct CsvRecords<W: std::io::Write> {
    out: csv::Writer<W>,
}

impl<W: std::io::Write> CsvRecords<W> {
    /// Writes the header for `n_obstacles` obstacles.
    pub fn new(out: W, n_obstacles: usize) -> std::io::Result<Self> {
        Self::with_uavs(out, n_obstacles, &[])
    }

    /// Writes the header for `n_obstacles` obstacles and the other UAVs
    /// named `other_uavs`.
    pub fn with_uavs(out: W, n_obstacles: usize, other_uavs: &[&str]) -> std::io::Result<Self> {
        let mut out = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        out.write_record(csv_header_with_uavs(n_obstacles, other_uavs).split(','))?;
        Ok(Self { out })
    }

    /// Appends one row.
    pub fn write(&mut self, r: &Record) -> std::io::Result<()> {
        self.out.serialize(r).map_err(std::io::Error::other)
    }

    /// Flushes and returns the inner writer.
    pub fn finish(self) -> std::io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

/// The whole recording as CSV text.
#[must_use]
pub fn to_csv(records: &[Record], n_obstacles: usize) -> String {
    let mut w = CsvRecords::new(Vec::new(), n_obstacles).expect("writing to memory");
    for r in records {
        w.write(r).expect("writing to memory");
    }
    String::from_utf8(w.finish().expect("writing to memory")).expect("CSV is UTF-8")
}

/// Streams one UAV's samples to `trajectory.csv` form as the run goes.
pub struct CsvTrajectory<W: Write> {
    uav: usize,
    out: CsvRecords<W>,
}

impl<W: Write> CsvTrajectory<W> {
    /// Writes the header to `out` (a distance column per obstacle and per
    /// other UAV).
    pub fn new(config: &SimConfig, uav: usize, out: W) -> Result<Self, SimError> {
        let others: Vec<&str> = config
            .uavs()
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != uav)
            .map(|(_, u)| u.spec().name.as_str())
            .collect();
        let n = config.obstacles().len();
        Ok(Self {
            uav,
            out: CsvRecords::with_uavs(out, n, &others).map_err(io("trajectory.csv"))?,
        })
    }

    /// Flushes and returns the writer.
    pub fn finish(self) -> Result<W, SimError> {
        self.out.finish().map_err(io("trajectory.csv"))
    }
}

fn io(path: &'static str) -> impl Fn(std::io::Error) -> SimError {
    move |source| SimError::Io {
        path: path.into(),
        source,
    }
}

impl<W: Write> Observer for CsvTrajectory<W> {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav || !v.record_due {
            return Ok(());
        }
        self.out.write(&sample(v)).map_err(io("trajectory.csv"))
    }
}

/// Streams one UAV's guidance decisions to `guidance.csv` form: the mode,
/// its reason, λ, the plane chosen, the Fig. 5 case, the selection source
/// and v_avo, one row per guidance step.
pub struct CsvGuidance<W: Write> {
    uav: usize,
    out: csv::Writer<W>,
    error: Option<csv::Error>,
}

impl<W: Write> CsvGuidance<W> {
    /// Writes the header to `out`.
    pub fn new(uav: usize, out: W) -> Result<Self, SimError> {
        let mut out = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        out.write_record(GUIDANCE_CSV_HEADER.split(','))
            .map_err(|e| io("guidance.csv")(e.into()))?;
        Ok(Self {
            uav,
            out,
            error: None,
        })
    }

    /// Flushes and returns the writer (or the first write error).
    pub fn finish(self) -> Result<W, SimError> {
        if let Some(e) = self.error {
            return Err(io("guidance.csv")(e.into()));
        }
        self.out
            .into_inner()
            .map_err(|e| io("guidance.csv")(e.into_error()))
    }
}

impl<W: Write> Observer for CsvGuidance<W> {
    fn on_guidance(&mut self, uav: usize, g: &GuidanceCommand) {
        if uav == self.uav
            && self.error.is_none()
            && let Err(e) = self.out.serialize(GuidanceRow::new(g))
        {
            self.error = Some(e);
        }
    }

    fn on_step(&mut self, _: &StepView<'_>) -> Result<(), SimError> {
        // The first error stops the run.
        match self.error.take() {
            Some(e) => Err(io("guidance.csv")(e.into())),
            None => Ok(()),
        }
    }
}
