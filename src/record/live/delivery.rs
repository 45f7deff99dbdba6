//! The server's frames on their way to one client, through a queue of
//! bounded size, so that a client that reads slowly or not at all loses
//! messages instead of holding the server's memory or the run.
//!
//! The gate reads the crate's server on loopback as fast as it writes,
//! whole WebSocket frames at a time, and queues them for a writer thread
//! that sends them on to the client. When a frame would take the queue
//! past its limit, the oldest queued message frames make room (a viewer
//! wants the newest state), and where they cannot, the new one is dropped.
//! Only message data and time broadcasts are ever dropped, and only they
//! count against the limit: the control frames (advertisements, status)
//! always go through, and a client that lets more than
//! [`CONTROL_CEILING`] of those pile up is disconnected.

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};

use serde::Serialize;

/// Queued control frames past which a client that does not read even
/// those is disconnected, bytes.
pub const CONTROL_CEILING: usize = 16 << 20;
/// The largest frame the gate relays, bytes: far above any message a
/// recording holds.
const MAX_FRAME: u64 = 256 << 20;
/// The WebSocket frame opcode of binary data.
const BINARY: u8 = 0x2;
/// The protocol's binary server opcodes the queue may drop.
const MESSAGE_DATA: u8 = 0x01;
const TIME: u8 = 0x02;

/// What one client was sent.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Delivery {
    /// The client's address.
    pub client: String,
    /// Message frames written to the client's connection.
    pub delivered: u64,
    /// Message frames dropped because the client's queue was full.
    pub dropped: u64,
    /// The most message bytes the client's queue held at once (at most
    /// the limit, or one message larger than it), bytes.
    pub peak_queued_bytes: u64,
}

/// One client's counts, shared by its relay threads and the gate.
#[derive(Debug)]
pub(crate) struct Tally {
    client: SocketAddr,
    delivered: AtomicU64,
    dropped: AtomicU64,
    peak_queued: AtomicU64,
}

impl Tally {
    /// Counts for `client`, all zero.
    pub fn new(client: SocketAddr) -> Self {
        Self {
            client,
            delivered: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
            peak_queued: AtomicU64::new(0),
        }
    }

    /// The counts now.
    pub fn delivery(&self) -> Delivery {
        Delivery {
            client: self.client.to_string(),
            delivered: self.delivered.load(Ordering::SeqCst),
            dropped: self.dropped.load(Ordering::SeqCst),
            peak_queued_bytes: self.peak_queued.load(Ordering::SeqCst),
        }
    }
}

/// One WebSocket frame as it came, header and all.
#[derive(Debug, PartialEq)]
pub(crate) struct Frame {
    bytes: Vec<u8>,
    /// The protocol's binary opcode of a whole, unmasked binary frame.
    binary_op: Option<u8>,
}

impl Frame {
    fn droppable(&self) -> bool {
        matches!(self.binary_op, Some(MESSAGE_DATA | TIME))
    }
    fn is_message(&self) -> bool {
        self.binary_op == Some(MESSAGE_DATA)
    }
}

/// The next frame, or `None` at the end of the stream.
pub(crate) fn read_frame(from: &mut impl Read) -> io::Result<Option<Frame>> {
    let mut head = [0u8; 2];
    if !read_exact_or_end(from, &mut head)? {
        return Ok(None);
    }
    let (fin, opcode, masked) = (head[0] & 0x80 != 0, head[0] & 0x0f, head[1] & 0x80 != 0);
    let mut bytes = head.to_vec();
    let len = match head[1] & 0x7f {
        126 => u64::from(u16::from_be_bytes(read_array(from, &mut bytes)?)),
        127 => u64::from_be_bytes(read_array(from, &mut bytes)?),
        n => u64::from(n),
    };
    if len > MAX_FRAME {
        return Err(io::Error::new(io::ErrorKind::InvalidData, "frame too long"));
    }
    if masked {
        read_array::<4>(from, &mut bytes)?;
    }
    let start = bytes.len();
    bytes.resize(start + len as usize, 0);
    from.read_exact(&mut bytes[start..])?;
    let binary_op = (fin && opcode == BINARY && !masked)
        .then(|| bytes.get(start).copied())
        .flatten();
    Ok(Some(Frame { bytes, binary_op }))
}

/// Fills `buf`; false if the stream ended before its first byte.
fn read_exact_or_end(from: &mut impl Read, buf: &mut [u8]) -> io::Result<bool> {
    match from.read(&mut buf[..1])? {
        0 => Ok(false),
        _ => from.read_exact(&mut buf[1..]).map(|()| true),
    }
}

/// Reads N bytes, appends them to `bytes` and returns them.
fn read_array<const N: usize>(from: &mut impl Read, bytes: &mut Vec<u8>) -> io::Result<[u8; N]> {
    let mut a = [0u8; N];
    from.read_exact(&mut a)?;
    bytes.extend_from_slice(&a);
    Ok(a)
}

#[derive(Default)]
struct Queued {
    frames: VecDeque<Frame>,
    /// Of the message frames (data and time), which the limit bounds.
    message_bytes: usize,
    /// Of the control frames, which [`CONTROL_CEILING`] bounds.
    control_bytes: usize,
    /// No more frames come in (the server closed), or none go out (the
    /// client's connection failed).
    closed: bool,
}

/// The frames waiting for one client.
pub(crate) struct Queue {
    queued: Mutex<Queued>,
    ready: Condvar,
    limit: usize,
    tally: Arc<Tally>,
}

impl Queue {
    /// An empty queue of at most `limit` bytes of message frames.
    pub fn new(limit: usize, tally: Arc<Tally>) -> Self {
        Self {
            queued: Mutex::new(Queued::default()),
            ready: Condvar::new(),
            limit,
            tally,
        }
    }

    /// Queues `frame`, making room or dropping it (see the module). False
    /// when the client is gone or has been disconnected.
    pub fn push(&self, frame: Frame) -> bool {
        let mut q = self.queued.lock().unwrap_or_else(|e| e.into_inner());
        if q.closed {
            return false;
        }
        let len = frame.bytes.len();
        if !frame.droppable() {
            if q.control_bytes + len > CONTROL_CEILING {
                q.closed = true;
                self.ready.notify_all();
                return false;
            }
            q.control_bytes += len;
            return self.enqueue(q, frame);
        }
        // Control frames are few and leave first, so the oldest message
        // is found near the front.
        while q.message_bytes + len > self.limit {
            let Some(i) = q.frames.iter().position(Frame::droppable) else {
                break;
            };
            let old = q.frames.remove(i).expect("a queued frame");
            q.message_bytes -= old.bytes.len();
            self.count_drop(&old);
        }
        // A message larger than the limit still goes to a client that
        // keeps up: alone in the queue, it is dropped only if the next
        // one comes before it has left.
        if q.message_bytes > 0 && q.message_bytes + len > self.limit {
            self.count_drop(&frame);
            return true;
        }
        q.message_bytes += len;
        let peak = q.message_bytes as u64;
        self.tally.peak_queued.fetch_max(peak, Ordering::SeqCst);
        self.enqueue(q, frame)
    }

    fn enqueue(&self, mut q: std::sync::MutexGuard<'_, Queued>, frame: Frame) -> bool {
        q.frames.push_back(frame);
        self.ready.notify_all();
        true
    }

    fn count_drop(&self, frame: &Frame) {
        if frame.is_message() {
            self.tally.dropped.fetch_add(1, Ordering::SeqCst);
        }
    }

    /// No more frames will come: the writer sends what is queued and ends.
    pub fn close(&self) {
        let mut q = self.queued.lock().unwrap_or_else(|e| e.into_inner());
        q.closed = true;
        self.ready.notify_all();
    }

    /// The next frame to send, waiting for one; `None` once closed and
    /// empty.
    fn pop(&self) -> Option<Frame> {
        let mut q = self.queued.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if let Some(frame) = q.frames.pop_front() {
                match frame.droppable() {
                    true => q.message_bytes -= frame.bytes.len(),
                    false => q.control_bytes -= frame.bytes.len(),
                }
                return Some(frame);
            }
            if q.closed {
                return None;
            }
            q = self.ready.wait(q).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Sends the queued frames to `client` until the queue closes and
    /// empties or the connection fails; then closes the client's writing
    /// half.
    pub fn send(&self, mut client: &TcpStream) {
        while let Some(frame) = self.pop() {
            if client.write_all(&frame.bytes).is_err() {
                let mut q = self.queued.lock().unwrap_or_else(|e| e.into_inner());
                *q = Queued {
                    closed: true,
                    ..Queued::default()
                };
                break;
            }
            if frame.is_message() {
                self.tally.delivered.fetch_add(1, Ordering::SeqCst);
            }
        }
        let _ = client.shutdown(Shutdown::Write);
    }
}

/// Reads the server's frames from `server` (whose connection is
/// `upstream`) into `queue` until the server closes, which lets the queue
/// empty to the client, or until the client is gone or disconnected,
/// which closes both connections.
pub(crate) fn receive(
    mut server: impl Read,
    queue: &Queue,
    upstream: &TcpStream,
    client: &TcpStream,
) {
    let mut gone = false;
    while let Ok(Some(frame)) = read_frame(&mut server) {
        if !queue.push(frame) {
            gone = true;
            break;
        }
    }
    queue.close();
    let _ = upstream.shutdown(Shutdown::Both);
    if gone {
        let _ = client.shutdown(Shutdown::Both);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unmasked binary frame of the protocol's `op` with `len` bytes
    /// of payload after it.
    fn binary(op: u8, len: usize) -> Vec<u8> {
        filled(op, len, 7)
    }

    /// [`binary`] with its payload filled with `fill`.
    fn filled(op: u8, len: usize, fill: u8) -> Vec<u8> {
        let payload: Vec<u8> = std::iter::once(op)
            .chain(std::iter::repeat_n(fill, len))
            .collect();
        let mut bytes = vec![0x80 | BINARY];
        match payload.len() {
            n if n < 126 => bytes.push(n as u8),
            n if n <= 0xffff => {
                bytes.push(126);
                bytes.extend_from_slice(&(n as u16).to_be_bytes());
            }
            n => {
                bytes.push(127);
                bytes.extend_from_slice(&(n as u64).to_be_bytes());
            }
        }
        bytes.extend_from_slice(&payload);
        bytes
    }

    fn text(s: &str) -> Vec<u8> {
        let mut bytes = vec![0x81, s.len() as u8];
        bytes.extend_from_slice(s.as_bytes());
        bytes
    }

    fn frames(bytes: &[u8]) -> Vec<Frame> {
        let mut from = bytes;
        std::iter::from_fn(|| read_frame(&mut from).unwrap()).collect()
    }

    fn queue(limit: usize) -> Queue {
        let tally = Arc::new(Tally::new(SocketAddr::from(([127, 0, 0, 1], 9))));
        Queue::new(limit, tally)
    }

    #[test]
    fn frames_of_every_length_encoding_are_read_whole_and_classified() {
        let stream = [binary(1, 10), binary(2, 300), binary(1, 70_000), text("{}")].concat();
        let read = frames(&stream);
        let lens: Vec<usize> = read.iter().map(|f| f.bytes.len()).collect();
        assert_eq!(lens, vec![13, 305, 70_011, 4]);
        assert_eq!(
            read.iter()
                .map(|f| f.bytes.clone())
                .collect::<Vec<_>>()
                .concat(),
            stream
        );
        let ops: Vec<Option<u8>> = read.iter().map(|f| f.binary_op).collect();
        assert_eq!(ops, vec![Some(1), Some(2), Some(1), None]);
    }

    #[test]
    fn a_stream_cut_inside_a_frame_is_an_error_not_a_frame() {
        let whole = binary(1, 40);
        let mut cut = &whole[..20];
        assert!(read_frame(&mut cut).is_err());
    }

    #[test]
    fn a_full_queue_drops_its_oldest_messages_and_keeps_control_frames() {
        let q = queue(100);
        let [control] = frames(&text("{\"op\":\"advertise\"}")).try_into().unwrap();
        assert!(q.push(control));
        for i in 0..10 {
            for f in frames(&filled(1, 37, i)) {
                assert!(q.push(f));
            }
        }
        let d = q.tally.delivery();
        // The two newest 40-byte messages fit, beside the control frame.
        assert_eq!((d.dropped, d.peak_queued_bytes), (8, 80));
        let [big] = frames(&text(&"x".repeat(120))).try_into().unwrap();
        assert!(q.push(big), "control frames pass the limit");
        q.close();
        let sent: Vec<(Option<u8>, u8)> = std::iter::from_fn(|| q.pop())
            .map(|f| (f.binary_op, f.bytes[3]))
            .collect();
        // The advertisement, the newest two messages, the control frame.
        assert_eq!(
            sent,
            vec![(None, b'"'), (Some(1), 8), (Some(1), 9), (None, b'x')]
        );
    }

    #[test]
    fn a_message_larger_than_the_limit_goes_out_alone_and_is_dropped_behind_another() {
        let q = queue(100);
        let [big] = frames(&binary(1, 200)).try_into().unwrap();
        assert!(q.push(big));
        assert_eq!(
            q.tally.delivery().dropped,
            0,
            "alone in the queue, it is kept"
        );
        let [next] = frames(&binary(1, 200)).try_into().unwrap();
        assert!(q.push(next));
        // The first made room for the second, which is alone again.
        let d = q.tally.delivery();
        assert_eq!((d.dropped, d.peak_queued_bytes), (1, 205));
        q.close();
        assert_eq!(std::iter::from_fn(|| q.pop()).count(), 1);
    }

    #[test]
    fn a_client_that_lets_control_frames_pile_up_is_disconnected() {
        let q = queue(0);
        let block = "y".repeat(120);
        let pushed = (0..).take_while(|_| {
            let [f] = frames(&text(&block)).try_into().unwrap();
            q.push(f)
        });
        assert_eq!(pushed.count(), CONTROL_CEILING / 122);
        let [message] = frames(&binary(1, 3)).try_into().unwrap();
        assert!(!q.push(message), "a disconnected client takes nothing");
    }
}
