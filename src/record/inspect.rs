//! What an MCAP file holds, read from its summary section and indexes:
//! channels with their schemas, message counts and rates, time span,
//! attachments and metadata. Behind `itersteer inspect`.
//!
//! A file without a summary section (valid, but not one itersteer writes)
//! is scanned record by record instead; a file that is not MCAP or was cut
//! short is an [`InspectError`].

use std::collections::BTreeMap;

use serde::Serialize;
use thiserror::Error;

/// The MCAP magic bytes, at both ends of a complete file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Why a file could not be inspected.
#[derive(Debug, Error, PartialEq)]
pub enum InspectError {
    /// Empty, or it does not start with the MCAP magic.
    #[error("not an MCAP file: it does not begin with the MCAP magic bytes")]
    NotMcap,
    /// It starts like MCAP but does not end with the footer and magic.
    #[error("truncated MCAP file: {bytes} bytes with no footer at the end (the recording did not finish)")]
    Truncated {
        /// File size, bytes.
        bytes: usize,
    },
    /// Its records do not parse.
    #[error("corrupt MCAP file: {0}")]
    Corrupt(String),
}

impl From<mcap::McapError> for InspectError {
    fn from(e: mcap::McapError) -> Self {
        InspectError::Corrupt(e.to_string())
    }
}

/// One channel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name (empty for schemaless channels).
    pub schema: String,
    /// Schema encoding (`protobuf`, ...).
    pub schema_encoding: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Messages on it.
    pub messages: u64,
    /// Mean rate over the file's time span, Hz (none for a zero span).
    pub rate_hz: Option<f64>,
}

/// One attachment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AttachmentInfo {
    /// Name.
    pub name: String,
    /// Media type.
    pub media_type: String,
    /// Size, bytes.
    pub bytes: u64,
}

/// What a file holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Inspection {
    /// File size, bytes.
    pub bytes: usize,
    /// The header's profile.
    pub profile: String,
    /// Whether the file has a summary section with statistics.
    pub summary_section: bool,
    /// Chunks.
    pub chunks: u64,
    /// Whether every chunk that holds messages has message indexes (what
    /// viewers seek with).
    pub message_indexes: bool,
    /// Chunk compression (`zstd`, `lz4`, empty for none).
    pub compression: String,
    /// Messages in all.
    pub messages: u64,
    /// Earliest message time, ns.
    pub start_ns: u64,
    /// Latest message time, ns.
    pub end_ns: u64,
    /// Channels by id order.
    pub channels: Vec<ChannelInfo>,
    /// Attachments.
    pub attachments: Vec<AttachmentInfo>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl Inspection {
    /// Time span, s.
    pub fn duration(&self) -> f64 {
        self.end_ns.saturating_sub(self.start_ns) as f64 * 1e-9
    }

    fn set_rates(&mut self) {
        let span = self.duration();
        for c in &mut self.channels {
            c.rate_hz = (span > 0.0).then(|| c.messages as f64 / span);
        }
    }
}

/// Inspects the bytes of an MCAP file.
pub fn inspect(bytes: &[u8]) -> Result<Inspection, InspectError> {
    guarded(|| inspect_unguarded(bytes))
}

fn inspect_unguarded(bytes: &[u8]) -> Result<Inspection, InspectError> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(InspectError::NotMcap);
    }
    if bytes.len() < 2 * MAGIC.len() || &bytes[bytes.len() - MAGIC.len()..] != MAGIC {
        return Err(InspectError::Truncated { bytes: bytes.len() });
    }
    let profile = match mcap::read::LinearReader::new(bytes)?.next() {
        Some(Ok(mcap::records::Record::Header(h))) => h.profile,
        Some(Err(e)) => return Err(e.into()),
        _ => return Err(InspectError::Corrupt("no header record".into())),
    };
    let mut inspection = match mcap::Summary::read(bytes)? {
        Some(summary) if summary.stats.is_some() => from_summary(bytes, &summary)?,
        _ => by_scanning(bytes)?,
    };
    inspection.profile = profile;
    inspection.set_rates();
    Ok(inspection)
}

fn channel_info(c: &mcap::Channel, messages: u64) -> ChannelInfo {
    ChannelInfo {
        topic: c.topic.clone(),
        schema: c.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
        schema_encoding: c
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.encoding.clone()),
        message_encoding: c.message_encoding.clone(),
        messages,
        rate_hz: None,
    }
}

fn from_summary(bytes: &[u8], summary: &mcap::Summary) -> Result<Inspection, InspectError> {
    let stats = summary.stats.as_ref().expect("checked by the caller");
    let mut ids: Vec<&u16> = summary.channels.keys().collect();
    ids.sort();
    let channels = ids
        .into_iter()
        .map(|id| (id, &summary.channels[id]))
        .map(|(id, c)| {
            channel_info(
                c,
                stats.channel_message_counts.get(id).copied().unwrap_or(0),
            )
        })
        .collect();
    let mut metadata = BTreeMap::new();
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(bytes, index)?;
        metadata.insert(m.name, m.metadata);
    }
    Ok(Inspection {
        bytes: bytes.len(),
        profile: String::new(),
        summary_section: true,
        chunks: summary.chunk_indexes.len() as u64,
        // A chunk that holds only schema and channel records has no
        // messages to index (and message times 0).
        message_indexes: summary
            .chunk_indexes
            .iter()
            .all(|c| !c.message_index_offsets.is_empty() || c.message_end_time == 0),
        compression: summary
            .chunk_indexes
            .first()
            .map_or(String::new(), |c| c.compression.clone()),
        messages: stats.message_count,
        start_ns: stats.message_start_time,
        end_ns: stats.message_end_time,
        channels,
        attachments: summary
            .attachment_indexes
            .iter()
            .map(|a| AttachmentInfo {
                name: a.name.clone(),
                media_type: a.media_type.clone(),
                bytes: a.data_size,
            })
            .collect(),
        metadata,
    })
}

fn by_scanning(bytes: &[u8]) -> Result<Inspection, InspectError> {
    use mcap::records::Record;
    let mut inspection = Inspection {
        bytes: bytes.len(),
        profile: String::new(),
        summary_section: false,
        chunks: 0,
        message_indexes: false,
        compression: String::new(),
        messages: 0,
        start_ns: u64::MAX,
        end_ns: 0,
        channels: Vec::new(),
        attachments: Vec::new(),
        metadata: BTreeMap::new(),
    };
    let mut chunks_with_index = 0;
    let mut last_was_chunk = false;
    for record in mcap::read::LinearReader::new(bytes)? {
        let record = record?;
        match &record {
            Record::Chunk { header, .. } => {
                inspection.chunks += 1;
                inspection.compression = header.compression.clone();
            }
            Record::MessageIndex(_) if last_was_chunk => chunks_with_index += 1,
            Record::Attachment { header, data, .. } => {
                inspection.attachments.push(AttachmentInfo {
                    name: header.name.clone(),
                    media_type: header.media_type.clone(),
                    bytes: data.len() as u64,
                })
            }
            Record::Metadata(m) => {
                inspection
                    .metadata
                    .insert(m.name.clone(), m.metadata.clone());
            }
            _ => {}
        }
        last_was_chunk = matches!(record, Record::Chunk { .. });
    }
    inspection.message_indexes = inspection.chunks > 0 && chunks_with_index == inspection.chunks;
    let mut counts: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
    for message in mcap::MessageStream::new(bytes)? {
        let message = message?;
        inspection.messages += 1;
        inspection.start_ns = inspection.start_ns.min(message.log_time);
        inspection.end_ns = inspection.end_ns.max(message.log_time);
        let c = &message.channel;
        counts
            .entry(c.id)
            .or_insert_with(|| channel_info(c, 0))
            .messages += 1;
    }
    if inspection.messages == 0 {
        inspection.start_ns = 0;
    }
    inspection.channels = counts.into_values().collect();
    Ok(inspection)
}

/// Reads every message (decompressing every chunk and checking its CRC)
/// and compares the counts with what [`inspect`] found.
pub fn verify(bytes: &[u8], inspection: &Inspection) -> Result<(), InspectError> {
    guarded(|| verify_messages(bytes, inspection))
}

/// Runs `read`, turning a panic of the `mcap` reader into
/// [`InspectError::Corrupt`]. Its streaming readers size their buffers by
/// the record lengths they decompress, without the file-length limit its
/// linear reader has, so a corrupt length inside a chunk aborts with a
/// capacity overflow; a recording that does that is corrupt, and the
/// message says so instead of a panic. The panic hook is silenced for the
/// call (the CLI reads on one thread).
pub(crate) fn guarded<T, E: From<InspectError>>(
    read: impl FnOnce() -> Result<T, E>,
) -> Result<T, E> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read));
    std::panic::set_hook(hook);
    result.unwrap_or_else(|_| {
        Err(InspectError::Corrupt(
            "a record inside a chunk claims a length no file can hold".into(),
        )
        .into())
    })
}

fn verify_messages(bytes: &[u8], inspection: &Inspection) -> Result<(), InspectError> {
    if let Some(summary) = mcap::Summary::read(bytes)? {
        for index in &summary.chunk_indexes {
            check_chunk_header(bytes, index)?;
        }
    }
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    for message in mcap::MessageStream::new(bytes)? {
        *counts.entry(message?.channel.topic.clone()).or_default() += 1;
    }
    for c in &inspection.channels {
        let read = counts.get(&c.topic).copied().unwrap_or(0);
        if read != c.messages {
            return Err(InspectError::Corrupt(format!(
                "{}: {} messages in the summary, {read} read",
                c.topic, c.messages
            )));
        }
    }
    Ok(())
}

/// The chunk record's own sizes against its index: a corrupt header would
/// otherwise make the reader reserve whatever size it claims (the `mcap`
/// crate aborts on a capacity overflow there).
fn check_chunk_header(bytes: &[u8], index: &mcap::records::ChunkIndex) -> Result<(), InspectError> {
    let at = index.chunk_start_offset as usize;
    let u64_at = |k: usize| {
        bytes
            .get(at + k..at + k + 8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("eight bytes")))
    };
    let u32_at = |k: usize| {
        bytes
            .get(at + k..at + k + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("four bytes")) as usize)
    };
    // opcode, record length, start and end time, uncompressed size, CRC,
    // compression name, records length.
    let uncompressed = u64_at(1 + 8 + 16);
    let name_length = u32_at(1 + 8 + 16 + 8 + 4);
    let compressed = name_length.and_then(|n| u64_at(1 + 8 + 16 + 8 + 4 + 4 + n));
    let corrupt = |what: String| InspectError::Corrupt(format!("chunk at byte {at}: {what}"));
    if bytes.get(at) != Some(&0x06) {
        return Err(corrupt("no chunk record where its index points".into()));
    }
    if uncompressed != Some(index.uncompressed_size) {
        return Err(corrupt(format!(
            "its header gives an uncompressed size of {uncompressed:?} bytes, its index {}",
            index.uncompressed_size
        )));
    }
    if compressed != Some(index.compressed_size) {
        return Err(corrupt(format!(
            "its header gives a compressed size of {compressed:?} bytes, its index {}",
            index.compressed_size
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(summary: bool) -> Vec<u8> {
        let mut sink = std::io::Cursor::new(Vec::new());
        let mut w = mcap::WriteOptions::new()
            .profile("test")
            .emit_summary_records(summary)
            .emit_statistics(summary)
            .emit_chunk_indexes(summary)
            .create(&mut sink)
            .unwrap();
        let schema = w.add_schema("s", "jsonschema", b"{}").unwrap();
        let channel = w
            .add_channel(schema, "/a", "json", &BTreeMap::new())
            .unwrap();
        for k in 0..11u64 {
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k as u32,
                log_time: k * 100_000_000,
                publish_time: k * 100_000_000,
            };
            w.write_to_known_channel(&header, b"{}").unwrap();
        }
        w.write_metadata(&mcap::records::Metadata {
            name: "m".into(),
            metadata: BTreeMap::from([("k".to_string(), "v".to_string())]),
        })
        .unwrap();
        w.finish().unwrap();
        drop(w);
        sink.into_inner()
    }

    #[test]
    fn file_without_a_summary_section_is_scanned_to_the_same_figures() {
        let indexed = inspect(&file(true)).unwrap();
        let scanned = inspect(&file(false)).unwrap();
        assert!(indexed.summary_section && !scanned.summary_section);
        for i in [&indexed, &scanned] {
            assert_eq!(i.profile, "test");
            assert_eq!(i.messages, 11);
            assert_eq!((i.start_ns, i.end_ns), (0, 1_000_000_000));
            assert_eq!(i.channels.len(), 1);
            assert_eq!(i.channels[0].messages, 11);
            assert_eq!(i.channels[0].rate_hz, Some(11.0));
            assert_eq!(i.metadata["m"]["k"], "v");
            assert!(i.message_indexes);
        }
        verify(&file(true), &indexed).unwrap();
    }
}
