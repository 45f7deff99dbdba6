//! The live server's front door: it accepts every name the Foxglove
//! WebSocket protocol goes by.
//!
//! The `foxglove` crate's server negotiates only `foxglove.sdk.v1` and
//! `foxglove.sdk.v1.1`. `foxglove.websocket.v1` is the same protocol as
//! `foxglove.sdk.v1` under its published name, and the name every client
//! built on `@foxglove/ws-protocol` (Lichtblick before 1.22, older Foxglove
//! Studio builds, custom dashboards) offers. The gate listens on the
//! user's address and relays each connection to the crate's server on
//! loopback; in the handshake of a client that offers only
//! `foxglove.websocket.v1` it offers `foxglove.sdk.v1` instead, and names
//! the client's protocol in the answer. After the handshake it copies
//! bytes both ways: the frames do not carry the name.
//!
//! A relay rather than a server of our own keeps the crate's channel
//! advertisements, subscriptions, status errors and time broadcasts, and
//! costs one loopback hop per message. On the way to the client, the
//! frames go through a queue of bounded size ([`super::delivery`]), which
//! drops messages for a client that does not keep up and counts them: the
//! crate's own queue drops without telling.

use std::io::{self, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use super::delivery::{self, Delivery, Queue, Tally};

/// The protocol's published name, which the crate does not negotiate.
pub const WEBSOCKET_V1: &str = "foxglove.websocket.v1";
/// What the crate's server calls the same protocol.
pub const SDK_V1: &str = "foxglove.sdk.v1";
/// The names the crate's server negotiates itself.
const SDK: [&str; 2] = [SDK_V1, "foxglove.sdk.v1.1"];
/// Longest handshake head read, bytes: a browser's is under 2 KiB.
const MAX_HEAD: usize = 16 * 1024;

/// The clients that completed a handshake, in the order they came.
type Tallies = Arc<Mutex<Vec<Arc<Tally>>>>;

/// Relays connections from a public listener to the server.
pub struct Gate {
    address: SocketAddr,
    closing: Arc<AtomicBool>,
    accept: Option<JoinHandle<()>>,
    tallies: Tallies,
}

impl Gate {
    /// Relays every connection `listener` accepts to `server`, queueing
    /// at most `limit` bytes of messages for each client.
    pub fn start(listener: TcpListener, server: SocketAddr, limit: usize) -> io::Result<Gate> {
        let address = listener.local_addr()?;
        let closing = Arc::new(AtomicBool::new(false));
        let tallies = Tallies::default();
        let (flag, clients) = (closing.clone(), tallies.clone());
        let accept = std::thread::Builder::new()
            .name("live-gate".into())
            .spawn(move || {
                for client in listener.incoming() {
                    if flag.load(Ordering::SeqCst) {
                        break;
                    }
                    if let Ok(client) = client {
                        let clients = clients.clone();
                        let _ = std::thread::Builder::new()
                            .name("live-relay".into())
                            .spawn(move || relay(client, server, limit, &clients));
                    }
                }
            })?;
        Ok(Gate {
            address,
            closing,
            accept: Some(accept),
            tallies,
        })
    }

    /// The public address.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// What each client that connected was sent so far, in the order they
    /// came.
    pub fn deliveries(&self) -> Vec<Delivery> {
        let tallies = self.tallies.lock().unwrap_or_else(|e| e.into_inner());
        tallies.iter().map(|t| t.delivery()).collect()
    }
}

impl Drop for Gate {
    fn drop(&mut self) {
        self.closing.store(true, Ordering::SeqCst);
        // Wake the blocking accept so that it sees the flag.
        let _ = TcpStream::connect(self.address);
        if let Some(accept) = self.accept.take() {
            let _ = accept.join();
        }
    }
}

/// One connection: the handshake, renamed where needed, then the client's
/// bytes to the server and the server's frames through a bounded queue to
/// the client, until either side closes.
fn relay(client: TcpStream, server: SocketAddr, limit: usize, tallies: &Tallies) {
    let _ = client.set_nodelay(true);
    let Ok(upstream) = TcpStream::connect(server) else {
        return;
    };
    let _ = upstream.set_nodelay(true);
    let (Ok(mut client_in), Ok(mut upstream_in)) = (client.try_clone(), upstream.try_clone())
    else {
        return;
    };
    let Ok((request, rest)) = read_head(&mut client_in) else {
        return;
    };
    let (request, renamed) = offer_sdk(&request);
    if write_all(&upstream, &[request.as_bytes(), &rest]).is_err() {
        return;
    }
    let Ok((response, rest)) = read_head(&mut upstream_in) else {
        return;
    };
    let response = if renamed {
        answer_websocket(&response)
    } else {
        response
    };
    if !response.starts_with("HTTP/1.1 101") {
        // A refusal (say, of a protocol neither side names): the server
        // has said why and closes; nothing to queue or count.
        let _ = write_all(&client, &[response.as_bytes(), &rest]);
        return;
    }
    if write_all(&client, &[response.as_bytes()]).is_err() {
        return;
    }
    let Ok(peer) = client.peer_addr() else {
        return;
    };
    let tally = Arc::new(Tally::new(peer));
    tallies
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(tally.clone());
    let queue = Arc::new(Queue::new(limit, tally));
    let (Ok(client_out), Ok(upstream_down)) = (client.try_clone(), upstream.try_clone()) else {
        return;
    };
    let sending = queue.clone();
    let send = std::thread::spawn(move || sending.send(&client_out));
    let from_server = io::Cursor::new(rest).chain(upstream_in);
    let down =
        std::thread::spawn(move || delivery::receive(from_server, &queue, &upstream_down, &client));
    pipe(client_in, upstream);
    let _ = down.join();
    let _ = send.join();
}

fn write_all(mut to: &TcpStream, parts: &[&[u8]]) -> io::Result<()> {
    for part in parts {
        to.write_all(part)?;
    }
    to.flush()
}

/// Copies until end of stream, then closes the other side's writing half.
fn pipe(mut from: TcpStream, to: TcpStream) {
    let mut writer = &to;
    let _ = io::copy(&mut from, &mut writer);
    let _ = to.shutdown(Shutdown::Write);
    let _ = from.shutdown(Shutdown::Read);
}

/// An HTTP head (up to and with its blank line) as text, and the bytes
/// read past it.
fn read_head(stream: &mut TcpStream) -> io::Result<(String, Vec<u8>)> {
    let mut buffer = Vec::with_capacity(2048);
    let mut chunk = [0u8; 2048];
    loop {
        if let Some(end) = find(&buffer, b"\r\n\r\n") {
            let rest = buffer.split_off(end + 4);
            let head = String::from_utf8(buffer)
                .map_err(|_| io::Error::new(io::ErrorKind::InvalidData, "handshake not UTF-8"))?;
            return Ok((head, rest));
        }
        if buffer.len() > MAX_HEAD {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "handshake too long",
            ));
        }
        let n = stream.read(&mut chunk)?;
        if n == 0 {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        buffer.extend_from_slice(&chunk[..n]);
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// Whether `line` is a header named `name` (case-insensitive), and its value.
fn header<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let (key, value) = line.split_once(':')?;
    key.trim().eq_ignore_ascii_case(name).then(|| value.trim())
}

/// The request, offering `foxglove.sdk.v1` where the client offers only
/// `foxglove.websocket.v1` of the protocol's names, and no extensions (the
/// queue reads the frames, so they are not to be compressed); and whether
/// it renamed the protocol.
pub fn offer_sdk(request: &str) -> (String, bool) {
    let request = without_extensions(request);
    let offered: Vec<&str> = request
        .lines()
        .filter_map(|l| header(l, "sec-websocket-protocol"))
        .flat_map(|v| v.split(','))
        .map(str::trim)
        .collect();
    let legacy = offered.contains(&WEBSOCKET_V1) && !offered.iter().any(|o| SDK.contains(o));
    if !legacy {
        return (request, false);
    }
    let lines: Vec<String> = request
        .split("\r\n")
        .map(|l| match header(l, "sec-websocket-protocol") {
            Some(_) => format!("Sec-WebSocket-Protocol: {SDK_V1}"),
            None => l.to_string(),
        })
        .collect();
    (lines.join("\r\n"), true)
}

/// The request without its `Sec-WebSocket-Extensions` headers.
fn without_extensions(request: &str) -> String {
    request
        .split("\r\n")
        .filter(|l| header(l, "sec-websocket-extensions").is_none())
        .collect::<Vec<_>>()
        .join("\r\n")
}

/// The server's answer with the client's name for the protocol.
pub fn answer_websocket(response: &str) -> String {
    response
        .split("\r\n")
        .map(|l| match header(l, "sec-websocket-protocol") {
            Some(v) if v == SDK_V1 => format!("Sec-WebSocket-Protocol: {WEBSOCKET_V1}"),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\r\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    const REQUEST: &str = "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nsec-websocket-protocol: foxglove.websocket.v1\r\n\r\n";

    #[test]
    fn a_client_offering_only_the_published_name_is_offered_as_sdk_v1() {
        let (request, renamed) = offer_sdk(REQUEST);
        assert!(renamed);
        assert!(request.contains("\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n"));
        assert!(request.ends_with("\r\n\r\n") && request.starts_with("GET / HTTP/1.1\r\nHost: x"));
        let answer =
            "HTTP/1.1 101 Switching Protocols\r\nsec-websocket-protocol: foxglove.sdk.v1\r\n\r\n";
        assert_eq!(
            answer_websocket(answer),
            "HTTP/1.1 101 Switching Protocols\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n"
        );
    }

    #[test]
    fn a_client_offering_an_sdk_name_is_left_as_it_is() {
        let both = REQUEST.replace(WEBSOCKET_V1, "foxglove.websocket.v1, foxglove.sdk.v1.1");
        assert_eq!(offer_sdk(&both), (both.clone(), false));
        let other = REQUEST.replace(WEBSOCKET_V1, "chat");
        assert_eq!(offer_sdk(&other), (other.clone(), false));
    }

    #[test]
    fn a_client_offering_compression_is_not_offered_it() {
        let deflate = REQUEST.replace(
            "Host: x\r\n",
            "Host: x\r\nSec-WebSocket-Extensions: permessage-deflate; client_max_window_bits\r\n",
        );
        let (request, renamed) = offer_sdk(&deflate);
        assert!(renamed);
        assert!(
            !request.to_ascii_lowercase().contains("extensions"),
            "{request}"
        );
        assert!(request.ends_with("\r\n\r\n"));
    }
}
