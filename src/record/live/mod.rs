//! `itersteer run --live`: the recording's channels, with the same schemas
//! and the same message bytes, served over the Foxglove WebSocket protocol
//! (the `foxglove` crate's server, behind [`gate`], which lets clients in
//! under each of the protocol's names) while the run runs, so that
//! Foxglove, Lichtblick and every `@foxglove/ws-protocol` client can
//! connect to it.
//!
//! Messages go out paced at `rate` × real time against the simulated time
//! they carry, and the server broadcasts that time (the protocol's `time`
//! capability), so a viewer's clock is the simulation's. The pacing reads
//! the wall clock; nothing the simulation computes or records depends on it.

use std::collections::BTreeMap;
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, WebSocketServer};
use thiserror::Error;

use super::ros2::BagTopic;
use super::{Mirror, Topic};

pub mod delivery;
pub mod gate;
pub use delivery::Delivery;
use gate::Gate;

/// The address `--live` binds without one: loopback only.
pub const DEFAULT_ADDRESS: &str = "127.0.0.1:8765";
/// How long the subscriptions must stay unchanged before a waiting run
/// starts, s: a viewer subscribes to its panels' topics in a burst.
const SETTLE: Duration = Duration::from_millis(500);
/// Messages the crate's server queues for the gate, which reads them on
/// loopback as fast as they come: room for bursts, not a limit that is
/// reached.
const BACKLOG: usize = 1 << 20;
/// The default of [`LiveSettings::send_buffer_limit`], bytes (4 MiB).
pub const DEFAULT_SEND_BUFFER_LIMIT: usize = 4 << 20;

/// Why the live server could not start.
#[derive(Debug, Error, PartialEq)]
pub enum LiveError {
    /// The address does not parse or resolve.
    #[error("--live {0}: not an address (expected HOST:PORT, e.g. {DEFAULT_ADDRESS})")]
    Address(String),
    /// The address could not be bound.
    #[error("--live {address}: cannot listen there: {reason}")]
    Bind {
        /// As given.
        address: String,
        /// The operating system's reason.
        reason: String,
    },
    /// A channel could not be advertised.
    #[error("--live: cannot serve {topic}: {reason}")]
    Channel {
        /// The channel.
        topic: &'static str,
        /// The server's reason.
        reason: String,
    },
    /// The pacing factor is not a positive, finite number.
    #[error("--rate {0}: must be a positive, finite factor of real time")]
    Rate(f64),
}

/// Where to serve and how fast.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveSettings {
    /// `HOST:PORT` to bind. Default [`DEFAULT_ADDRESS`] (loopback).
    pub address: String,
    /// Simulated seconds per wall-clock second. Default 1.0 (real time).
    pub rate: f64,
    /// Messages queued for one client before its oldest are dropped,
    /// bytes. Default [`DEFAULT_SEND_BUFFER_LIMIT`] (4 MiB), as
    /// foxglove_bridge's `send_buffer_limit` of the same meaning.
    pub send_buffer_limit: usize,
}

impl Default for LiveSettings {
    fn default() -> Self {
        Self {
            address: DEFAULT_ADDRESS.into(),
            rate: 1.0,
            send_buffer_limit: DEFAULT_SEND_BUFFER_LIMIT,
        }
    }
}

impl LiveSettings {
    /// Sets [`Self::address`].
    pub fn with_address(mut self, address: impl Into<String>) -> Self {
        self.address = address.into();
        self
    }
    /// Sets [`Self::rate`].
    pub fn with_rate(mut self, rate: f64) -> Self {
        self.rate = rate;
        self
    }
    /// Sets [`Self::send_buffer_limit`].
    pub fn with_send_buffer_limit(mut self, bytes: usize) -> Self {
        self.send_buffer_limit = bytes;
        self
    }
}

/// Counts subscriptions per client, so that a run can wait for its
/// viewers.
#[derive(Default)]
struct Subscriptions {
    /// Subscriptions of each client that has one, by the crate's id.
    by_client: std::sync::Mutex<BTreeMap<u32, usize>>,
    changes: AtomicUsize,
}

impl Subscriptions {
    fn change(&self, client: &Client, by: isize) {
        let mut by_client = self.by_client.lock().unwrap_or_else(|e| e.into_inner());
        let n = by_client.entry(client.id().into()).or_default();
        *n = n.saturating_add_signed(by);
        if *n == 0 {
            by_client.remove(&client.id().into());
        }
        self.changes.fetch_add(1, Ordering::SeqCst);
    }

    /// Clients with at least one subscription.
    fn viewers(&self) -> usize {
        self.by_client
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .len()
    }
}

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, client: Client, _channel: ChannelView) {
        self.change(&client, 1);
    }
    fn on_unsubscribe(&self, client: Client, _channel: ChannelView) {
        self.change(&client, -1);
    }
}

/// A running live server.
pub struct LiveServer {
    /// Owns the channels' registrations: dropping it would close them.
    _context: Arc<Context>,
    handle: Arc<foxglove::WebSocketServerHandle>,
    address: SocketAddr,
    subscriptions: Arc<Subscriptions>,
    channels: Arc<BTreeMap<&'static str, Arc<RawChannel>>>,
    rate: f64,
    /// The public listener, relaying to the server on loopback; dropped
    /// last.
    gate: Gate,
}

/// A channel the server advertises: a recording's topic, its schema and
/// its message encoding.
#[derive(Clone, Debug)]
pub struct LiveChannel {
    /// The topic.
    pub topic: &'static str,
    /// Its schema.
    pub schema: foxglove::Schema,
    /// `protobuf` or `cdr`.
    pub message_encoding: &'static str,
}

impl LiveChannel {
    /// The channels of a default-format recording of `topics` (a
    /// recording's [`super::topics`]).
    pub fn of_topics(topics: &[Topic]) -> Vec<LiveChannel> {
        topics
            .iter()
            .filter_map(|&t| {
                Some(LiveChannel {
                    topic: t.name(),
                    schema: t.schema()?,
                    message_encoding: t.message_encoding(),
                })
            })
            .collect()
    }

    /// The channels of a ROS 2 bag of `topics`, with their `ros2msg`
    /// schemas and CDR messages.
    pub fn of_bag(topics: &[BagTopic]) -> Vec<LiveChannel> {
        topics
            .iter()
            .map(|&t| {
                let ty = t.message_type();
                LiveChannel {
                    topic: t.name(),
                    schema: foxglove::Schema::new(
                        ty.name,
                        "ros2msg",
                        ty.schema_text().into_bytes(),
                    ),
                    message_encoding: "cdr",
                }
            })
            .collect()
    }
}

/// One raw channel per topic, with the recording's schema and encoding.
fn channels(
    context: &Arc<Context>,
    wanted: &[LiveChannel],
) -> Result<BTreeMap<&'static str, Arc<RawChannel>>, LiveError> {
    let mut channels = BTreeMap::new();
    for c in wanted {
        let channel = ChannelBuilder::new(c.topic)
            .message_encoding(c.message_encoding)
            .schema(c.schema.clone())
            .context(context)
            .build_raw()
            .map_err(|e| LiveError::Channel {
                topic: c.topic,
                reason: e.to_string(),
            })?;
        channels.insert(c.topic, channel);
    }
    Ok(channels)
}

fn resolve(address: &str) -> Result<SocketAddr, LiveError> {
    address
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| LiveError::Address(address.into()))
}

impl LiveServer {
    /// Binds the address and advertises `channels` (a recording's, see
    /// [`LiveChannel`]).
    pub fn start(settings: &LiveSettings, topics: &[LiveChannel]) -> Result<Self, LiveError> {
        if !(settings.rate.is_finite() && settings.rate > 0.0) {
            return Err(LiveError::Rate(settings.rate));
        }
        let address = resolve(&settings.address)?;
        let bind_error = |reason: String| LiveError::Bind {
            address: settings.address.clone(),
            reason,
        };
        // The gate holds the user's address (and says which port is taken
        // and why); the crate's server listens on loopback behind it.
        let listener =
            std::net::TcpListener::bind(address).map_err(|e| bind_error(e.to_string()))?;
        let context = Context::new();
        let channels = channels(&context, topics)?;
        let subscriptions = Arc::new(Subscriptions::default());
        let handle = WebSocketServer::new()
            .name("itersteer")
            .bind("127.0.0.1", 0)
            .context(&context)
            .capabilities([Capability::Time])
            .listener(subscriptions.clone())
            .message_backlog_size(BACKLOG)
            .start_blocking()
            .map_err(|e| bind_error(e.to_string()))?;
        let server = SocketAddr::from(([127, 0, 0, 1], handle.port()));
        let gate = Gate::start(listener, server, settings.send_buffer_limit)
            .map_err(|e| bind_error(e.to_string()))?;
        Ok(Self {
            _context: context,
            handle: Arc::new(handle),
            address: gate.address(),
            subscriptions,
            channels: Arc::new(channels),
            rate: settings.rate,
            gate,
        })
    }

    /// The address it listens on (the port the system chose for port 0).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Blocks until `viewers` clients have subscribed and the
    /// subscriptions have settled, or `stop` says so.
    pub fn wait_for_viewers(&self, viewers: usize, stop: &dyn Fn() -> bool) {
        let s = &self.subscriptions;
        while s.viewers() < viewers.max(1) && !stop() {
            std::thread::sleep(Duration::from_millis(10));
        }
        let mut seen = s.changes.load(Ordering::SeqCst);
        while !stop() {
            std::thread::sleep(SETTLE);
            let now = s.changes.load(Ordering::SeqCst);
            if now == seen {
                return;
            }
            seen = now;
        }
    }

    /// The mirror a recording's writer hands its messages to.
    pub fn publisher(&self) -> Box<dyn Mirror> {
        Box::new(Publisher {
            channels: self.channels.clone(),
            server: self.handle.clone(),
            rate: self.rate,
            start: None,
        })
    }

    /// After the run: serves until every client has disconnected or `stop`
    /// says so, then shuts the server down and returns what each client
    /// was sent, in the order they came.
    pub fn finish(self, stop: &dyn Fn() -> bool) -> Vec<Delivery> {
        while self.handle.client_count() > 0 && !stop() {
            std::thread::sleep(Duration::from_millis(50));
        }
        // The publisher, and with it the last other handle, went with the
        // recording.
        if let Ok(handle) = Arc::try_unwrap(self.handle) {
            handle.stop().wait_blocking();
        }
        self.gate.deliveries()
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.handle.client_count()
    }
}

/// Hands each recorded message to its channel at its time.
struct Publisher {
    channels: Arc<BTreeMap<&'static str, Arc<RawChannel>>>,
    /// Broadcasts the simulated time to every client.
    server: Arc<foxglove::WebSocketServerHandle>,
    rate: f64,
    /// Wall-clock instant of simulated time 0.
    start: Option<Instant>,
}

impl Mirror for Publisher {
    fn message(&mut self, topic: &'static str, ns: u64, data: &[u8]) {
        let Some(channel) = self.channels.get(topic) else {
            return;
        };
        let start = *self.start.get_or_insert_with(Instant::now);
        let due = start + Duration::from_secs_f64(ns as f64 * 1e-9 / self.rate);
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        self.server.broadcast_time(ns);
        channel.log_with_meta(data, PartialMetadata { log_time: Some(ns) });
    }
}
