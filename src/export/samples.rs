//! `--samples-out`: the Monte Carlo's every sample and catch as one row of a Parquet or
//! CSV table, written as the samples are flown (so any number fits) and put in place
//! whole when the last is written.

use crate::engine::dispersion::CatchSample;
use crate::files::OutputFile;
use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

/// Rows gathered before they are written as one batch.
const BATCH_ROWS: usize = 65_536;

/// The table's columns, in order.
pub const COLUMNS: &[&str] = &[
    "sample",
    "seed",
    "payload",
    "op",
    "station",
    "miss_r_m",
    "miss_s_m",
    "miss_w_m",
    "speed_m_s",
    "caught",
    "correction_dv_m_s",
    "status",
];

/// Which catch each column of a sample's catches is: payload, operation (from 1) and the
/// catching station, in the order of the plan's throws.
pub type CatchNames = Vec<(String, u32, String)>;

enum Sink {
    Csv(OutputFile),
    Parquet(Box<ArrowWriter<OutputFile>>),
}

/// One row, as gathered.
struct Row {
    sample: u64,
    catch: usize,
    miss_m: [f64; 3],
    speed_m_s: f64,
    caught: bool,
    dv_m_s: f64,
    flown: bool,
}

/// Whether `path` names a table relay writes (`.parquet` or `.csv`).
pub fn check_format(path: &Path) -> Result<(), String> {
    match extension(path).as_deref() {
        Some("csv" | "parquet") => Ok(()),
        _ => Err(format!(
            "--samples-out {}: the table is a .parquet or a .csv file",
            path.display()
        )),
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// The table being written.
pub struct SamplesTable {
    sink: Sink,
    seed: u64,
    names: CatchNames,
    rows: Vec<Row>,
}

impl SamplesTable {
    /// A table at `path`: Parquet for `.parquet`, CSV for `.csv`.
    pub fn create(path: &Path, seed: u64, names: CatchNames) -> Result<Self, String> {
        check_format(path)?;
        let ext = extension(path);
        let open = || {
            OutputFile::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))
        };
        let sink = match ext.as_deref() {
            Some("csv") => {
                let mut f = open()?;
                writeln!(f, "{}", COLUMNS.join(","))
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                Sink::Csv(f)
            }
            // `.parquet`, the one other `check_format` admits.
            _ => {
                let w = ArrowWriter::try_new(open()?, schema(), None)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                Sink::Parquet(Box::new(w))
            }
        };
        Ok(Self {
            sink,
            seed,
            names,
            rows: Vec::with_capacity(BATCH_ROWS),
        })
    }

    /// Sample `index`'s catches, or why it could not be flown (its every catch missed).
    pub fn add(
        &mut self,
        index: usize,
        catches: Result<&[Option<CatchSample>], &str>,
    ) -> Result<(), String> {
        for catch in 0..self.names.len() {
            let c = catches.ok().and_then(|c| c.get(catch)?.as_ref());
            self.rows.push(match c {
                Some(c) => Row {
                    sample: index as u64,
                    catch,
                    miss_m: (c.miss_km * 1e3).into(),
                    speed_m_s: c.speed_km_s.norm() * 1e3,
                    caught: c.caught,
                    dv_m_s: c.correction_dv_km_s * 1e3,
                    flown: true,
                },
                None => Row {
                    sample: index as u64,
                    catch,
                    miss_m: [f64::NAN; 3],
                    speed_m_s: f64::NAN,
                    caught: false,
                    dv_m_s: f64::NAN,
                    flown: false,
                },
            });
        }
        if self.rows.len() >= BATCH_ROWS {
            self.write_rows()?;
        }
        Ok(())
    }

    /// Writes the last rows and puts the table in place.
    pub fn finish(mut self) -> Result<(), String> {
        self.write_rows()?;
        let out = match self.sink {
            Sink::Csv(f) => f,
            Sink::Parquet(w) => w.into_inner().map_err(|e| e.to_string())?,
        };
        out.commit().map_err(|e| e.to_string())
    }

    fn write_rows(&mut self) -> Result<(), String> {
        let rows = std::mem::take(&mut self.rows);
        if rows.is_empty() {
            return Ok(());
        }
        let status = |r: &Row| if r.flown { "flown" } else { "failed" };
        match &mut self.sink {
            Sink::Csv(f) => {
                let mut text = String::new();
                for r in &rows {
                    let (p, op, st) = &self.names[r.catch];
                    use std::fmt::Write as _;
                    let _ = writeln!(
                        text,
                        "{},{},{},{op},{},{},{},{},{},{},{},{}",
                        r.sample,
                        self.seed,
                        p,
                        st,
                        r.miss_m[0],
                        r.miss_m[1],
                        r.miss_m[2],
                        r.speed_m_s,
                        r.caught,
                        r.dv_m_s,
                        status(r)
                    );
                }
                f.write_all(text.as_bytes()).map_err(|e| e.to_string())
            }
            Sink::Parquet(w) => {
                let name = |k: usize| -> Vec<&str> {
                    rows.iter()
                        .map(|r| match k {
                            0 => self.names[r.catch].0.as_str(),
                            _ => self.names[r.catch].2.as_str(),
                        })
                        .collect()
                };
                let f64s = |g: &dyn Fn(&Row) -> f64| -> ArrayRef {
                    Arc::new(Float64Array::from_iter_values(rows.iter().map(g)))
                };
                let columns: Vec<ArrayRef> = vec![
                    Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.sample))),
                    Arc::new(UInt64Array::from_iter_values(
                        rows.iter().map(|_| self.seed),
                    )),
                    Arc::new(StringArray::from(name(0))),
                    Arc::new(UInt32Array::from_iter_values(
                        rows.iter().map(|r| self.names[r.catch].1),
                    )),
                    Arc::new(StringArray::from(name(2))),
                    f64s(&|r| r.miss_m[0]),
                    f64s(&|r| r.miss_m[1]),
                    f64s(&|r| r.miss_m[2]),
                    f64s(&|r| r.speed_m_s),
                    Arc::new(BooleanArray::from(
                        rows.iter().map(|r| r.caught).collect::<Vec<_>>(),
                    )),
                    f64s(&|r| r.dv_m_s),
                    Arc::new(StringArray::from(
                        rows.iter().map(status).collect::<Vec<_>>(),
                    )),
                ];
                let batch = RecordBatch::try_new(schema(), columns).map_err(|e| e.to_string())?;
                w.write(&batch).map_err(|e| e.to_string())
            }
        }
    }
}

/// The Parquet table's schema.
fn schema() -> SchemaRef {
    let f = |name: &str, t: DataType| Field::new(name, t, false);
    Arc::new(Schema::new(vec![
        f("sample", DataType::UInt64),
        f("seed", DataType::UInt64),
        f("payload", DataType::Utf8),
        f("op", DataType::UInt32),
        f("station", DataType::Utf8),
        f("miss_r_m", DataType::Float64),
        f("miss_s_m", DataType::Float64),
        f("miss_w_m", DataType::Float64),
        f("speed_m_s", DataType::Float64),
        f("caught", DataType::Boolean),
        f("correction_dv_m_s", DataType::Float64),
        f("status", DataType::Utf8),
    ]))
}
