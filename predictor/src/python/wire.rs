//! The framing of protocol messages on the pipes: a message is a list of
//! named Arrow tables, each one Arrow IPC stream.
//!
//! ```text
//! message := u32 LE table count, then per table: u64 LE byte length, IPC stream bytes
//! ```
//!
//! Each table's schema carries its name under the metadata key
//! [`TABLE_KEY`]. The message's header (its `kind` and scalar fields, as
//! strings) is the rest of the first table's schema metadata; a message
//! without tables of its own sends an empty table named `header`.

use arrow::array::RecordBatch;
use arrow::datatypes::Schema;
use arrow::ipc::reader::StreamReader;
use arrow::ipc::writer::StreamWriter;
use std::collections::{BTreeMap, HashMap};
use std::io::{Read, Write};
use std::sync::Arc;

/// Schema metadata key holding a table's name.
pub const TABLE_KEY: &str = "trafficloop.table";

/// Largest table a peer may send (guards against a corrupt length prefix).
pub const MAX_TABLE_BYTES: u64 = 8 << 30;

/// Largest number of tables in one message.
pub const MAX_TABLES: u32 = 64;

/// One message: a header and named tables in order.
#[derive(Debug, Default, Clone)]
pub struct Message {
    /// `kind` and the message's scalar fields.
    pub header: BTreeMap<String, String>,
    /// The tables.
    pub tables: Vec<(String, RecordBatch)>,
}

impl Message {
    /// A message of `kind` with header `fields` and no tables yet.
    pub fn new(kind: &str, fields: &[(&str, String)]) -> Self {
        let mut header = BTreeMap::new();
        header.insert("kind".to_string(), kind.to_string());
        for (k, v) in fields {
            header.insert(k.to_string(), v.clone());
        }
        Self {
            header,
            tables: Vec::new(),
        }
    }

    /// The message kind (`hello`, `ready`, `predict`, `prediction`, `error`).
    pub fn kind(&self) -> &str {
        self.header.get("kind").map_or("", String::as_str)
    }

    /// A header field.
    pub fn field(&self, name: &str) -> Option<&str> {
        self.header.get(name).map(String::as_str)
    }

    /// The table called `name`, if present.
    pub fn table(&self, name: &str) -> Option<&RecordBatch> {
        self.tables.iter().find(|(n, _)| n == name).map(|(_, b)| b)
    }

    /// Adds a table.
    pub fn push(&mut self, name: &str, batch: RecordBatch) {
        self.tables.push((name.to_string(), batch));
    }

    /// Encodes the message into one buffer.
    pub fn encode(&self) -> Result<Vec<u8>, String> {
        let empty;
        let tables: &[(String, RecordBatch)] = if self.tables.is_empty() {
            empty = [(
                "header".to_string(),
                RecordBatch::new_empty(Arc::new(Schema::empty())),
            )];
            &empty
        } else {
            &self.tables
        };
        let mut out = Vec::new();
        out.extend_from_slice(&(tables.len() as u32).to_le_bytes());
        for (i, (name, batch)) in tables.iter().enumerate() {
            let mut meta: HashMap<String, String> = batch.schema().metadata().clone();
            if i == 0 {
                meta.extend(self.header.iter().map(|(k, v)| (k.clone(), v.clone())));
            }
            meta.insert(TABLE_KEY.into(), name.clone());
            let schema = Arc::new(Schema::new_with_metadata(
                batch.schema().fields().clone(),
                meta,
            ));
            let batch = batch
                .clone()
                .with_schema(schema.clone())
                .map_err(|e| format!("table `{name}`: {e}"))?;
            let mut bytes = Vec::new();
            {
                let mut w = StreamWriter::try_new(&mut bytes, &schema)
                    .map_err(|e| format!("table `{name}`: {e}"))?;
                w.write(&batch)
                    .map_err(|e| format!("table `{name}`: {e}"))?;
                w.finish().map_err(|e| format!("table `{name}`: {e}"))?;
            }
            out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
            out.extend_from_slice(&bytes);
        }
        Ok(out)
    }
}

/// Why a message could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// The peer closed the pipe before a message began.
    Closed,
    /// Broken or malformed bytes.
    Bad(String),
}

/// Reads one message; `Closed` when the stream ends cleanly before it.
pub fn read_message(r: &mut impl Read) -> Result<Message, ReadError> {
    let mut count = [0u8; 4];
    match r.read_exact(&mut count) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Err(ReadError::Closed),
        Err(e) => return Err(ReadError::Bad(e.to_string())),
    }
    let count = u32::from_le_bytes(count);
    if count == 0 || count > MAX_TABLES {
        return Err(ReadError::Bad(format!(
            "a message of {count} tables (expected 1 to {MAX_TABLES}); \
             something other than trafficloop.serve wrote to the protocol pipe"
        )));
    }
    let mut msg = Message::default();
    for _ in 0..count {
        let mut len = [0u8; 8];
        r.read_exact(&mut len)
            .map_err(|e| ReadError::Bad(format!("reading a table length: {e}")))?;
        let len = u64::from_le_bytes(len);
        if len > MAX_TABLE_BYTES {
            return Err(ReadError::Bad(format!(
                "a table of {len} bytes (at most {MAX_TABLE_BYTES})"
            )));
        }
        let mut bytes = vec![0u8; len as usize];
        r.read_exact(&mut bytes)
            .map_err(|e| ReadError::Bad(format!("reading a table of {len} bytes: {e}")))?;
        let (name, batch) = decode_table(&bytes).map_err(ReadError::Bad)?;
        if msg.tables.is_empty() {
            msg.header = batch
                .schema()
                .metadata()
                .iter()
                .filter(|(k, _)| k.as_str() != TABLE_KEY)
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect();
        }
        if name != "header" || !msg.tables.is_empty() {
            msg.tables.push((name, batch));
        }
    }
    Ok(msg)
}

fn decode_table(bytes: &[u8]) -> Result<(String, RecordBatch), String> {
    let reader = StreamReader::try_new(std::io::Cursor::new(bytes), None)
        .map_err(|e| format!("not an Arrow IPC stream: {e}"))?;
    let schema = reader.schema();
    let name = schema
        .metadata()
        .get(TABLE_KEY)
        .cloned()
        .ok_or_else(|| format!("a table without the `{TABLE_KEY}` schema metadata"))?;
    let batches = reader
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("table `{name}`: {e}"))?;
    let batch = arrow::compute::concat_batches(&schema, &batches)
        .map_err(|e| format!("table `{name}`: {e}"))?;
    Ok((name, batch))
}

/// Writes one encoded message and flushes.
pub fn write_bytes(w: &mut impl Write, bytes: &[u8]) -> std::io::Result<()> {
    w.write_all(bytes)?;
    w.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow::array::{Float64Array, StringArray};
    use arrow::datatypes::{DataType, Field};

    #[test]
    fn a_message_round_trips_and_garbage_is_an_error() {
        let schema = Arc::new(Schema::new(vec![
            Field::new("kind", DataType::Utf8, false),
            Field::new("x", DataType::Float64, false),
        ]));
        let batch = RecordBatch::try_new(
            schema,
            vec![
                Arc::new(StringArray::from(vec!["a", "b"])),
                Arc::new(Float64Array::from(vec![1.5, -2.0])),
            ],
        )
        .unwrap();
        let mut msg = Message::new("predict", &[("n", "3".into())]);
        msg.push("first", batch.clone());
        msg.push("values", batch);
        let bytes = msg.encode().unwrap();
        let back = read_message(&mut bytes.as_slice()).unwrap();
        assert_eq!((back.kind(), back.field("n")), ("predict", Some("3")));
        assert_eq!(back.tables.len(), 2);
        assert_eq!(back.tables[1].0, "values");
        assert_eq!(back.table("values").unwrap().num_rows(), 2);
        let bare = Message::new("hello", &[]).encode().unwrap();
        let back = read_message(&mut bare.as_slice()).unwrap();
        assert_eq!((back.kind(), back.tables.len()), ("hello", 0));
        assert!(matches!(
            read_message(&mut [].as_slice()),
            Err(ReadError::Closed)
        ));
        let garbage = b"hello world, not arrow";
        assert!(matches!(
            read_message(&mut garbage.as_slice()),
            Err(ReadError::Bad(_))
        ));
        let mut cut = bytes.clone();
        cut.truncate(bytes.len() - 10);
        assert!(matches!(
            read_message(&mut cut.as_slice()),
            Err(ReadError::Bad(_))
        ));
    }
}
