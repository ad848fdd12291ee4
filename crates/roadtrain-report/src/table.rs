//! A table of named, typed columns (units in the names), written as CSV or — with the
//! `parquet` cargo feature — as Parquet.

use std::path::Path;

use anyhow::Result;

use crate::output;

/// One column's values.
pub enum Values {
    /// Integers (case numbers, counts).
    Int(Vec<i64>),
    /// Numbers; `None` (an empty CSV cell, a Parquet null) where there is none.
    Float(Vec<Option<f64>>),
    /// Text.
    Text(Vec<String>),
}

/// Named columns of equal length.
pub struct Table {
    /// (name with unit, values).
    pub columns: Vec<(String, Values)>,
}

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Table {
    fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, v)| match v {
            Values::Int(x) => x.len(),
            Values::Float(x) => x.len(),
            Values::Text(x) => x.len(),
        })
    }

    /// The CSV text: a header of column names, then one line per row; numbers in the shortest
    /// form that reads back bit-identical.
    pub fn csv(&self) -> String {
        let mut out = self
            .columns
            .iter()
            .map(|(n, _)| csv_text(n))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
        for r in 0..self.rows() {
            let cells: Vec<String> = self
                .columns
                .iter()
                .map(|(_, v)| match v {
                    Values::Int(x) => x[r].to_string(),
                    Values::Float(x) => x[r].map_or(String::new(), |v| v.to_string()),
                    Values::Text(x) => csv_text(&x[r]),
                })
                .collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// Writes `path` as CSV (atomically).
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        output::write_text(path, &self.csv())
    }

    /// Writes `path` as Parquet (one row group; INT64, optional DOUBLE, UTF-8 columns),
    /// atomically.
    #[cfg(feature = "parquet")]
    pub fn write_parquet(&self, path: &Path) -> Result<()> {
        use parquet::basic::{LogicalType, Repetition, Type as Physical};
        use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
        use parquet::file::properties::WriterProperties;
        use parquet::file::writer::SerializedFileWriter;
        use parquet::schema::types::Type;
        use std::sync::Arc;

        let fields = self
            .columns
            .iter()
            .map(|(name, v)| {
                let t = match v {
                    Values::Int(_) => Type::primitive_type_builder(name, Physical::INT64)
                        .with_repetition(Repetition::REQUIRED),
                    Values::Float(_) => Type::primitive_type_builder(name, Physical::DOUBLE)
                        .with_repetition(Repetition::OPTIONAL),
                    Values::Text(_) => Type::primitive_type_builder(name, Physical::BYTE_ARRAY)
                        .with_repetition(Repetition::REQUIRED)
                        .with_logical_type(Some(LogicalType::String)),
                };
                Ok(Arc::new(t.build()?))
            })
            .collect::<Result<Vec<_>>>()?;
        let schema = Arc::new(
            Type::group_type_builder("roadtrain")
                .with_fields(fields)
                .build()?,
        );
        output::write_with(path, |file| {
            let props = Arc::new(WriterProperties::builder().build());
            let mut writer = SerializedFileWriter::new(file, schema, props)?;
            let mut group = writer.next_row_group()?;
            let mut k = 0;
            while let Some(mut col) = group.next_column()? {
                match &self.columns[k].1 {
                    Values::Int(x) => {
                        col.typed::<Int64Type>().write_batch(x, None, None)?;
                    }
                    Values::Float(x) => {
                        let present: Vec<f64> = x.iter().flatten().copied().collect();
                        let levels: Vec<i16> = x.iter().map(|v| i16::from(v.is_some())).collect();
                        col.typed::<DoubleType>()
                            .write_batch(&present, Some(&levels), None)?;
                    }
                    Values::Text(x) => {
                        let bytes: Vec<ByteArray> =
                            x.iter().map(|s| ByteArray::from(s.as_str())).collect();
                        col.typed::<ByteArrayType>()
                            .write_batch(&bytes, None, None)?;
                    }
                }
                col.close()?;
                k += 1;
            }
            group.close()?;
            writer.close()?;
            Ok(())
        })
    }
}
